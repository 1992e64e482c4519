/* SPDX-License-Identifier: GPL-3.0-or-later */
/* STL, binary or ASCII.  Every facet brings its own three vertices; the
 * open-edge search compares positions, so shared edges are still found. */
#include "mesh.h"

#include "error_internal.h"

#include <string.h>

static float le_float(const unsigned char *b)
{
	uint32_t u = (uint32_t)b[0] | (uint32_t)b[1] << 8 |
	             (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
	float f;
	memcpy(&f, &u, 4);
	return f;
}

static drape_status read_binary(mesh_source *src, size_t n, drape_error *err)
{
	const unsigned char *p = (const unsigned char *)src->data + 84;
	for (size_t i = 0; i < n; i++, p += 50) {
		for (int k = 0; k < 3; k++) {
			const unsigned char *v = p + 12 + 12 * k;
			drape_status st =
			    mesh_add_vertex(src, le_float(v), le_float(v + 4),
			                    le_float(v + 8), 0, err);
			if (st)
				return err_fail_at(
				    err, st, src->path, 0, 0, "facet %zu: %s",
				    i + 1,
				    st == DRAPE_E_INPUT
				        ? "NaN or infinite coordinate"
				        : "out of memory");
		}
		uint32_t idx[3] = {(uint32_t)(3 * i), (uint32_t)(3 * i + 1),
		                   (uint32_t)(3 * i + 2)};
		drape_status st = mesh_add_polygon(src, idx, 3, 0, err);
		if (st)
			return st;
	}
	return DRAPE_OK;
}

static drape_status read_ascii(mesh_source *src, drape_error *err)
{
	text_cursor c;
	text_init(&c, src->data, src->size);
	char w[32];
	size_t corners = 0;
	while (c.p < c.end) {
		text_skip_blanks(&c);
		text_word(&c, w, sizeof w);
		if (strcmp(w, "vertex") == 0) {
			double x, y, z;
			if (!text_double(&c, &x) || !text_double(&c, &y) ||
			    !text_double(&c, &z))
				return err_fail_at(
				    err, DRAPE_E_INPUT, src->path, c.line,
				    text_column(&c),
				    "expected three numbers after 'vertex'");
			drape_status st =
			    mesh_add_vertex(src, x, y, z, c.line, err);
			if (st)
				return st;
			corners++;
		} else if (strcmp(w, "endloop") == 0) {
			if (corners != 3)
				return err_fail_at(
				    err, DRAPE_E_INPUT, src->path, c.line, 0,
				    "facet has %zu vertices, STL needs 3",
				    corners);
			size_t nv = src->m->vertex_count - src->first_vertex;
			uint32_t idx[3] = {(uint32_t)(nv - 3),
			                   (uint32_t)(nv - 2),
			                   (uint32_t)(nv - 1)};
			drape_status st =
			    mesh_add_polygon(src, idx, 3, c.line, err);
			if (st)
				return st;
			corners = 0;
		}
		text_next_line(&c);
	}
	return DRAPE_OK;
}

drape_status mesh_read_stl(mesh_source *src, drape_error *err)
{
	if (src->size >= 84) {
		const unsigned char *b = (const unsigned char *)src->data + 80;
		size_t n = (size_t)b[0] | (size_t)b[1] << 8 |
		           (size_t)b[2] << 16 | (size_t)b[3] << 24;
		if (n <= (src->size - 84) / 50 && 84 + 50 * n == src->size)
			return read_binary(src, n, err);
	}
	if (src->size >= 5 && memcmp(src->data, "solid", 5) == 0)
		return read_ascii(src, err);
	return err_fail_at(err, DRAPE_E_INPUT, src->path, 0, 0,
	                   "not an STL file: neither binary (size 84 + 50 "
	                   "per facet) nor ASCII ('solid ...')");
}
