/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The inverse map tabulated at the offset grid's voxels.  A renderer asks
 * the map hundreds of thousands of times per frame, almost all inside the
 * edit; each exact query weighs some 30 to 60 points and projects their
 * blend onto the surface (about 0.5 us).  On one smooth sheet the whole
 * map, x(y) - y with the rotation sum q(y), is a smooth field at the scale
 * of sigma, which is several voxels: so it is evaluated once per voxel of
 * the narrow band where an edit reaches, and a query blends its eight
 * surrounding voxels.  A rigid motion on a plane is affine and comes out
 * exact; on a curved sheet the blend leaves the surface by about
 * h^2 / (8 radius), far below the grid's own accuracy.
 *
 * Where the projection fails (the blend lands out of the band) a voxel is
 * not tabulated, and where the eight voxels' values bend or spread too
 * much to blend (smooth_cell) the blend is not used: those queries are
 * exact.
 *
 * The table shares the grid's bricks: one table brick per grid brick that
 * an edit reaches, so a query finds its voxels with the grid's own brick
 * lookup (one, when its eight voxels share a brick).
 */
#include "map_internal.h"

#include "bake_internal.h"
#include "error_internal.h"
#include "grid.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#define TABLE_FIELDS 7 /* d[3], q[4] */
/* The widest spread and bend of a cell's values that it blends. */
#define BLEND_SPREAD_VOXELS 6.0f
#define BLEND_BEND_VOXELS 0.5f

void map_table_free(map_table *t)
{
	free(t->slot);
	free(t->value);
	free(t->moved);
	memset(t, 0, sizeof *t);
}

static void voxel_position(const offset_grid *g, size_t brick, unsigned v,
                           float p[3])
{
	const int32_t *o = g->origin + 3 * brick;
	int32_t idx[3] = {o[0] + (int32_t)(v >> 6),
	                  o[1] + (int32_t)((v >> 3) & 7),
	                  o[2] + (int32_t)(v & 7)};
	for (int a = 0; a < 3; a++)
		p[a] = (float)((double)idx[a] * g->voxel_size);
}

/* Whether an edit reaches any active voxel of the brick. */
static int brick_reached(const drape_map *m, const offset_grid *g, size_t brick)
{
	const uint64_t *mask = g->mask + 8 * brick;
	for (unsigned v = 0; v < GRID_BRICK_VOXELS; v++) {
		if (!grid_voxel_active(mask, v))
			continue;
		float p[3];
		voxel_position(g, brick, v, p);
		if (map_near_moved(m, p))
			return 1;
	}
	return 0;
}

drape_status map_table_build(drape_map *m, int threads, drape_error *err)
{
	const offset_grid *g = &m->bake->grid;
	map_table *t = &m->table;
	size_t bricks = g->brick_count;
	t->slot = malloc((bricks ? bricks : 1) * sizeof *t->slot);
	if (!t->slot)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the map's table");
	int nt = threads > 0 ? threads : omp_get_max_threads();
	/* which bricks: in parallel, then numbered in brick order */
#pragma omp parallel for schedule(dynamic, 16) num_threads(nt)
	for (size_t b = 0; b < bricks; b++)
		t->slot[b] = brick_reached(m, g, b) ? 0 : UINT32_MAX;
	size_t count = 0;
	for (size_t b = 0; b < bricks; b++)
		if (t->slot[b] != UINT32_MAX)
			t->slot[b] = (uint32_t)count++;
	if (!count)
		return DRAPE_OK;
	t->value =
	    malloc(count * TABLE_FIELDS * GRID_BRICK_VOXELS * sizeof(float));
	t->moved = calloc(count * 8, sizeof(uint64_t));
	if (!t->value || !t->moved) {
		map_table_free(t);
		return err_fail(
		    err, DRAPE_E_NOMEM,
		    "out of memory for the map's table (%zu bricks)", count);
	}
	t->count = count;
	/* each voxel on its own: the same table for any thread count */
#pragma omp parallel for schedule(dynamic, 4) num_threads(nt)
	for (size_t b = 0; b < bricks; b++) {
		uint32_t s = t->slot[b];
		if (s == UINT32_MAX)
			continue;
		float *val =
		    t->value + (size_t)s * TABLE_FIELDS * GRID_BRICK_VOXELS;
		uint64_t *moved = t->moved + 8 * (size_t)s;
		const uint64_t *mask = g->mask + 8 * b;
		for (unsigned v = 0; v < GRID_BRICK_VOXELS; v++) {
			float p[3], d[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1};
			int ok = 0;
			if (grid_voxel_active(mask, v)) {
				voxel_position(g, b, v, p);
				ok = map_blend_exact(m, p, d, q);
			}
			if (ok) {
				float blend[3] = {p[0] + d[0], p[1] + d[1],
				                  p[2] + d[2]},
				      on[3];
				ok = grid_project(g, blend, on);
				for (int a = 0; a < 3; a++)
					d[a] = on[a] - p[a];
			}
			for (int a = 0; a < 3; a++)
				val[a * GRID_BRICK_VOXELS + v] = ok ? d[a] : 0;
			for (int a = 0; a < 4; a++)
				val[(3 + a) * GRID_BRICK_VOXELS + v] = q[a];
			if (ok)
				moved[v >> 6] |= (uint64_t)1 << (v & 63);
		}
	}
	return DRAPE_OK;
}

/* The table slot and voxel offset of voxel (i, j, k) if it is tabulated. */
static int find_voxel(const drape_map *m, int32_t i, int32_t j, int32_t k,
                      uint32_t *slot, unsigned *v)
{
	long b = grid_find_brick(&m->bake->grid, i, j, k);
	if (b < 0 || m->table.slot[b] == UINT32_MAX)
		return 0;
	*slot = m->table.slot[b];
	*v = (unsigned)(((i & 7) << 6) | ((j & 7) << 3) | (k & 7));
	return grid_voxel_active(m->table.moved + 8 * (size_t)*slot, *v);
}

/*
 * Whether the eight voxels' displacements are smooth enough to blend.  A
 * steep but smooth field (where an edit compresses the cloth, the map
 * takes its signal from several voxels apart for voxels side by side) is
 * nearly affine over one cell, and the blend of an affine field is exact;
 * what the blend gets wrong is its bend, the part of the eight values that
 * is not affine.  So the cell is refused where that bend passes half a
 * voxel (the blend's error is a quarter of it), or where the values spread
 * over more than BLEND_SPREAD_VOXELS (voxels taking their signal from two
 * sheets, at a crease, or a map too steep to trust a cell to).  Corner c
 * is voxel (c >> 2 & 1, c >> 1 & 1, c & 1).
 */
static int smooth_cell(const float *const val[8], const unsigned off[8],
                       float h)
{
	for (int a = 0; a < 3; a++) {
		float v[8], lo, hi;
		for (int c = 0; c < 8; c++)
			v[c] = val[c][a * GRID_BRICK_VOXELS + off[c]];
		lo = hi = v[0];
		for (int c = 1; c < 8; c++) {
			lo = v[c] < lo ? v[c] : lo;
			hi = v[c] > hi ? v[c] : hi;
		}
		if (hi - lo > BLEND_SPREAD_VOXELS * h)
			return 0;
		/* the cross differences of each pair of axes, on both faces */
		const float bend[6] = {
		    v[6] - v[4] - v[2] + v[0], v[7] - v[5] - v[3] + v[1],
		    v[5] - v[4] - v[1] + v[0], v[7] - v[6] - v[3] + v[2],
		    v[3] - v[2] - v[1] + v[0], v[7] - v[6] - v[5] + v[4]};
		for (int e = 0; e < 6; e++)
			if (fabsf(bend[e]) > BLEND_BEND_VOXELS * h)
				return 0;
	}
	return 1;
}

int map_table_blend(const drape_map *m, const float p[3], float d[3],
                    float qs[4])
{
	const double inv = 1.0 / m->bake->grid.voxel_size;
	int32_t base[3];
	float f[3];
	for (int a = 0; a < 3; a++) {
		double u = (double)p[a] * inv, fl = floor(u);
		if (!(fabs(fl) < 1e9))
			return 0;
		base[a] = (int32_t)fl;
		f[a] = (float)(u - fl);
	}
	const float *val[8];
	unsigned off[8];
	/* the eight voxels share one brick unless the cell straddles two */
	int one_brick =
	    (base[0] & 7) != 7 && (base[1] & 7) != 7 && (base[2] & 7) != 7;
	uint32_t slot[8];
	if (one_brick) {
		if (!find_voxel(m, base[0], base[1], base[2], &slot[0],
		                &off[0]))
			return 0;
		const uint64_t *moved = m->table.moved + 8 * (size_t)slot[0];
		for (int c = 1; c < 8; c++) {
			slot[c] = slot[0];
			off[c] = off[0] + (unsigned)(((c >> 2) & 1) << 6) +
			         (unsigned)(((c >> 1) & 1) << 3) +
			         (unsigned)(c & 1);
			if (!grid_voxel_active(moved, off[c]))
				return 0;
		}
	} else {
		for (int c = 0; c < 8; c++)
			if (!find_voxel(m, base[0] + ((c >> 2) & 1),
			                base[1] + ((c >> 1) & 1),
			                base[2] + (c & 1), &slot[c], &off[c]))
				return 0;
	}
	for (int c = 0; c < 8; c++)
		val[c] = m->table.value +
		         (size_t)slot[c] * TABLE_FIELDS * GRID_BRICK_VOXELS;
	if (!smooth_cell(val, off, (float)m->bake->grid.voxel_size))
		return 0;
	float w[8];
	for (int c = 0; c < 8; c++)
		w[c] = ((c >> 2) & 1 ? f[0] : 1 - f[0]) *
		       ((c >> 1) & 1 ? f[1] : 1 - f[1]) *
		       (c & 1 ? f[2] : 1 - f[2]);
	for (int a = 0; a < TABLE_FIELDS; a++) {
		float sum = 0;
		for (int c = 0; c < 8; c++)
			sum += w[c] * val[c][a * GRID_BRICK_VOXELS + off[c]];
		if (a < 3)
			d[a] = sum;
		else
			qs[a - 3] = sum;
	}
	return 1;
}
