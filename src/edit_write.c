/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The canonical literal form of drape { } blocks.  Numbers are written in
 * the shortest form that reads back to the same double. */
#include "edit_internal.h"

#include "atomic_file.h"
#include "error_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct out {
	char *buf;
	size_t len, cap;
	int failed;
} out;

static void put(out *o, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static void put(out *o, const char *fmt, ...)
{
	if (o->failed)
		return;
	if (!o->buf) {
		o->buf = malloc(1024);
		if (!o->buf) {
			o->failed = 1;
			return;
		}
		o->cap = 1024;
	}
	for (;;) {
		va_list ap;
		va_start(ap, fmt);
		int n = vsnprintf(o->buf + o->len, o->cap - o->len, fmt, ap);
		va_end(ap);
		if (n < 0) {
			o->failed = 1;
			return;
		}
		if ((size_t)n < o->cap - o->len) {
			o->len += (size_t)n;
			return;
		}
		size_t cap = 2 * o->cap + (size_t)n + 256;
		char *b = realloc(o->buf, cap);
		if (!b) {
			o->failed = 1;
			return;
		}
		o->buf = b;
		o->cap = cap;
	}
}

static void put_number(out *o, double v)
{
	char s[40];
	for (int prec = 1; prec <= 17; prec++) {
		snprintf(s, sizeof s, "%.*g", prec, v);
		if (strtod(s, NULL) == v)
			break;
	}
	if (strcmp(s, "-0") == 0)
		strcpy(s, "0");
	put(o, "%s", s);
}

static void put_vector(out *o, const double v[3])
{
	put(o, "<");
	put_number(o, v[0]);
	put(o, ", ");
	put_number(o, v[1]);
	put(o, ", ");
	put_number(o, v[2]);
	put(o, ">");
}

static void put_vectors(out *o, const double *v, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		if (i)
			put(o, ", ");
		put_vector(o, v + 3 * i);
	}
}

/* ` object A, B` and the end of the component's line. */
static void put_objects(out *o, const edit_objects *list)
{
	for (size_t i = 0; i < list->count; i++)
		put(o, i ? ", %s" : " object %s", list->names[i]);
	put(o, "\n");
}

static void put_block(out *o, const drape_edit *e)
{
	put(o, "drape {\n");
	if (e->bake) {
		put(o, "  bake \"");
		for (const char *c = e->bake; *c; c++)
			put(o, *c == '"' || *c == '\\' ? "\\%c" : "%c", *c);
		put(o, "\"\n");
	}
	for (unsigned bit = 0; bit < 6; bit++) {
		unsigned c = 1u << bit;
		if (!(e->components & c))
			continue;
		if (c == DRAPE_SHADOW && e->light_count) {
			for (size_t i = 0; i < e->light_count; i++) {
				put(o, "  shadow light %d", e->lights[i]);
				put_objects(o, &e->light_objects[i]);
			}
		} else {
			put(o, "  %s", drape_component_name(c));
			put_objects(o, &e->objects[bit]);
		}
	}
	if (e->follow)
		put(o, "  follow %s\n", e->follow);
	for (size_t i = 0; i < e->constraint_count; i++) {
		const drape_constraint *c = &e->constraints[i];
		if (c->kind == DRAPE_PIN) {
			put(o, "  pin  ");
			put_vector(o, c->from);
		} else {
			put(o, "  drag ");
			put_vector(o, c->from);
			put(o, ", ");
			put_vector(o, c->to);
		}
		put(o, "\n");
	}
	if (e->region.present) {
		put(o, "  region { ");
		put_vector(o, e->region.center);
		put(o, ", ");
		put_number(o, e->region.radius);
		put(o, "%s }\n", e->region.geodesic ? " geodesic" : "");
	}
	for (size_t i = 0; i < e->sketch_count; i++) {
		const drape_sketch *s = &e->sketches[i];
		put(o, "  sketch { from ");
		put_vectors(o, s->from, s->from_count);
		put(o, "\n           to ");
		put_vectors(o, s->to, s->to_count);
		put(o, " samples %d }\n", s->samples);
	}
	if (e->w_distance != EDIT_DEFAULT_DISTANCE_WEIGHT ||
	    e->w_surface != EDIT_DEFAULT_SURFACE_WEIGHT) {
		put(o, "  weights { distance ");
		put_number(o, e->w_distance);
		put(o, " surface ");
		put_number(o, e->w_surface);
		put(o, " }\n");
	}
	if (e->vcycles != EDIT_DEFAULT_VCYCLES)
		put(o, "  vcycles %d\n", e->vcycles);
	put(o, "}\n");
}

/* Hands the text written to o over, or fails when a write ran out of
 * memory. */
static drape_status take_text(out *o, char **text, drape_error *err)
{
	if (o->failed) {
		free(o->buf);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	*text = o->buf;
	return DRAPE_OK;
}

drape_status drape_edits_format(const drape_edit_list *l, char **text,
                                drape_error *err)
{
	drape_error_clear(err);
	if (!l || !text)
		return err_fail(err, DRAPE_E_INVALID, "no edits");
	out o = {0};
	put(&o,
	    "// drape edits (canonical form; valid in povray-drape scenes)\n");
	for (size_t i = 0; i < l->count; i++) {
		if (i)
			put(&o, "\n");
		put_block(&o, l->edits[i]);
	}
	return take_text(&o, text, err);
}

drape_status drape_edit_format(const drape_edit *e, char **text,
                               drape_error *err)
{
	drape_error_clear(err);
	if (!e || !text)
		return err_fail(err, DRAPE_E_INVALID, "no edit");
	out o = {0};
	put_block(&o, e);
	return take_text(&o, text, err);
}

drape_status drape_edits_write(const drape_edit_list *l, const char *path,
                               drape_error *err)
{
	char *text;
	drape_status st = drape_edits_format(l, &text, err);
	if (st)
		return st;
	st = file_write_atomic(path, text, strlen(text), err);
	free(text);
	return st;
}

drape_status drape_edits_save(const drape_edit_list *l, const char *path,
                              const char *backup, drape_error *err)
{
	drape_error_clear(err);
	if (!l || !path)
		return err_fail(err, DRAPE_E_INVALID, "no edits or path");
	struct stat sb;
	if (backup && stat(path, &sb) == 0) {
		char *old = NULL;
		size_t size = 0;
		drape_status st = file_read_all(path, &old, &size, err);
		if (!st)
			st = file_write_atomic(backup, old, size, err);
		free(old);
		if (st)
			return st;
	}
	return drape_edits_write(l, path, err);
}
