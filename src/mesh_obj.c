/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Wavefront OBJ: `v` and `f` records; everything else is ignored. */
#include "mesh.h"

#include "error_internal.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_POLYGON = 4096 };

/* A face corner "v", "v/vt", "v//vn" or "v/vt/vn"; negative is relative. */
static int parse_corner(text_cursor *c, long nv, uint32_t *out)
{
	const char *s = c->p;
	char *e;
	errno = 0;
	long v = strtol(s, &e, 10);
	if (e == s || errno)
		return -1;
	while (e < c->end && *e != ' ' && *e != '\t' && *e != '\r' &&
	       *e != '\n') {
		if (*e != '/' && *e != '-' && (*e < '0' || *e > '9'))
			return -1;
		e++;
	}
	c->p = e;
	if (v < 0)
		v = nv + v + 1;
	if (v <= 0 || v > UINT32_MAX)
		return -2;
	*out = (uint32_t)(v - 1);
	return 0;
}

drape_status mesh_read_obj(mesh_source *src, drape_error *err)
{
	text_cursor c;
	text_init(&c, src->data, src->size);
	uint32_t *idx = malloc(MAX_POLYGON * sizeof *idx);
	if (!idx)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	drape_status st = DRAPE_OK;
	while (!st && c.p < c.end) {
		char key[8];
		text_skip_blanks(&c);
		int col = text_column(&c);
		size_t len = text_word(&c, key, sizeof key);
		if (len == 1 && key[0] == 'v') {
			double x, y, z;
			if (!text_double(&c, &x) || !text_double(&c, &y) ||
			    !text_double(&c, &z)) {
				st = err_fail_at(err, DRAPE_E_INPUT, src->path,
				                 c.line, text_column(&c),
				                 "expected three numbers after "
				                 "'v'");
				break;
			}
			st = mesh_add_vertex(src, x, y, z, c.line, err);
		} else if (len == 1 && key[0] == 'f') {
			long nv =
			    (long)(src->m->vertex_count - src->first_vertex);
			size_t n = 0;
			for (;;) {
				text_skip_blanks(&c);
				if (text_at_line_end(&c))
					break;
				int ccol = text_column(&c);
				if (n == MAX_POLYGON) {
					st = err_fail_at(
					    err, DRAPE_E_INPUT, src->path,
					    c.line, ccol,
					    "face has more than %d vertices",
					    MAX_POLYGON);
					break;
				}
				int r = parse_corner(&c, nv, &idx[n]);
				if (r == -1) {
					st = err_fail_at(
					    err, DRAPE_E_INPUT, src->path,
					    c.line, ccol,
					    "expected a vertex index");
					break;
				}
				if (r == -2) {
					st = err_fail_at(
					    err, DRAPE_E_INPUT, src->path,
					    c.line, ccol,
					    "vertex index out of range (%ld "
					    "vertices so far)",
					    nv);
					break;
				}
				n++;
			}
			if (!st)
				st = mesh_add_polygon(src, idx, n, c.line, err);
		} else {
			(void)
			    col; /* vn, vt, o, g, s, usemtl, l, ...: ignored */
		}
		text_next_line(&c);
	}
	free(idx);
	return st;
}
