/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The offset (closest-point) grid as plain C arrays: OpenVDB's 8^3 leaf
 * nodes flattened into bricks, found through an open-addressing hash of
 * their origins.  Read-only once built; lookups allocate nothing and take no
 * locks, so any number of threads may sample one grid.
 */
#ifndef DRAPE_GRID_H
#define DRAPE_GRID_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GRID_BRICK_LOG2 3
#define GRID_BRICK_DIM DRAPE_BRICK_DIM
#define GRID_BRICK_VOXELS DRAPE_BRICK_VOXELS

/* Voxel (x, y, z) of a brick sits at offset x*64 + y*8 + z, as in OpenVDB. */
typedef struct offset_grid {
	double voxel_size; /* world = index * voxel_size (voxel centres) */
	size_t brick_count;
	int32_t *origin; /* 3 per brick: index of its voxel (0,0,0) */
	uint64_t *mask;  /* 8 per brick: active voxels */
	float *value;    /* 3 * 512 per brick: closest point, world space */
	/* hash of brick origins -> brick index (UINT32_MAX: empty slot) */
	size_t table_size;
	uint32_t *table;
} offset_grid;

void grid_init(offset_grid *g);
void grid_free(offset_grid *g);

/* Allocates room for n bricks (origins, masks, zeroed values). */
drape_status grid_alloc(offset_grid *g, size_t n, drape_error *err);

/* Removes bricks without active voxels, keeping the others' order. */
void grid_drop_empty_bricks(offset_grid *g);

/* Builds the origin hash after the bricks are filled. */
drape_status grid_index(offset_grid *g, drape_error *err);

/* Brick holding voxel (i, j, k), or -1. */
long grid_find_brick(const offset_grid *g, int32_t i, int32_t j, int32_t k);

size_t grid_active_voxels(const offset_grid *g);

/* What grid_closest found. */
enum {
	GRID_OUTSIDE = 0, /* all eight corners inactive: outside the band */
	GRID_SMOOTH = 1,  /* the corners see one smooth sheet */
	GRID_CREASE = 2   /* they may see two sheets: the blend may lie off
	                     the surface, and a second lookup from it helps */
};
#define GRID_SPREAD_VOXELS 2.0f

/*
 * Closest surface point to p: p plus the trilinear interpolation of the
 * eight surrounding voxels' offsets to their closest points; inactive
 * corners are left out and the weights renormalised.  Returns one of the
 * GRID_ values above (0 when p is outside the narrow band).
 */
int grid_closest(const offset_grid *g, const float p[3], float out[3]);

/*
 * The surface point for p: grid_closest, and where the cell sees a crease
 * a second lookup from that answer (the trilinear blend of floor and wall
 * points lies inside the corner, and from there the blend is much closer).
 * Returns 0 outside the band.
 */
int grid_project(const offset_grid *g, const float p[3], float out[3]);

/* The surface step from p to q (solve.c). */
void grid_surface_step(const offset_grid *g, const float p[3], float q[3],
                       float ws);

static inline int grid_voxel_active(const uint64_t *mask, unsigned offset)
{
	return (int)((mask[offset >> 6] >> (offset & 63)) & 1u);
}

#ifdef __cplusplus
}
#endif

#endif
