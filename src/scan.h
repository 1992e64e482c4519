/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A scan: surfaces known only through rays, sampled by rays along the three
 * axes (tri-dexel sampling).  Each sample is an exact surface point with its
 * normal; a surface patch is kept from the axis its normal is closest to,
 * so every patch is sampled once, at most `spacing` apart along each of the
 * other two axes, and carries the area it stands for.
 */
#ifndef DRAPE_SCAN_H
#define DRAPE_SCAN_H

#include "drape.h"
#include "grid.h"
#include "sample.h"
#include "scan_thin.h"

typedef struct scan_samples {
	size_t count;
	double *x, *y, *z;
	float *nx, *ny, *nz; /* unit normals, as the surfaces gave them */
	float *area_of;      /* the area each sample stands for */
	uint32_t *object;
} scan_samples;

struct drape_scan {
	const drape_surfaces *surfaces;
	drape_bake_options opt;
	double box[6];
	double
	    voxel; /* the bake's voxel: the box's longest side / resolution */
	double spacing; /* between parallel rays (the grid's samples) */
	double area;    /* of all samples */
	double r0, rM;  /* the spacing the points will have */
	int levels;

	/* the samples the grid is built from, rays spacing apart; and where
	 * the points are finer than those, a finer set for them alone */
	scan_samples grid, fine;

	size_t object_count;
	uint64_t *object_samples;
	uint8_t *clipped;  /* infinite, or a backdrop: cut by the box */
	thin_walls *walls; /* per object, from the grid's rays */
};

/* The closest-point grid of a scan's surfaces: nearest samples, refined
 * on the tangent planes, creases and the surfaces' own rays. */
drape_status scan_build_grid(const struct drape_scan *scan, int threads,
                             offset_grid *g, drape_error *err);

/* The scan's samples as deformation point candidates, in an order drawn
 * from seed. */
drape_status scan_candidates(const struct drape_scan *scan, uint64_t seed,
                             sample_candidates *c, drape_error *err);

#endif
