/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The offset (closest-point) grid as plain C arrays: OpenVDB's 8^3 leaf
 * nodes flattened into bricks, found through an open-addressing hash of
 * their origins.  Each brick keeps only its active voxels' offsets from the
 * voxel centre to the closest point, in voxels: an affine fit over the
 * brick (exact on a plane) plus each voxel's residual, 8 bits a component
 * where the residuals are small enough for steps of under 0.0115 voxel
 * (within 0.01 voxel), 16 bits elsewhere (grid_pack.c).  Read-only once
 * built; lookups allocate nothing and take no locks, so any number of
 * threads may sample one grid.
 */
#ifndef DRAPE_GRID_H
#define DRAPE_GRID_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GRID_BRICK_LOG2 3
#define GRID_BRICK_DIM DRAPE_BRICK_DIM
#define GRID_BRICK_VOXELS DRAPE_BRICK_VOXELS

typedef struct grid_slot {
	int32_t origin[3];
	uint32_t brick;
} grid_slot;

/* A brick's code (drape.h documents the layout for ports). */
typedef drape_grid_code grid_code;
#define GRID_WIDE_START UINT32_C(0x80000000) /* start's bit: 16 bits */

/* Voxel (x, y, z) of a brick sits at offset x*64 + y*8 + z, as in OpenVDB. */
typedef struct offset_grid {
	double voxel_size; /* world = index * voxel_size (voxel centres) */
	size_t brick_count;
	int32_t *origin; /* 3 per brick: index of its voxel (0,0,0) */
	uint64_t *mask;  /* 8 per brick: active voxels */
	grid_code *code; /* 1 per brick */
	uint8_t *data;   /* the residuals, brick after brick */
	size_t data_bytes;
	size_t active_count; /* active voxels */
	/* While a builder fills the grid: per brick, its residuals as
	 * grid_stage_brick packed them (malloc'ed), which grid_index joins
	 * into data; NULL in a grid read from a file. */
	uint8_t **staged;
	/* hash of brick origins -> brick index (UINT32_MAX: empty slot),
	 * the origin beside it so that a probe reads one cache line */
	size_t table_size;
	grid_slot *table;
} offset_grid;

void grid_init(offset_grid *g);
void grid_free(offset_grid *g);

/* Allocates room for n bricks: origins, masks and, with staging, codes
 * and the staged residuals for a builder to fill. */
drape_status grid_alloc(offset_grid *g, size_t n, int staging,
                        drape_error *err);

/* Packs brick b of a staging grid once its origin and mask are final,
 * from its 3 * 512 closest points (world; inactive voxels' ignored):
 * bricks may be staged by any threads at once, each brick by one. */
drape_status grid_stage_brick(offset_grid *g, size_t b, const float *points);

/* Removes bricks without active voxels, keeping the others' order. */
void grid_drop_empty_bricks(offset_grid *g);

/* After the bricks are filled: joins the staged residuals (where they
 * are), then builds the origin hash. */
drape_status grid_index(offset_grid *g, drape_error *err);

/*
 * Packing brick by brick (grid_pack.c), for a reader: grid_pack_begin once
 * the masks are set, grid_pack_brick for each brick in order with its
 * 3 * 512 closest points (world; inactive voxels' ignored), grid_pack_end.
 */
drape_status grid_pack_begin(offset_grid *g, drape_error *err);
void grid_pack_brick(offset_grid *g, size_t b, const float *points);
void grid_pack_end(offset_grid *g);

/* The staged residuals joined into data, brick after brick (grid_index). */
drape_status grid_pack_join(offset_grid *g, drape_error *err);

/*
 * The packed grid as a bake file stores it (grid_file.c): codes and
 * residuals, compressed; the origins and masks are the file's to keep.
 * grid_encode writes brick order[i] (or i, without order) i-th, into a
 * malloc'ed buffer; grid_decode fills a grid whose origins and masks are
 * set, in that order, and checks what it reads.
 */
drape_status grid_encode(const offset_grid *g, const uint32_t *order,
                         uint8_t **bytes, size_t *size, drape_error *err);
drape_status grid_decode(offset_grid *g, const uint8_t *bytes, size_t size,
                         drape_error *err);

/* The closest point (world) of active voxel v of brick b. */
void grid_voxel_point(const offset_grid *g, size_t b, unsigned v, float out[3]);

/* Set bits of w; inline bit arithmetic, since the baseline x86-64 target
 * has no popcnt instruction and the builtin would be a library call in the
 * lookups' inner loop (GCC turns this into popcnt where the target has it:
 * grid_closest's popcnt clone). */
static inline unsigned grid_popcount64(uint64_t w)
{
	w -= (w >> 1) & UINT64_C(0x5555555555555555);
	w = (w & UINT64_C(0x3333333333333333)) +
	    ((w >> 2) & UINT64_C(0x3333333333333333));
	w = (w + (w >> 4)) & UINT64_C(0x0f0f0f0f0f0f0f0f);
	return (unsigned)((w * UINT64_C(0x0101010101010101)) >> 56);
}

/* The residual steps of the voxel of rank r under code c. */
static inline void grid_residual(const uint8_t *data, const grid_code *c,
                                 unsigned r, float q[3])
{
	if (c->start & GRID_WIDE_START) {
		const uint8_t *at =
		    data + (c->start & ~GRID_WIDE_START) + 6 * r;
		for (int a = 0; a < 3; a++) {
			int16_t v;
			memcpy(&v, at + 2 * a, sizeof v);
			q[a] = (float)v;
		}
	} else {
		const int8_t *at = (const int8_t *)(data + c->start) + 3 * r;
		for (int a = 0; a < 3; a++)
			q[a] = (float)at[a];
	}
}

/* The fit of code c at the brick's voxel (x, y, z), axis a, in voxels. */
static inline float grid_fit(const grid_code *c, int a, float x, float y,
                             float z)
{
	const float *m = c->model + 4 * a;
	return m[0] * (x - 3.5f) + m[1] * (y - 3.5f) + m[2] * (z - 3.5f) + m[3];
}

/* Offset (voxels) from the centre of active voxel v of a brick (its 8 mask
 * words, its code, the residuals) to its closest point.  Inlined where GCC
 * would not: it is the lookup's inner step where a cell spans bricks (a
 * third of all lookups). */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void
grid_brick_offset(const uint64_t *mask, const grid_code *c, const uint8_t *data,
                  unsigned v, float d[3])
{
	const uint64_t below = (UINT64_C(1) << (v & 63)) - 1;
	float q[3];
	grid_residual(data, c,
	              c->rank[v >> 6] + grid_popcount64(mask[v >> 6] & below),
	              q);
	const float x = (float)(v >> 6), y = (float)(v >> 3 & 7),
	            z = (float)(v & 7);
	for (int a = 0; a < 3; a++)
		d[a] = grid_fit(c, a, x, y, z) + c->unit * q[a];
}

/* The same for brick b of grid g. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void
grid_voxel_offset(const offset_grid *g, size_t b, unsigned v, float d[3])
{
	grid_brick_offset(g->mask + 8 * b, g->code + b, g->data, v, d);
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
