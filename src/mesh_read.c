/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "mesh.h"

#include "atomic_file.h"
#include "error_internal.h"
#include "hash.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

void mesh_init(mesh *m)
{
	memset(m, 0, sizeof *m);
}

void mesh_free(mesh *m)
{
	free(m->xyz);
	free(m->tri);
	free(m->object);
	free(m->open_edges);
	free(m->open_vertex);
	mesh_init(m);
}

static int grow(void **p, size_t *capacity, size_t need, size_t elem)
{
	if (need <= *capacity)
		return 0;
	size_t cap = *capacity ? *capacity : 1024;
	while (cap < need) {
		if (cap > SIZE_MAX / 2 / elem)
			return -1;
		cap *= 2;
	}
	void *q = realloc(*p, cap * elem);
	if (!q)
		return -1;
	*p = q;
	*capacity = cap;
	return 0;
}

drape_status mesh_add_vertex(mesh_source *src, double x, double y, double z,
                             int line, drape_error *err)
{
	mesh *m = src->m;
	if (!isfinite(x) || !isfinite(y) || !isfinite(z))
		return drape_fail_at(err, DRAPE_E_INPUT, src->path, line, 0,
		                     "vertex %zu has a NaN or infinite "
		                     "coordinate",
		                     m->vertex_count - src->first_vertex + 1);
	if (m->vertex_count >= UINT32_MAX)
		return drape_fail_at(err, DRAPE_E_INPUT, src->path, line, 0,
		                     "more than 2^32 vertices");
	if (grow((void **)&m->xyz, &m->vertex_capacity, m->vertex_count + 1,
	         3 * sizeof(double)))
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory reading %s",
		                  src->path);
	double *v = m->xyz + 3 * m->vertex_count++;
	v[0] = x;
	v[1] = y;
	v[2] = z;
	return DRAPE_OK;
}

static int is_degenerate(const double *a, const double *b, const double *c)
{
	double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
	double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
	double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
	               u[0] * v[1] - u[1] * v[0]};
	return n[0] == 0 && n[1] == 0 && n[2] == 0;
}

drape_status mesh_add_polygon(mesh_source *src, const uint32_t *idx,
                              size_t n, int line, drape_error *err)
{
	mesh *m = src->m;
	size_t nv = m->vertex_count - src->first_vertex;
	src->faces++;
	if (n < 3)
		return drape_fail_at(err, DRAPE_E_INPUT, src->path, line, 0,
		                     "face %zu has %zu vertices, at least 3 are "
		                     "needed",
		                     src->faces, n);
	for (size_t i = 0; i < n; i++)
		if (idx[i] >= nv)
			return drape_fail_at(
			    err, DRAPE_E_INPUT, src->path, line, 0,
			    "face %zu refers to a vertex beyond the %zu "
			    "vertices read",
			    src->faces, nv);
	if (grow((void **)&m->tri, &m->triangle_capacity,
	         m->triangle_count + n - 2, 3 * sizeof(uint32_t)))
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory reading %s",
		                  src->path);
	/* object[] shares tri's capacity; keep both arrays the same size. */
	void *o = realloc(m->object, m->triangle_capacity * sizeof(uint32_t));
	if (!o)
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory reading %s",
		                  src->path);
	m->object = o;
	uint32_t base = (uint32_t)src->first_vertex;
	for (size_t k = 1; k + 1 < n; k++) {
		uint32_t a = base + idx[0], b = base + idx[k],
		         c = base + idx[k + 1];
		if (a == b || b == c || a == c ||
		    is_degenerate(m->xyz + 3 * a, m->xyz + 3 * b,
		                  m->xyz + 3 * c)) {
			m->degenerate++;
			continue;
		}
		uint32_t *t = m->tri + 3 * m->triangle_count;
		t[0] = a;
		t[1] = b;
		t[2] = c;
		m->object[m->triangle_count++] = src->object;
	}
	return DRAPE_OK;
}

drape_status mesh_read_file(mesh *m, const char *path, uint32_t object,
                            mesh_file_stats *stats, drape_error *err)
{
	const char *dot = strrchr(path, '.');
	const char *slash = strrchr(path, '/');
	if (dot && slash && dot < slash)
		dot = NULL;
	drape_status (*reader)(mesh_source *, drape_error *) = NULL;
	if (dot && strcasecmp(dot, ".obj") == 0)
		reader = mesh_read_obj;
	else if (dot && strcasecmp(dot, ".off") == 0)
		reader = mesh_read_off;
	else if (dot && strcasecmp(dot, ".ply") == 0)
		reader = mesh_read_ply;
	else if (dot && strcasecmp(dot, ".stl") == 0)
		reader = mesh_read_stl;
	else
		return drape_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                     "unknown mesh format '%s' (expected .obj, "
		                     ".ply, .off or .stl)",
		                     dot ? dot : "(no extension)");

	mesh_source src = {.path = path, .m = m, .object = object};
	char *data = NULL;
	drape_status st = drape_read_file(path, &data, &src.size, err);
	if (st)
		return st;
	src.data = data;
	src.first_vertex = m->vertex_count;
	size_t first_triangle = m->triangle_count, degenerate = m->degenerate;

	if (src.size == 0)
		st = drape_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "the file is empty");
	else
		st = reader(&src, err);
	if (!st && m->triangle_count == first_triangle)
		st = drape_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "no triangles (%zu faces read, %zu "
		                   "degenerate)",
		                   src.faces, m->degenerate - degenerate);
	if (!st && stats) {
		stats->vertices = m->vertex_count - src.first_vertex;
		stats->triangles = m->triangle_count - first_triangle;
		stats->degenerate = m->degenerate - degenerate;
		stats->checksum = drape_fnv1a64(data, src.size);
	}
	if (st) { /* leave m as it was before this file */
		m->vertex_count = src.first_vertex;
		m->triangle_count = first_triangle;
		m->degenerate = degenerate;
	}
	free(data);
	return st;
}

/* ---- text cursor ---------------------------------------------------------- */

void text_init(text_cursor *c, const char *data, size_t size)
{
	c->p = data;
	c->end = data + size;
	c->line = 1;
	c->line_start = data;
}

int text_column(const text_cursor *c)
{
	return (int)(c->p - c->line_start) + 1;
}

void text_skip_blanks(text_cursor *c)
{
	while (c->p < c->end && (*c->p == ' ' || *c->p == '\t' ||
	                         *c->p == '\r' || *c->p == '\f' ||
	                         *c->p == '\v'))
		c->p++;
	if (c->p < c->end && *c->p == '#')
		while (c->p < c->end && *c->p != '\n')
			c->p++;
}

void text_next_line(text_cursor *c)
{
	while (c->p < c->end && *c->p != '\n')
		c->p++;
	if (c->p < c->end) {
		c->p++;
		c->line++;
		c->line_start = c->p;
	}
}

void text_skip_space(text_cursor *c)
{
	for (;;) {
		text_skip_blanks(c);
		if (c->p < c->end && *c->p == '\n')
			text_next_line(c);
		else
			return;
	}
}

int text_at_line_end(const text_cursor *c)
{
	return c->p >= c->end || *c->p == '\n';
}

size_t text_word(text_cursor *c, char *buf, size_t size)
{
	text_skip_blanks(c);
	size_t n = 0;
	while (c->p < c->end && !isspace((unsigned char)*c->p)) {
		if (n + 1 < size)
			buf[n++] = *c->p;
		c->p++;
	}
	if (size)
		buf[n < size ? n : size - 1] = '\0';
	return n;
}

int text_double(text_cursor *c, double *out)
{
	text_skip_blanks(c);
	if (c->p >= c->end || isspace((unsigned char)*c->p))
		return 0;
	char *e;
	double v = strtod(c->p, &e);
	if (e == c->p || e > c->end ||
	    (e < c->end && !isspace((unsigned char)*e)))
		return 0;
	c->p = e;
	*out = v;
	return 1;
}

int text_ulong(text_cursor *c, unsigned long *out)
{
	text_skip_blanks(c);
	if (c->p >= c->end || !isdigit((unsigned char)*c->p))
		return 0;
	char *e;
	errno = 0;
	unsigned long v = strtoul(c->p, &e, 10);
	if (errno || e == c->p || e > c->end ||
	    (e < c->end && !isspace((unsigned char)*e)))
		return 0;
	c->p = e;
	*out = v;
	return 1;
}
