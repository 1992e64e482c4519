/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Geomview OFF (and COFF/NOFF/CNOFF: extra per-vertex values ignored). */
#include "mesh.h"

#include "error_internal.h"

#include <stdlib.h>
#include <string.h>

enum { MAX_POLYGON = 4096 };

static drape_status expected(mesh_source *src, text_cursor *c, const char *what,
                             drape_error *err)
{
	return err_fail_at(err, DRAPE_E_INPUT, src->path, c->line,
	                   text_column(c), "expected %s", what);
}

drape_status mesh_read_off(mesh_source *src, drape_error *err)
{
	text_cursor c;
	text_init(&c, src->data, src->size);
	text_skip_space(&c);
	char word[16];
	text_word(&c, word, sizeof word);
	size_t wl = strlen(word);
	if (wl < 3 || strcmp(word + wl - 3, "OFF") != 0)
		return err_fail_at(err, DRAPE_E_INPUT, src->path, c.line, 1,
		                   "not an OFF file: it must start with "
		                   "'OFF'");
	unsigned long nv, nf, ne;
	text_skip_space(&c);
	if (!text_ulong(&c, &nv))
		return expected(src, &c, "the vertex count", err);
	text_skip_space(&c);
	if (!text_ulong(&c, &nf))
		return expected(src, &c, "the face count", err);
	text_skip_space(&c);
	if (!text_ulong(&c, &ne))
		return expected(src, &c, "the edge count", err);
	if (nv > src->size || nf > src->size)
		return err_fail_at(err, DRAPE_E_INPUT, src->path, c.line, 0,
		                   "counts (%lu vertices, %lu faces) exceed "
		                   "what the file can hold",
		                   nv, nf);
	text_next_line(&c);
	drape_status st = DRAPE_OK;
	for (unsigned long i = 0; i < nv && !st; i++) {
		double x, y, z;
		text_skip_space(&c);
		if (c.p >= c.end)
			return err_fail_at(err, DRAPE_E_INPUT, src->path,
			                   c.line, 0,
			                   "file ends after %lu of %lu "
			                   "vertices",
			                   i, nv);
		if (!text_double(&c, &x) || !text_double(&c, &y) ||
		    !text_double(&c, &z))
			return expected(src, &c, "three vertex coordinates",
			                err);
		st = mesh_add_vertex(src, x, y, z, c.line, err);
		text_next_line(&c);
	}
	uint32_t *idx = malloc(MAX_POLYGON * sizeof *idx);
	if (!idx)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	for (unsigned long i = 0; i < nf && !st; i++) {
		unsigned long n, v;
		text_skip_space(&c);
		if (c.p >= c.end) {
			st = err_fail_at(err, DRAPE_E_INPUT, src->path, c.line,
			                 0, "file ends after %lu of %lu faces",
			                 i, nf);
			break;
		}
		if (!text_ulong(&c, &n)) {
			st = expected(src, &c, "a face's vertex count", err);
			break;
		}
		if (n > MAX_POLYGON) {
			st =
			    err_fail_at(err, DRAPE_E_INPUT, src->path, c.line,
			                0, "face has %lu vertices (at most %d)",
			                n, MAX_POLYGON);
			break;
		}
		for (unsigned long k = 0; k < n && !st; k++) {
			if (!text_ulong(&c, &v))
				st = expected(src, &c, "a vertex index", err);
			else if (v >= nv)
				st = err_fail_at(
				    err, DRAPE_E_INPUT, src->path, c.line,
				    text_column(&c),
				    "vertex index %lu out of range (%lu "
				    "vertices)",
				    v, nv);
			else
				idx[k] = (uint32_t)v;
		}
		if (!st)
			st = mesh_add_polygon(src, idx, n, c.line, err);
		text_next_line(&c); /* ignore trailing colour values */
	}
	free(idx);
	/* more faces than the header counts: a wrong count, not data to
	 * drop without a word (comments after the last face are fine) */
	for (;;) {
		text_skip_space(&c);
		if (c.p < c.end && *c.p == '#')
			text_next_line(&c);
		else
			break;
	}
	if (!st && c.p < c.end)
		st = err_fail_at(err, DRAPE_E_INPUT, src->path, c.line,
		                 text_column(&c),
		                 "data after the last of the %lu faces the "
		                 "header counts (is its face count right?)",
		                 nf);
	return st;
}
