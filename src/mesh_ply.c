/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Stanford PLY: ascii, binary_little_endian and binary_big_endian.  Reads
 * the x, y, z properties of `vertex` and the index list of `face`; other
 * elements and properties are skipped. */
#include "mesh.h"

#include "error_internal.h"

#include <stdlib.h>
#include <string.h>

enum { MAX_PROPS = 64, MAX_ELEMENTS = 16, MAX_POLYGON = 4096 };

typedef enum {
	T_NONE,
	T_I8,
	T_U8,
	T_I16,
	T_U16,
	T_I32,
	T_U32,
	T_F32,
	T_F64
} ply_type;

typedef struct ply_property {
	char name[32];
	ply_type type;       /* value type, or the list's item type */
	ply_type count_type; /* T_NONE unless a list */
} ply_property;

typedef struct ply_element {
	char name[32];
	unsigned long count;
	int nprops;
	ply_property props[MAX_PROPS];
} ply_element;

typedef enum { F_ASCII, F_LE, F_BE } ply_format;

static ply_type type_of(const char *s)
{
	static const struct {
		const char *name;
		ply_type t;
	} names[] = {{"char", T_I8},    {"int8", T_I8},     {"uchar", T_U8},
	             {"uint8", T_U8},   {"short", T_I16},   {"int16", T_I16},
	             {"ushort", T_U16}, {"uint16", T_U16},  {"int", T_I32},
	             {"int32", T_I32},  {"uint", T_U32},    {"uint32", T_U32},
	             {"float", T_F32},  {"float32", T_F32}, {"double", T_F64},
	             {"float64", T_F64}};
	for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
		if (strcmp(s, names[i].name) == 0)
			return names[i].t;
	return T_NONE;
}

static size_t type_size(ply_type t)
{
	switch (t) {
	case T_I8:
	case T_U8: return 1;
	case T_I16:
	case T_U16: return 2;
	case T_I32:
	case T_U32:
	case T_F32: return 4;
	case T_F64: return 8;
	case T_NONE: break;
	}
	return 0;
}

typedef struct ply_reader {
	mesh_source *src;
	ply_format format;
	text_cursor text;             /* ascii body */
	const unsigned char *p, *end; /* binary body */
	drape_error *err;
} ply_reader;

static drape_status truncated(ply_reader *r)
{
	if (r->format == F_ASCII)
		return err_fail_at(r->err, DRAPE_E_INPUT, r->src->path,
		                   r->text.line, text_column(&r->text),
		                   "expected a number");
	return err_fail_at(
	    r->err, DRAPE_E_INPUT, r->src->path, 0, 0,
	    "binary body ends early (byte %zu)",
	    (size_t)(r->p - (const unsigned char *)r->src->data));
}

/* Reads one scalar of type t as a double. */
static drape_status read_value(ply_reader *r, ply_type t, double *out)
{
	if (r->format == F_ASCII) {
		text_skip_space(&r->text);
		if (!text_double(&r->text, out))
			return truncated(r);
		return DRAPE_OK;
	}
	size_t n = type_size(t);
	if ((size_t)(r->end - r->p) < n)
		return truncated(r);
	unsigned char b[8];
	for (size_t i = 0; i < n; i++)
		b[i] = r->p[r->format == F_LE ? i : n - 1 - i];
	r->p += n;
	/* b now holds the value little-endian first */
	uint64_t u = 0;
	for (size_t i = 0; i < n; i++)
		u |= (uint64_t)b[i] << (8 * i);
	switch (t) {
	case T_I8: *out = (int8_t)u; break;
	case T_U8: *out = (uint8_t)u; break;
	case T_I16: *out = (int16_t)u; break;
	case T_U16: *out = (uint16_t)u; break;
	case T_I32: *out = (int32_t)u; break;
	case T_U32: *out = (uint32_t)u; break;
	case T_F32: {
		uint32_t w = (uint32_t)u;
		float f;
		memcpy(&f, &w, 4);
		*out = f;
		break;
	}
	case T_F64: {
		double d;
		memcpy(&d, &u, 8);
		*out = d;
		break;
	}
	case T_NONE: return truncated(r);
	}
	return DRAPE_OK;
}

static drape_status header_error(mesh_source *src, text_cursor *c,
                                 const char *msg, drape_error *err)
{
	return err_fail_at(err, DRAPE_E_INPUT, src->path, c->line, 0,
	                   "PLY header: %s", msg);
}

/* A "property [list COUNT] TYPE NAME" line of the header, for e. */
static drape_status header_property(mesh_source *src, text_cursor *c,
                                    ply_element *e, drape_error *err)
{
	char w[64];
	if (e->nprops == MAX_PROPS)
		return header_error(src, c, "too many properties", err);
	ply_property *pr = &e->props[e->nprops++];
	memset(pr, 0, sizeof *pr);
	text_word(c, w, sizeof w);
	if (strcmp(w, "list") == 0) {
		text_word(c, w, sizeof w);
		pr->count_type = type_of(w);
		text_word(c, w, sizeof w);
		pr->type = type_of(w);
		if (!pr->count_type || !pr->type || pr->count_type == T_F32 ||
		    pr->count_type == T_F64)
			return header_error(src, c, "bad list property type",
			                    err);
	} else {
		pr->type = type_of(w);
		if (!pr->type)
			return header_error(src, c, "unknown property type",
			                    err);
	}
	text_word(c, pr->name, sizeof pr->name);
	return DRAPE_OK;
}

/* The header up to end_header: the format and the elements.  c is left at
 * the first byte of the body. */
static drape_status read_header(mesh_source *src, text_cursor *c,
                                ply_element *el, int *nel, ply_format *format,
                                drape_error *err)
{
	char w[64];
	int have_format = 0;
	text_word(c, w, sizeof w);
	if (strcmp(w, "ply") != 0)
		return header_error(src, c, "the file must start with 'ply'",
		                    err);
	for (;;) {
		text_next_line(c);
		if (c->p >= c->end)
			return header_error(src, c, "no 'end_header'", err);
		text_word(c, w, sizeof w);
		if (strcmp(w, "format") == 0) {
			text_word(c, w, sizeof w);
			if (strcmp(w, "ascii") == 0)
				*format = F_ASCII;
			else if (strcmp(w, "binary_little_endian") == 0)
				*format = F_LE;
			else if (strcmp(w, "binary_big_endian") == 0)
				*format = F_BE;
			else
				return header_error(src, c, "unknown format",
				                    err);
			have_format = 1;
		} else if (strcmp(w, "element") == 0) {
			if (*nel == MAX_ELEMENTS)
				return header_error(src, c, "too many elements",
				                    err);
			ply_element *e = &el[(*nel)++];
			memset(e, 0, sizeof *e);
			text_word(c, e->name, sizeof e->name);
			if (!text_ulong(c, &e->count))
				return header_error(
				    src, c, "expected an element count", err);
		} else if (strcmp(w, "property") == 0) {
			if (*nel == 0)
				return header_error(
				    src, c, "property before any element", err);
			drape_status st =
			    header_property(src, c, &el[*nel - 1], err);
			if (st)
				return st;
		} else if (strcmp(w, "end_header") == 0) {
			text_next_line(c);
			break;
		} else if (strcmp(w, "comment") && strcmp(w, "obj_info") &&
		           w[0]) {
			return header_error(src, c, "unknown header line", err);
		}
	}
	if (!have_format)
		return header_error(src, c, "no 'format' line", err);
	return DRAPE_OK;
}

/* Which properties of an element the mesh uses: x, y, z of a vertex, the
 * index list of a face (-1: none). */
typedef struct ply_roles {
	int is_vertex, is_face;
	int x, y, z, list;
} ply_roles;

static ply_roles roles_of(const ply_element *e)
{
	ply_roles ro = {strcmp(e->name, "vertex") == 0,
	                strcmp(e->name, "face") == 0,
	                -1,
	                -1,
	                -1,
	                -1};
	for (int k = 0; k < e->nprops; k++) {
		const ply_property *pr = &e->props[k];
		if (ro.is_vertex && !pr->count_type) {
			if (!strcmp(pr->name, "x"))
				ro.x = k;
			if (!strcmp(pr->name, "y"))
				ro.y = k;
			if (!strcmp(pr->name, "z"))
				ro.z = k;
		}
		if (ro.is_face && pr->count_type &&
		    (!strcmp(pr->name, "vertex_indices") ||
		     !strcmp(pr->name, "vertex_index")))
			ro.list = k;
	}
	return ro;
}

/* One list property of record i: its length, then its values (kept in
 * idx when it is the face's index list). */
static drape_status read_list(ply_reader *r, const ply_element *e,
                              const ply_property *pr, int keep, unsigned long i,
                              int line, uint32_t *idx, size_t *n)
{
	double v;
	drape_status st = read_value(r, pr->count_type, &v);
	if (st)
		return st;
	if (v < 0 || v > MAX_POLYGON)
		return err_fail_at(r->err, DRAPE_E_INPUT, r->src->path, line, 0,
		                   "bad list length %g in %s %lu", v, e->name,
		                   i);
	size_t len = (size_t)v;
	for (size_t j = 0; j < len; j++) {
		st = read_value(r, pr->type, &v);
		if (st)
			return st;
		if (!keep)
			continue;
		if (v < 0 || v != (double)(uint32_t)v)
			return err_fail_at(
			    r->err, DRAPE_E_INPUT, r->src->path, line, 0,
			    "face %lu has a bad vertex index %g", i, v);
		idx[j] = (uint32_t)v;
	}
	if (keep)
		*n = len;
	return DRAPE_OK;
}

/* Record i of element e, added to the mesh when it is a vertex or face. */
static drape_status read_record(ply_reader *r, const ply_element *e,
                                const ply_roles *ro, unsigned long i,
                                uint32_t *idx)
{
	double xyz[3] = {0, 0, 0};
	size_t n = 0;
	if (r->format == F_ASCII)
		text_skip_space(&r->text);
	int line = r->format == F_ASCII ? r->text.line : 0;
	drape_status st = DRAPE_OK;
	for (int k = 0; k < e->nprops && !st; k++) {
		const ply_property *pr = &e->props[k];
		if (pr->count_type) {
			st = read_list(r, e, pr, k == ro->list, i, line, idx,
			               &n);
			continue;
		}
		double v;
		st = read_value(r, pr->type, &v);
		if (k == ro->x)
			xyz[0] = v;
		if (k == ro->y)
			xyz[1] = v;
		if (k == ro->z)
			xyz[2] = v;
	}
	if (st)
		return st;
	if (ro->is_vertex)
		return mesh_add_vertex(r->src, xyz[0], xyz[1], xyz[2], line,
		                       r->err);
	if (ro->is_face)
		return mesh_add_polygon(r->src, idx, n, line, r->err);
	return DRAPE_OK;
}

drape_status mesh_read_ply(mesh_source *src, drape_error *err)
{
	text_cursor c;
	text_init(&c, src->data, src->size);
	ply_element el[MAX_ELEMENTS];
	int nel = 0;
	ply_format format = F_ASCII;
	drape_status st = read_header(src, &c, el, &nel, &format, err);
	if (st)
		return st;
	ply_reader r = {.src = src,
	                .format = format,
	                .text = c,
	                .err = err,
	                .p = (const unsigned char *)c.p,
	                .end = (const unsigned char *)src->data + src->size};
	uint32_t *idx = malloc(MAX_POLYGON * sizeof *idx);
	if (!idx)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	int seen_vertex = 0;
	for (int ei = 0; ei < nel && !st; ei++) {
		const ply_element *e = &el[ei];
		ply_roles ro = roles_of(e);
		if (ro.is_vertex && (ro.x < 0 || ro.y < 0 || ro.z < 0))
			st = header_error(
			    src, &c, "vertex element lacks x, y or z", err);
		else if (ro.is_face && ro.list < 0)
			st = header_error(
			    src, &c, "face element lacks vertex_indices", err);
		else if (ro.is_face && !seen_vertex)
			st = header_error(
			    src, &c, "face element before vertex element", err);
		seen_vertex |= ro.is_vertex;
		for (unsigned long i = 0; i < e->count && !st; i++)
			st = read_record(&r, e, &ro, i, idx);
	}
	free(idx);
	if (st)
		return st;
	/* data past the last element: the header's counts are wrong, and
	 * what they leave out is not dropped without a word */
	if (format == F_ASCII) {
		text_skip_space(&r.text);
		if (r.text.p < r.text.end)
			return err_fail_at(err, DRAPE_E_INPUT, src->path,
			                   r.text.line, text_column(&r.text),
			                   "data after the last element the "
			                   "header counts (are its counts "
			                   "right?)");
	} else {
		while (r.p < r.end && (*r.p == '\n' || *r.p == '\r' ||
		                       *r.p == ' ' || *r.p == '\t'))
			r.p++;
		if (r.p < r.end)
			return err_fail_at(
			    err, DRAPE_E_INPUT, src->path, 0, 0,
			    "%zu bytes after the last element the header "
			    "counts (are its counts right?)",
			    (size_t)(r.end - r.p));
	}
	return DRAPE_OK;
}
