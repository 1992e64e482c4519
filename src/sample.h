/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Blue-noise deformation points and their nested hierarchy (paper 4.1,
 * 4.4). */
#ifndef DRAPE_SAMPLE_H
#define DRAPE_SAMPLE_H

#include "bake_internal.h"
#include "mesh.h"

/* Expected finest-level count of greedy Poisson-disk sampling with
 * radius r on area A is about this times A / r^2: random sequential
 * adsorption jams at 0.547 coverage of discs of radius r/2, i.e. 0.70;
 * measured with our finite candidate density: 0.60 (bench/bake). */
#define SAMPLE_DENSITY 0.60

/* Candidates per r_M^2 of area: dense enough that greedy elimination gets
 * close to a maximal Poisson-disk set. */
#define SAMPLE_CANDIDATES_PER_AREA 10.0
#define SAMPLE_MAX_CANDIDATES ((size_t)200 * 1000 * 1000)

/* Points on the surfaces the deformation points are chosen from, and the
 * random order greedy elimination visits them in. */
typedef struct sample_candidates {
	size_t count;
	float *x, *y, *z;
	float *nx, *ny, *nz; /* unit normal */
	int32_t *object;
	uint32_t *order; /* a random permutation of 0..count-1 */
} sample_candidates;

drape_status sample_candidates_alloc(sample_candidates *c, size_t n,
                                     drape_error *err);
void sample_candidates_free(sample_candidates *c);

/* order = 0..n-1 sorted by key (stable LSD radix sort); -1: no memory. */
int sample_radix_order(const uint32_t *key, size_t n, uint32_t *order);

/* Total surface area of m. */
double sample_surface_area(const mesh *m);

/*
 * Fills b's points: a Poisson-disk set of radius b->rM on all triangles of
 * m (dense area-weighted candidates, random greedy elimination), then the
 * levels H_0 subset ... subset H_{L-1} with radii r0 / 2^j, each keeping the
 * coarser level's points first.  Uses b->r0, rM, levels, seed.
 */
drape_status sample_hierarchy(const mesh *m, struct drape_bake *b, int threads,
                              const drape_progress *progress, drape_error *err);

/* The same from any candidates; lo, hi: the bounds the points' Morton
 * order is taken in. */
drape_status sample_hierarchy_of(const sample_candidates *c, const double lo[3],
                                 const double hi[3], struct drape_bake *b,
                                 const drape_progress *progress,
                                 drape_error *err);

/* Smallest distance between two points of level j (INFINITY if none is
 * closer than 2 r_j). */
double sample_min_distance(const struct drape_bake *b, int level,
                           drape_error *err);

#endif
