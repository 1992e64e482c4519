/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The inverse map's queries, x = g^-1(y): the identity fast path (one
 * byte per cell), the table where it vouches for its cell, else the exact
 * blend, then the projection onto the surface (paper 4.5).  Read-only:
 * any number of threads may query one map.
 */
#include "drape.h"

#include "bake_internal.h"
#include "grid.h"
#include "map_internal.h"

#include <math.h>
#include <omp.h>
#include <string.h>

static void identity(const float y[3], float x[3], float q[4])
{
	memmove(x, y, 3 * sizeof *x);
	if (q) {
		q[0] = q[1] = q[2] = 0;
		q[3] = 1;
	}
}

static void normalize_quat(const float qs[4], float q[4])
{
	float len = sqrtf(qs[0] * qs[0] + qs[1] * qs[1] + qs[2] * qs[2] +
	                  qs[3] * qs[3]);
	for (int e = 0; e < 4; e++)
		q[e] = qs[e] / len;
}

int drape_map_reaches(const drape_map *m, const float y[3])
{
	return map_near_moved(m, y);
}

int drape_map_eval(const drape_map *m, const float y[3], float x[3], float q[4])
{
	float p[3] = {y[0], y[1], y[2]}, d[3], qs[4];
	int32_t c[3];
	/* the identity fast path: one byte */
	if (!map_inner_cell(m, p, c) ||
	    !m->near_moved[map_cell_index(m, c[0], c[1], c[2])]) {
		identity(y, x, q);
		return 0;
	}
	if (m->table.count && map_table_blend(m, p, d, qs)) {
		for (int a = 0; a < 3; a++)
			x[a] = p[a] + d[a];
		if (q)
			normalize_quat(qs, q);
		return 1;
	}
	if (!map_blend_in_cell(m, p, c, d, q ? qs : NULL)) {
		identity(y, x, q);
		return 0;
	}
	float blend[3] = {p[0] + d[0], p[1] + d[1], p[2] + d[2]};
	/* onto the surface.  A blend of guesses from two sheets (floor and
	 * wall, where an edit piles the cloth at a crease) can land out of
	 * the band, in the air between them: then it slides there from y,
	 * which is on the surface, by the solver's surface step, and lands on
	 * the sheet the step meets.  Past an open edge it floats on in the
	 * edge's plane, as the points do. */
	float on[3];
	if (grid_project(&m->bake->grid, blend, on)) {
		memcpy(blend, on, sizeof on);
	} else {
		grid_surface_step(&m->bake->grid, p, blend, 1.0f);
		if (grid_project(&m->bake->grid, blend, on))
			memcpy(blend, on, sizeof on);
	}
	memcpy(x, blend, sizeof blend);
	if (q)
		normalize_quat(qs, q);
	return 1;
}

void drape_map_eval_batch(const drape_map *m, size_t n, const float *yx,
                          const float *yy, const float *yz, float *xx,
                          float *xy, float *xz, float *q, int threads)
{
	int nt = threads > 0 ? threads : omp_get_max_threads();
	/* blocks of queries, so neighbouring pixels share cache lines */
#pragma omp parallel for schedule(dynamic, 1024) num_threads(nt)
	for (size_t i = 0; i < n; i++) {
		float y[3] = {yx[i], yy[i], yz[i]}, x[3];
		drape_map_eval(m, y, x, q ? q + 4 * i : NULL);
		xx[i] = x[0];
		xy[i] = x[1];
		xz[i] = x[2];
	}
}
