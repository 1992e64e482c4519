/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The contents of a bake, shared by the C core and the vdb/ adapter. */
#ifndef DRAPE_BAKE_INTERNAL_H
#define DRAPE_BAKE_INTERNAL_H

#include "drape.h"
#include "grid.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A bake's format: 2 packs the closest points (a MaskGrid `band` and its
 * metadata), 1 kept them as a Vec3SGrid of floats, as an exported bake of
 * format 2 still does; both are read. */
#define DRAPE_FORMAT_VERSION 2
#define DRAPE_FORMAT_FLOAT_GRID 1
#define DRAPE_SOLUTION_FORMAT 1
#define DRAPE_MAX_LEVELS DRAPE_LEVELS_MAX

typedef struct bake_mesh_info {
	char *name; /* as given on the command line */
	uint64_t checksum;
	uint64_t triangles;
	uint64_t degenerate;
	uint64_t samples; /* a scene object's surface samples (0: a mesh) */
} bake_mesh_info;

struct drape_bake {
	/* settings */
	int32_t resolution;
	double band;
	uint64_t seed;
	double r0, rM;
	int32_t levels;
	double bounds_min[3], bounds_max[3];

	size_t mesh_count;
	bake_mesh_info *meshes;

	/* deformation points, level-major: level j is [0, level_end[j]) */
	size_t point_count;
	size_t level_end[DRAPE_MAX_LEVELS];
	float *px, *py, *pz;
	float *nx, *ny, *nz;
	int32_t *object;

	offset_grid grid;

	/* a hash of what a solution depends on (bake_set_identity) */
	uint64_t identity;
};

/* Sets b->identity from the points (positions, normals, objects,
 * levels), the seed and the grid's spacing: a solution records it, and a
 * reader refuses a solution whose bake has another. */
void bake_set_identity(struct drape_bake *b);

/* Allocates the point arrays for n points. */
drape_status bake_alloc_points(struct drape_bake *b, size_t n,
                               drape_error *err);

/* The options' values in range, and not over-determined. */
drape_status bake_check_options(const drape_bake_options *o, drape_error *err);

/* r0 and the level count for a surface of this area and bounds diagonal. */
drape_status bake_choose_spacing(const drape_bake_options *o, double area,
                                 double diagonal, double *r0, int *levels,
                                 drape_error *err);

/* The radius of level j: r0 / 2^j, and rM on the finest level. */
double bake_level_radius(const struct drape_bake *b, int level);

#ifdef __cplusplus
}
#endif

#endif
