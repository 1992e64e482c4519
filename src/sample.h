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

/* Smallest distance between two points of level j (INFINITY if none is
 * closer than 2 r_j). */
double sample_min_distance(const struct drape_bake *b, int level,
                           drape_error *err);

#endif
