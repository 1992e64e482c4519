/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The inverse map (paper Eq. 5 and 4.5).  Each solution point i gives a
 * guess for where y came from, x_i(y) = g_i + R_i^T (y - g~_i), which is
 * exactly y for a point that did not move.  So the blend is kept
 * as y plus the weighted displacements of the moved points only, divided
 * by the weights of all points: far from every moved point nothing is
 * added and x is y bitwise, and near the edge of the moved area the still
 * points pull the blend smoothly back to the identity.
 *
 * The points sit in a dense grid of cells of the support radius R = 3
 * sigma, sorted by cell (z fastest), so a query scans 9 contiguous runs of
 * points.  Each cell also knows whether a moved point lies in it or in a
 * neighbour: the identity fast path is one byte.
 */
#include "drape.h"

#include "bake_internal.h"
#include "error_internal.h"
#include "grid.h"
#include "rotation.h"
#include "solver_internal.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

/* The weight's support, in sigmas. */
#define SUPPORT_SIGMAS 3.0
/* Cells beyond this many make the cells bigger instead (each query then
 * scans more points, and the answer stays the same). */
#define MAX_CELLS ((size_t)1 << 26)

struct drape_map {
	const struct drape_bake *bake;
	double sigma, radius;
	float inv_r2;
	/* cells */
	double origin[3], inv_cell;
	int32_t dim[3];
	uint32_t *start; /* per cell, +1: its points are [start[c], start[c+1]) */
	uint8_t *near_moved; /* a moved point in the cell or a neighbour */
	/* points in cell order */
	size_t count, moved_count;
	float *gx, *gy, *gz;  /* deformed position */
	float *m;             /* 9 per point: R^T - I, row-major */
	float *t;             /* 3 per point: g - g~ */
	float *q;             /* 4 per point: R^-1 as a quaternion, w >= 0 */
	uint8_t *moved;
};

void drape_map_options_init(drape_map_options *o)
{
	memset(o, 0, sizeof *o);
}

double drape_map_sigma(const drape_map *m)
{
	return m->sigma;
}

size_t drape_map_moved_points(const drape_map *m)
{
	return m->moved_count;
}

void drape_map_free(drape_map *m)
{
	if (!m)
		return;
	free(m->start);
	free(m->near_moved);
	free(m->gx);
	free(m->gy);
	free(m->gz);
	free(m->m);
	free(m->t);
	free(m->q);
	free(m->moved);
	free(m);
}

static int point_moved(const drape_solution *s, size_t i)
{
	return s->x[i] != s->rx[i] || s->y[i] != s->ry[i] ||
	       s->z[i] != s->rz[i] || s->q[4 * i] != 0 ||
	       s->q[4 * i + 1] != 0 || s->q[4 * i + 2] != 0 ||
	       s->q[4 * i + 3] != 1;
}

static size_t cell_of(const drape_map *m, const float p[3], int32_t c[3])
{
	for (int a = 0; a < 3; a++) {
		double u = ((double)p[a] - m->origin[a]) * m->inv_cell;
		int32_t k = (int32_t)u;
		c[a] = k < 0 ? 0 : k >= m->dim[a] ? m->dim[a] - 1 : k;
	}
	return ((size_t)c[0] * (size_t)m->dim[1] + (size_t)c[1]) *
	           (size_t)m->dim[2] +
	       (size_t)c[2];
}

/* The cells: bounds of the deformed points plus two cells each side.  A
 * query in the outer ring is more than a cell, R, from every point; any
 * other query's 3x3x3 block lies inside the grid. */
static drape_status place_cells(drape_map *m, const drape_solution *s,
                                drape_error *err)
{
	double lo[3] = {INFINITY, INFINITY, INFINITY},
	       hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (size_t i = 0; i < s->count; i++) {
		const float p[3] = {s->x[i], s->y[i], s->z[i]};
		for (int a = 0; a < 3; a++) {
			if (!isfinite(p[a]))
				return drape_fail(err, DRAPE_E_INPUT,
				                  "solution point %zu is not finite",
				                  i);
			lo[a] = p[a] < lo[a] ? p[a] : lo[a];
			hi[a] = p[a] > hi[a] ? p[a] : hi[a];
		}
	}
	double cell = m->radius;
	for (;;) {
		double total = 1, d[3];
		for (int a = 0; a < 3; a++) {
			double span = s->count ? hi[a] - lo[a] : 0;
			d[a] = floor(span / cell) + 5;
			total *= d[a];
		}
		if (total <= (double)MAX_CELLS) {
			for (int a = 0; a < 3; a++) {
				m->dim[a] = (int32_t)d[a];
				m->origin[a] = (s->count ? lo[a] : 0) - 2 * cell;
			}
			break;
		}
		cell *= 2;
	}
	m->inv_cell = 1.0 / cell;
	return DRAPE_OK;
}

drape_status drape_map_new(const drape_bake *bake,
                           const drape_solution *sol,
                           const drape_map_options *opt, drape_map **out,
                           drape_error *err)
{
	drape_error_clear(err);
	if (!bake || !sol || !out)
		return drape_fail(err, DRAPE_E_INVALID, "no bake or solution");
	*out = NULL;
	if (sol->bake_seed != bake->seed || sol->n != bake->point_count)
		return drape_fail(err, DRAPE_E_INPUT,
		                  "the solution belongs to another bake (%zu "
		                  "points, seed %llu; the bake has %zu, seed "
		                  "%llu)",
		                  sol->n, (unsigned long long)sol->bake_seed,
		                  bake->point_count,
		                  (unsigned long long)bake->seed);
	double sigma = opt && opt->sigma > 0 ? opt->sigma : bake->rM;
	if (!(sigma > 0) || !isfinite(sigma))
		return drape_fail(err, DRAPE_E_INVALID, "sigma %g is not positive",
		                  sigma);
	drape_map *m = calloc(1, sizeof *m);
	if (!m)
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory");
	m->bake = bake;
	m->sigma = sigma;
	m->radius = SUPPORT_SIGMAS * sigma;
	m->inv_r2 = (float)(1.0 / (m->radius * m->radius));
	drape_status st = place_cells(m, sol, err);
	if (st) {
		drape_map_free(m);
		return st;
	}
	size_t n = sol->count, cells = (size_t)m->dim[0] * (size_t)m->dim[1] *
	                                 (size_t)m->dim[2];
	size_t nn = n ? n : 1;
	m->count = n;
	m->start = calloc(cells + 1, sizeof *m->start);
	m->near_moved = calloc(cells, 1);
	m->gx = malloc(nn * sizeof(float));
	m->gy = malloc(nn * sizeof(float));
	m->gz = malloc(nn * sizeof(float));
	m->m = malloc(9 * nn * sizeof(float));
	m->t = malloc(3 * nn * sizeof(float));
	m->q = malloc(4 * nn * sizeof(float));
	m->moved = malloc(nn);
	uint32_t *cell_of_point = malloc(nn * sizeof *cell_of_point);
	if (!m->start || !m->near_moved || !m->gx || !m->gy || !m->gz ||
	    !m->m || !m->t || !m->q || !m->moved || !cell_of_point) {
		free(cell_of_point);
		drape_map_free(m);
		return drape_fail(err, DRAPE_E_NOMEM,
		                  "out of memory for the map (%zu points, %zu "
		                  "cells)",
		                  n, cells);
	}
	/* counting sort by cell; the order within a cell is the solution's */
	for (size_t i = 0; i < n; i++) {
		const float p[3] = {sol->x[i], sol->y[i], sol->z[i]};
		int32_t c[3];
		cell_of_point[i] = (uint32_t)cell_of(m, p, c);
		m->start[cell_of_point[i] + 1]++;
	}
	for (size_t c = 0; c < cells; c++)
		m->start[c + 1] += m->start[c];
	for (size_t i = 0; i < n; i++) {
		size_t k = m->start[cell_of_point[i]]++;
		float q[4] = {-sol->q[4 * i], -sol->q[4 * i + 1],
		              -sol->q[4 * i + 2], sol->q[4 * i + 3]}; /* R^-1 */
		if (q[3] < 0)
			for (int a = 0; a < 4; a++)
				q[a] = -q[a];
		/* x_k(y) - y = (g - g~) + (R^T - I)(y - g~): differences
		 * stay small, so scenes far from the origin keep precision */
		float *r = m->m + 9 * k;
		quat_to_matrix(q, r);
		r[0] -= 1;
		r[4] -= 1;
		r[8] -= 1;
		const float g[3] = {sol->rx[i], sol->ry[i], sol->rz[i]};
		const float d[3] = {sol->x[i], sol->y[i], sol->z[i]};
		for (int a = 0; a < 3; a++)
			m->t[3 * k + a] = g[a] - d[a];
		memcpy(m->q + 4 * k, q, sizeof q);
		m->gx[k] = d[0];
		m->gy[k] = d[1];
		m->gz[k] = d[2];
		m->moved[k] = (uint8_t)point_moved(sol, i);
		m->moved_count += m->moved[k];
	}
	/* the starts were advanced to the ends: shift them back */
	for (size_t c = cells; c > 0; c--)
		m->start[c] = m->start[c - 1];
	m->start[0] = 0;
	/* near_moved: dilate the cells holding moved points by one */
	for (size_t k = 0; k < n; k++) {
		if (!m->moved[k])
			continue;
		const float p[3] = {m->gx[k], m->gy[k], m->gz[k]};
		int32_t c[3];
		cell_of(m, p, c);
		for (int32_t i = c[0] - 1; i <= c[0] + 1; i++)
			for (int32_t j = c[1] - 1; j <= c[1] + 1; j++)
				for (int32_t l = c[2] - 1; l <= c[2] + 1; l++) {
					if (i < 0 || j < 0 || l < 0 ||
					    i >= m->dim[0] || j >= m->dim[1] ||
					    l >= m->dim[2])
						continue;
					m->near_moved[((size_t)i * (size_t)m->dim[1] +
					               (size_t)j) *
					                  (size_t)m->dim[2] +
					              (size_t)l] = 1;
				}
	}
	free(cell_of_point);
	*out = m;
	return DRAPE_OK;
}

static void identity(const float y[3], float x[3], float q[4])
{
	memmove(x, y, 3 * sizeof *x);
	if (q) {
		q[0] = q[1] = q[2] = 0;
		q[3] = 1;
	}
}

int drape_map_eval(const drape_map *m, const float y[3], float x[3],
                   float q[4])
{
	float p[3] = {y[0], y[1], y[2]};
	int32_t c[3];
	/* outside the cells' box no point is within reach */
	for (int a = 0; a < 3; a++) {
		double u = ((double)p[a] - m->origin[a]) * m->inv_cell;
		if (!(u >= 1 && u < m->dim[a] - 1)) {
			identity(y, x, q);
			return 0;
		}
	}
	size_t home = cell_of(m, p, c);
	if (!m->near_moved[home]) {
		identity(y, x, q);
		return 0;
	}
	const float inv_r2 = m->inv_r2;
	float wsum = 0, dx = 0, dy = 0, dz = 0;
	float qa[4] = {0, 0, 0, 0};
	float wmoved = 0;
	size_t dz_cells = (size_t)m->dim[2];
	for (int32_t i = c[0] - 1; i <= c[0] + 1; i++)
		for (int32_t j = c[1] - 1; j <= c[1] + 1; j++) {
			size_t row = ((size_t)i * (size_t)m->dim[1] + (size_t)j) *
			             dz_cells;
			uint32_t a = m->start[row + (size_t)c[2] - 1],
			         b = m->start[row + (size_t)c[2] + 2];
			for (uint32_t k = a; k < b; k++) {
				float ex = p[0] - m->gx[k], ey = p[1] - m->gy[k],
				      ez = p[2] - m->gz[k];
				float t = (ex * ex + ey * ey + ez * ez) * inv_r2;
				if (!(t < 1))
					continue;
				float u = 1 - t;
				u *= u;
				float w = u * u;
				wsum += w;
				if (!m->moved[k]) {
					qa[3] += w;
					continue;
				}
				const float *r = m->m + 9 * (size_t)k,
				            *o = m->t + 3 * (size_t)k,
				            *qk = m->q + 4 * (size_t)k;
				/* x_k(y) - y */
				dx += w * (o[0] + r[0] * ex + r[1] * ey + r[2] * ez);
				dy += w * (o[1] + r[3] * ex + r[4] * ey + r[5] * ez);
				dz += w * (o[2] + r[6] * ex + r[7] * ey + r[8] * ez);
				for (int e = 0; e < 4; e++)
					qa[e] += w * qk[e];
				wmoved += w;
			}
		}
	if (!(wmoved > 0)) {
		identity(y, x, q);
		return 0;
	}
	float blend[3] = {p[0] + dx / wsum, p[1] + dy / wsum, p[2] + dz / wsum};
	/* onto the surface; past the band (beyond an open edge) the blend
	 * stands as it is */
	float on[3];
	if (grid_project(&m->bake->grid, blend, on))
		memcpy(blend, on, sizeof on);
	memcpy(x, blend, sizeof blend);
	if (q) {
		float len = sqrtf(qa[0] * qa[0] + qa[1] * qa[1] + qa[2] * qa[2] +
		                  qa[3] * qa[3]);
		for (int e = 0; e < 4; e++)
			q[e] = qa[e] / len;
	}
	return 1;
}

void drape_map_eval_batch(const drape_map *m, size_t n, const float *yx,
                          const float *yy, const float *yz, float *xx,
                          float *xy, float *xz, float *q, int threads)
{
	int nt = threads > 0 ? threads : omp_get_max_threads();
	/* blocks of queries, so neighbouring pixels share cache lines */
#pragma omp parallel for schedule(dynamic, 1024) num_threads(nt)
	for (size_t i = 0; i < n; i++) {
		float y[3] = {yx[i], yy[i], yz[i]}, x[3];
		drape_map_eval(m, y, x, q ? q + 4 * i : NULL);
		xx[i] = x[0];
		xy[i] = x[1];
		xz[i] = x[2];
	}
}
