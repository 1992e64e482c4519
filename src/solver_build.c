/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The edit-independent part of solving: spring graphs per level and the
 * coarse-to-fine transfer weights (paper 4.1, 4.4). */
#include "solver_internal.h"

#include "error_internal.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

static void level_free(solver_level *l)
{
	free(l->nbr);
	free(l->rest);
	free(l->inv_count);
	free(l->parent);
	free(l->weight);
	free(l->diff);
	knn_free(&l->index);
	memset(l, 0, sizeof *l);
}

void drape_solver_free(drape_solver *s)
{
	if (!s)
		return;
	for (int j = 0; j < s->levels; j++)
		level_free(&s->level[j]);
	free(s);
}

/* Springs of level j: each point's SOLVER_K nearest of the same object. */
static drape_status build_springs(const struct drape_bake *b, solver_level *l,
                                  double r, int threads, drape_error *err)
{
	size_t n = l->count;
	l->nbr = malloc(n * SOLVER_K * sizeof *l->nbr);
	l->rest = malloc(n * SOLVER_K * sizeof *l->rest);
	l->inv_count = malloc(n * sizeof *l->inv_count);
	if (!l->nbr || !l->rest || !l->inv_count)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory (springs)");
	drape_status st =
	    knn_build(&l->index, b->px, b->py, b->pz, b->object, n, 2 * r, err);
	if (st)
		return st;
#pragma omp parallel for schedule(static) num_threads(threads)
	for (size_t i = 0; i < n; i++) {
		double p[3] = {b->px[i], b->py[i], b->pz[i]}, d2[SOLVER_K];
		uint32_t ids[SOLVER_K];
		size_t got = knn_query(&l->index, p, SOLVER_K, (uint32_t)i,
		                       b->object[i], ids, d2);
		for (size_t k = 0; k < SOLVER_K; k++) {
			l->nbr[i * SOLVER_K + k] =
			    k < got ? ids[k] : (uint32_t)i;
			l->rest[i * SOLVER_K + k] =
			    k < got ? (float)sqrt(d2[k]) : 0.0f;
		}
		l->inv_count[i] = got ? 1.0f / (float)got : 0.0f;
	}
	return DRAPE_OK;
}

/* Eq. 6: each new point of level j follows its nearest coarse points. */
static drape_status build_transfer(const struct drape_bake *b, solver_level *l,
                                   const solver_level *coarse, int threads,
                                   drape_error *err)
{
	size_t m = l->count - l->first_new;
	l->parent = malloc((m ? m : 1) * SOLVER_PARENTS * sizeof *l->parent);
	l->weight = malloc((m ? m : 1) * SOLVER_PARENTS * sizeof *l->weight);
	l->diff = malloc((m ? m : 1) * SOLVER_PARENTS * 3 * sizeof *l->diff);
	if (!l->parent || !l->weight || !l->diff)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory (transfer)");
#pragma omp parallel for schedule(static) num_threads(threads)
	for (size_t t = 0; t < m; t++) {
		size_t i = l->first_new + t;
		double p[3] = {b->px[i], b->py[i], b->pz[i]},
		       d2[SOLVER_PARENTS];
		uint32_t ids[SOLVER_PARENTS];
		/* same object first; any object when that has no coarse point
		 */
		size_t got = knn_query(&coarse->index, p, SOLVER_PARENTS,
		                       UINT32_MAX, b->object[i], ids, d2);
		if (got == 0)
			got = knn_query(&coarse->index, p, SOLVER_PARENTS,
			                UINT32_MAX, -1, ids, d2);
		double wsum = 0, w[SOLVER_PARENTS];
		for (size_t k = 0; k < got; k++) {
			w[k] = 1.0 / fmax(sqrt(d2[k]), 1e-12);
			wsum += w[k];
		}
		for (size_t k = 0; k < SOLVER_PARENTS; k++) {
			size_t o = t * SOLVER_PARENTS + k;
			uint32_t id = k < got ? ids[k] : ids[0];
			l->parent[o] = id;
			l->weight[o] = k < got ? (float)(w[k] / wsum) : 0.0f;
			l->diff[3 * o] = b->px[i] - b->px[id];
			l->diff[3 * o + 1] = b->py[i] - b->py[id];
			l->diff[3 * o + 2] = b->pz[i] - b->pz[id];
		}
	}
	return DRAPE_OK;
}

drape_status drape_solver_new(const drape_bake *bake, int threads,
                              drape_solver **out, drape_error *err)
{
	drape_error_clear(err);
	if (!bake || !out)
		return err_fail(err, DRAPE_E_INVALID, "no bake");
	*out = NULL;
	if (bake->point_count == 0 || bake->levels < 1)
		return err_fail(err, DRAPE_E_INPUT, "the bake has no points");
	if (threads <= 0)
		threads = omp_get_max_threads();
	drape_solver *s = calloc(1, sizeof *s);
	if (!s)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	s->bake = bake;
	s->n = bake->point_count;
	s->levels = bake->levels;
	double d2 = 0;
	for (int a = 0; a < 3; a++) {
		double e = bake->bounds_max[a] - bake->bounds_min[a];
		d2 += e * e;
	}
	s->extent = sqrt(d2);
	drape_status st = DRAPE_OK;
	for (int j = 0; j < s->levels && !st; j++) {
		solver_level *l = &s->level[j];
		l->count = bake->level_end[j];
		l->first_new = j ? bake->level_end[j - 1] : 0;
		st = build_springs(bake, l, bake_level_radius(bake, j), threads,
		                   err);
		if (!st && j > 0)
			st = build_transfer(bake, l, &s->level[j - 1], threads,
			                    err);
	}
	if (st) {
		drape_solver_free(s);
		return st;
	}
	*out = s;
	return DRAPE_OK;
}
