/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The offset (closest-point) grid as plain C arrays: OpenVDB's 8^3 leaf
 * nodes flattened into bricks, found through an open-addressing hash of
 * their origins.  Each brick keeps only its active voxels: their offsets
 * from the voxel centre to the closest point, quantised to 16 bits a
 * component in steps of a power of two of a voxel (1/8192 voxel for the
 * usual band of 3), found by the rank of their bit in the brick's mask.
 * Read-only once built; lookups allocate nothing and take no locks, so any
 * number of threads may sample one grid.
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
	int32_t *origin;     /* 3 per brick: index of its voxel (0,0,0) */
	uint64_t *mask;      /* 8 per brick: active voxels */
	uint32_t *rank;      /* 8 per brick: index in offset of the first active
	                        voxel of each mask word */
	int16_t *offset;     /* 3 per active voxel: closest point minus voxel
	                        centre, in units of offset_unit voxels */
	float offset_unit;   /* a power of two */
	size_t active_count; /* active voxels */
	/* While the grid is built: 3 * 512 floats per brick, the closest
	 * points in world space; grid_index packs them and frees this. */
	float *value;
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

/* After the bricks are filled: packs the active voxels' offsets (and frees
 * value), then builds the origin hash. */
drape_status grid_index(offset_grid *g, drape_error *err);

/* Offset packing on its own, for a reader that fills rank and offset
 * itself: the unit for offsets up to max_abs voxels. */
float grid_offset_unit(double max_abs);

/* The closest point (world) of active voxel v of brick b. */
void grid_voxel_point(const offset_grid *g, size_t b, unsigned v, float out[3]);

/* Set bits of w; inline bit arithmetic, since the baseline x86-64 target
 * has no popcnt instruction and the builtin would be a library call in the
 * lookups' inner loop. */
static inline unsigned grid_popcount64(uint64_t w)
{
	w -= (w >> 1) & UINT64_C(0x5555555555555555);
	w = (w & UINT64_C(0x3333333333333333)) +
	    ((w >> 2) & UINT64_C(0x3333333333333333));
	w = (w + (w >> 4)) & UINT64_C(0x0f0f0f0f0f0f0f0f);
	return (unsigned)((w * UINT64_C(0x0101010101010101)) >> 56);
}

/* Index in offset of active voxel v of brick b. */
static inline size_t grid_voxel_index(const offset_grid *g, size_t b,
                                      unsigned v)
{
	const uint64_t word = g->mask[8 * b + (v >> 6)];
	const uint64_t below = (UINT64_C(1) << (v & 63)) - 1;
	return (size_t)g->rank[8 * b + (v >> 6)] +
	       (size_t)grid_popcount64(word & below);
}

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
