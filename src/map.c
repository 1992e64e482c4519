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
#include "map_internal.h"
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
	for (int a = 0; a < 9; a++)
		free(m->m[a]);
	for (int a = 0; a < 3; a++)
		free(m->t[a]);
	for (int a = 0; a < 4; a++)
		free(m->q[a]);
	free(m->moved);
	map_table_free(&m->table);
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
	return map_cell_index(m, c[0], c[1], c[2]);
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
				return err_fail(
				    err, DRAPE_E_INPUT,
				    "solution point %zu is not finite", i);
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
				m->origin[a] =
				    (s->count ? lo[a] : 0) - 2 * cell;
			}
			break;
		}
		cell *= 2;
	}
	m->inv_cell = 1.0 / cell;
	return DRAPE_OK;
}

/* The per-point arrays, each padded with MAP_SCAN_LANES - 1 zeros: a
 * scan reads whole lanes past the end of a run, and those lanes weigh
 * nothing. */
static drape_status alloc_points(drape_map *m, size_t n, size_t cells,
                                 drape_error *err)
{
	size_t nn = n ? n : 1;
	m->count = n;
	m->start = calloc(cells + 1, sizeof *m->start);
	m->near_moved = calloc(cells, 1);
	int ok = m->start && m->near_moved;
	float **arrays[] = {&m->gx,   &m->gy,   &m->gz,   &m->m[0], &m->m[1],
	                    &m->m[2], &m->m[3], &m->m[4], &m->m[5], &m->m[6],
	                    &m->m[7], &m->m[8], &m->t[0], &m->t[1], &m->t[2],
	                    &m->q[0], &m->q[1], &m->q[2], &m->q[3], &m->moved};
	for (size_t a = 0; a < sizeof arrays / sizeof *arrays; a++)
		ok &= (*arrays[a] =
		           calloc(nn + MAP_SCAN_LANES, sizeof(float))) != NULL;
	if (!ok)
		return err_fail(
		    err, DRAPE_E_NOMEM,
		    "out of memory for the map (%zu points, %zu cells)", n,
		    cells);
	return DRAPE_OK;
}

/* Solution point i as the map's point k. */
static void store_point(drape_map *m, const drape_solution *sol, size_t i,
                        size_t k)
{
	float q[4] = {-sol->q[4 * i], -sol->q[4 * i + 1], -sol->q[4 * i + 2],
	              sol->q[4 * i + 3]}; /* R^-1 */
	if (q[3] < 0)
		for (int a = 0; a < 4; a++)
			q[a] = -q[a];
	/* x_k(y) - y = (g - g~) + (R^T - I)(y - g~): differences stay small,
	 * so scenes far from the origin keep precision */
	float r[9];
	quat_to_matrix(q, r);
	r[0] -= 1;
	r[4] -= 1;
	r[8] -= 1;
	int mv = point_moved(sol, i);
	const float g[3] = {sol->rx[i], sol->ry[i], sol->rz[i]};
	const float d[3] = {sol->x[i], sol->y[i], sol->z[i]};
	/* a still point adds exact zeros, so the scan needs no branch */
	for (int a = 0; a < 9; a++)
		m->m[a][k] = mv ? r[a] : 0;
	for (int a = 0; a < 3; a++)
		m->t[a][k] = mv ? g[a] - d[a] : 0;
	for (int a = 0; a < 4; a++)
		m->q[a][k] = q[a];
	m->gx[k] = d[0];
	m->gy[k] = d[1];
	m->gz[k] = d[2];
	m->moved[k] = (float)mv;
	m->moved_count += (size_t)mv;
}

/* Counting sort of the points by cell; within a cell, the solution's
 * order.  order[k]: the solution's index of the map's point k. */
static drape_status sort_points(drape_map *m, const drape_solution *sol,
                                size_t cells, uint32_t *order, drape_error *err)
{
	size_t n = sol->count;
	uint32_t *cell_of_point = malloc((n ? n : 1) * sizeof *cell_of_point);
	if (!cell_of_point)
		return err_fail(
		    err, DRAPE_E_NOMEM,
		    "out of memory for the map (%zu points, %zu cells)", n,
		    cells);
	for (size_t i = 0; i < n; i++) {
		const float p[3] = {sol->x[i], sol->y[i], sol->z[i]};
		int32_t c[3];
		cell_of_point[i] = (uint32_t)cell_of(m, p, c);
		m->start[cell_of_point[i] + 1]++;
	}
	for (size_t c = 0; c < cells; c++)
		m->start[c + 1] += m->start[c];
	for (size_t i = 0; i < n; i++) {
		order[m->start[cell_of_point[i]]] = (uint32_t)i;
		store_point(m, sol, i, m->start[cell_of_point[i]]++);
	}
	/* the starts were advanced to the ends: shift them back */
	for (size_t c = cells; c > 0; c--)
		m->start[c] = m->start[c - 1];
	m->start[0] = 0;
	free(cell_of_point);
	return DRAPE_OK;
}

/* near_moved: the cells holding moved points, dilated by one. */
static void mark_near_moved(drape_map *m)
{
	for (size_t k = 0; k < m->count; k++) {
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
					m->near_moved[map_cell_index(m, i, j,
					                             l)] = 1;
				}
	}
}

drape_status drape_map_new(const drape_bake *bake, const drape_solution *sol,
                           const drape_map_options *opt, drape_map **out,
                           drape_error *err)
{
	drape_error_clear(err);
	if (!bake || !sol || !out)
		return err_fail(err, DRAPE_E_INVALID, "no bake or solution");
	*out = NULL;
	if (!solution_of_bake(sol, bake))
		return err_fail(err, DRAPE_E_INPUT,
		                "the solution belongs to another bake (%zu "
		                "points, seed %llu, bake %016llx; the bake has "
		                "%zu, seed %llu, and is %016llx): solve again "
		                "on this bake",
		                sol->n, (unsigned long long)sol->bake_seed,
		                (unsigned long long)sol->bake_identity,
		                bake->point_count,
		                (unsigned long long)bake->seed,
		                (unsigned long long)bake->identity);
	/* a stretched cloth leaves wider gaps between its points: the
	 * solver says how far the weight must reach to span them */
	double sigma = opt && opt->sigma > 0       ? opt->sigma
	               : sol->map_sigma > bake->rM ? sol->map_sigma
	                                           : bake->rM;
	if (!(sigma > 0) || !isfinite(sigma))
		return err_fail(err, DRAPE_E_INVALID,
		                "sigma %g is not positive", sigma);
	drape_map *m = calloc(1, sizeof *m);
	if (!m)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	m->bake = bake;
	m->solution = sol;
	m->sigma = sigma;
	m->radius = SUPPORT_SIGMAS * sigma;
	m->inv_r2 = (float)(1.0 / (m->radius * m->radius));
	drape_status st = place_cells(m, sol, err);
	size_t cells =
	    (size_t)m->dim[0] * (size_t)m->dim[1] * (size_t)m->dim[2];
	uint32_t *order = NULL;
	if (!st)
		st = alloc_points(m, sol->count, cells, err);
	if (!st &&
	    !(order = malloc((sol->count ? sol->count : 1) * sizeof *order)))
		st = err_fail(err, DRAPE_E_NOMEM, "out of memory for the map");
	if (!st)
		st = sort_points(m, sol, cells, order, err);
	if (!st)
		map_fit_affine(m, order, opt ? opt->threads : 0);
	free(order);
	if (!st)
		mark_near_moved(m);
	if (!st && opt && opt->tabulate)
		st = map_table_build(m, opt->threads, err);
	if (st) {
		drape_map_free(m);
		return st;
	}
	*out = m;
	return DRAPE_OK;
}

void drape_map_get_view(const drape_map *m, drape_map_view *out)
{
	out->sigma = m->sigma;
	out->inv_r2 = m->inv_r2;
	out->inv_cell = m->inv_cell;
	for (int a = 0; a < 3; a++) {
		out->origin[a] = m->origin[a];
		out->dim[a] = m->dim[a];
		out->t[a] = m->t[a];
	}
	out->start = m->start;
	out->near_moved = m->near_moved;
	out->count = m->count;
	out->g[0] = m->gx;
	out->g[1] = m->gy;
	out->g[2] = m->gz;
	for (int k = 0; k < 9; k++)
		out->m[k] = m->m[k];
	for (int k = 0; k < 4; k++)
		out->q[k] = m->q[k];
	out->moved = m->moved;
}
