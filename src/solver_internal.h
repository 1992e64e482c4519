/* SPDX-License-Identifier: GPL-3.0-or-later */
#ifndef DRAPE_SOLVER_INTERNAL_H
#define DRAPE_SOLVER_INTERNAL_H

#include "bake_internal.h"
#include "drape.h"
#include "knn.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SOLVER_K 18      /* springs per point (paper: N_dist) */
#define SOLVER_PARENTS 4 /* coarse points a new point follows (Eq. 6) */

typedef struct solver_level {
	size_t count;     /* |H_j|: points [0, count) */
	size_t first_new; /* |H_{j-1}|: points of this level not in coarser */
	uint32_t *nbr;    /* SOLVER_K per point; padding = the point itself */
	float *rest;      /* rest lengths, 0 for padding */
	float *inv_count; /* 1 / real neighbour count */
	/* Eq. 6 for new points i in [first_new, count): parents in H_{j-1} */
	uint32_t *parent; /* SOLVER_PARENTS per new point */
	float *weight;    /* normalised inverse distances */
	float *diff;      /* 3 per parent: rest offset h_i - h_parent */
	knn_index index;  /* over the level's points, for constraints */
} solver_level;

struct drape_solver {
	const struct drape_bake *bake;
	size_t n;
	int levels;
	solver_level level[DRAPE_MAX_LEVELS];
	double extent; /* bounding-box diagonal */
};

struct drape_solution {
	size_t n;     /* bake points; then the constraint points */
	size_t count; /* n + constraint points */
	float *rx, *ry, *rz;
	float *x, *y, *z;
	float *q; /* 4 per point */
	int32_t *level;
	unsigned components;
	double r_M;
	uint64_t bake_seed;
	uint64_t bake_identity; /* the bake's identity; 0: not recorded */
	size_t bake_points;
	/* the inverse map's weight width this solution needs (its widest
	 * gaps between deformed points), scene units; 0: the bake's r_M */
	double map_sigma;
};

drape_solution *solution_alloc(size_t count);

/* Whether s was solved on b: its point count, seed and (when recorded)
 * identity are b's. */
static inline int solution_of_bake(const drape_solution *s,
                                   const struct drape_bake *b)
{
	return s->n == b->point_count && s->bake_seed == b->seed &&
	       (!s->bake_identity || s->bake_identity == b->identity);
}

#ifdef __cplusplus
}
#endif

#endif
