/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The inverse map's insides, shared by its build (map.c), its blend
 * (map_blend.c), its table (map_table.c) and its queries (map_eval.c).
 */
#ifndef DRAPE_MAP_INTERNAL_H
#define DRAPE_MAP_INTERNAL_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>

/* The map tabulated at the offset grid's voxels (map_table.c): per brick
 * of the grid that an edit reaches, the map's displacement x - y (after
 * the projection) and rotation sum at each of its 512 voxels. */
typedef struct map_table {
	uint32_t *slot;  /* per grid brick: its table brick, or UINT32_MAX */
	size_t count;    /* table bricks */
	float *value;    /* 7 * 512 per table brick: d[3], q[4], each 512 */
	uint64_t *moved; /* 8 per table brick: voxels tabulated (the map
	                    moves them, and projects them smoothly) */
} map_table;

struct drape_map {
	const struct drape_bake *bake;
	const struct drape_solution *solution;
	double sigma, radius;
	float inv_r2;
	/* cells */
	double origin[3], inv_cell;
	int32_t dim[3];
	uint32_t
	    *start; /* per cell, +1: its points are [start[c], start[c+1]) */
	uint8_t *near_moved; /* a moved point in the cell or a neighbour */
	/* points in cell order, each attribute its own array so that the
	 * scan of a run of points vectorises */
	size_t count, moved_count;
	float *gx, *gy, *gz; /* deformed position */
	float *m[9];         /* G - I, row-major: G = R^T, or the fitted
	                        local inverse deformation (map_fit.c) */
	float *t[3];         /* g - g~ */
	float *q[4];         /* R^-1 as a quaternion, w >= 0 */
	float *moved;        /* 1 or 0 */
	map_table table;     /* empty unless opt->tabulate */
};

/* Points a scan step weighs at once; the point arrays carry this many
 * minus one zeros of padding after the last point. */
#define MAP_SCAN_LANES 4

/* Cell (i, j, k) in the cell arrays, k fastest. */
static inline size_t map_cell_index(const struct drape_map *m, int32_t i,
                                    int32_t j, int32_t k)
{
	return ((size_t)i * (size_t)m->dim[1] + (size_t)j) * (size_t)m->dim[2] +
	       (size_t)k;
}

/* The cell of p, or 0 when p lies in the outer ring of cells, out of
 * every point's reach. */
int map_inner_cell(const struct drape_map *m, const float p[3], int32_t c[3]);

/* The blend at p, whose cell c (map_inner_cell) is near a moved point;
 * 0 when no moved point weighs in (map_blend_exact's contract). */
int map_blend_in_cell(const struct drape_map *m, const float p[3],
                      const int32_t c[3], float d[3], float qs[4]);

/* The blend at p before its projection onto the surface: displacement
 * d = x~ - p and the rotation sum qs (unnormalised).  0 where the map is
 * the identity at p. */
int map_blend_exact(const struct drape_map *m, const float p[3], float d[3],
                    float qs[4]);

/* x - p and the rotation sum from the table, trilinear between the eight
 * voxels around p: the whole map, projection included.  0 unless all eight
 * are tabulated and agree (then ask map_blend_exact). */
int map_table_blend(const struct drape_map *m, const float p[3], float d[3],
                    float qs[4]);

drape_status map_table_build(struct drape_map *m, int threads,
                             drape_error *err);
void map_table_free(map_table *t);

/* Each moved point's guess made affine (map_fit.c): m becomes G - I, G
 * the point's local inverse deformation fitted to its neighbours.
 * order[k]: the solution's index of point k. */
void map_fit_affine(struct drape_map *m, const uint32_t *order, int threads);

/* Whether p's cell of the map (or a neighbour) holds a moved point. */
int map_near_moved(const struct drape_map *m, const float p[3]);

#endif
