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
#include "solve_internal.h"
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
/* Points a scan step weighs at once. */
#define SCAN_LANES 4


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

/* Cell (i, j, k) in the cell arrays, k fastest. */
static inline size_t cell_index(const drape_map *m, int32_t i, int32_t j,
                                int32_t k)
{
	return ((size_t)i * (size_t)m->dim[1] + (size_t)j) * (size_t)m->dim[2] +
	       (size_t)k;
}

static size_t cell_of(const drape_map *m, const float p[3], int32_t c[3])
{
	for (int a = 0; a < 3; a++) {
		double u = ((double)p[a] - m->origin[a]) * m->inv_cell;
		int32_t k = (int32_t)u;
		c[a] = k < 0 ? 0 : k >= m->dim[a] ? m->dim[a] - 1 : k;
	}
	return cell_index(m, c[0], c[1], c[2]);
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
	int ok = 1;
	float **arrays[] = {&m->gx,   &m->gy,   &m->gz,   &m->m[0], &m->m[1],
	                    &m->m[2], &m->m[3], &m->m[4], &m->m[5], &m->m[6],
	                    &m->m[7], &m->m[8], &m->t[0], &m->t[1], &m->t[2],
	                    &m->q[0], &m->q[1], &m->q[2], &m->q[3], &m->moved};
	/* SCAN_LANES - 1 zeros after the last point: a scan reads whole
	 * lanes past the end of a run, and those lanes weigh nothing */
	for (size_t a = 0; a < sizeof arrays / sizeof *arrays; a++)
		ok &= (*arrays[a] = calloc(nn + SCAN_LANES, sizeof(float))) !=
		      NULL;
	uint32_t *cell_of_point = malloc(nn * sizeof *cell_of_point);
	if (!m->start || !m->near_moved || !ok || !cell_of_point) {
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
					m->near_moved[cell_index(m, i, j, l)] = 1;
				}
	}
	free(cell_of_point);
	if (opt && opt->tabulate) {
		st = map_table_build(m, opt->threads, err);
		if (st) {
			drape_map_free(m);
			return st;
		}
	}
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

/* Sums over one run of points [a, b): weights, weights of moved points,
 * displacements, and (when want_q) rotations. */
typedef struct sums {
	float w, wm, d[3], q[4];
} sums;

/* Four lanes of floats (GCC and clang vector extensions: SSE on x86-64,
 * NEON on arm64, plain code elsewhere); the same operations in the same
 * order on every machine of one architecture. */
typedef float v4f __attribute__((vector_size(16)));
typedef int32_t v4i __attribute__((vector_size(16)));

static inline v4f load4(const float *p)
{
	v4f v;
	memcpy(&v, p, sizeof v);
	return v;
}

static inline float sum4(v4f v)
{
	return (v[0] + v[1]) + (v[2] + v[3]);
}

/* The weight (1 - r^2/R^2)^4 inside the support, 0 outside. */
static inline v4f weight4(v4f t)
{
	const v4f one = {1, 1, 1, 1};
	v4i inside = t < one;
	v4f u = (v4f)((v4i)(one - t) & inside);
	u *= u;
	return u * u;
}

static void scan_run(const drape_map *m, const float p[3], uint32_t a,
                     uint32_t b, int want_q, sums *s)
{
	const float inv_r2 = m->inv_r2;
	const v4f px = {p[0], p[0], p[0], p[0]}, py = {p[1], p[1], p[1], p[1]},
	          pz = {p[2], p[2], p[2], p[2]},
	          ir = {inv_r2, inv_r2, inv_r2, inv_r2};
	const v4i lane = {0, 1, 2, 3};
	v4f w = {0, 0, 0, 0}, wm = w, dx = w, dy = w, dz = w, q0 = w, q1 = w,
	    q2 = w, q3 = w;
	/* whole lanes; those at or past b are masked out (runs are short,
	 * a handful of points, so a scalar remainder would cost the most) */
	for (uint32_t k = a; k < b; k += SCAN_LANES) {
		v4f ex = px - load4(m->gx + k), ey = py - load4(m->gy + k),
		    ez = pz - load4(m->gz + k);
		v4i end = {(int32_t)(b - k), (int32_t)(b - k), (int32_t)(b - k),
		           (int32_t)(b - k)};
		v4f wk = weight4((ex * ex + ey * ey + ez * ez) * ir);
		wk = (v4f)((v4i)wk & (lane < end));
		w += wk;
		wm += wk * load4(m->moved + k);
		/* x_k(y) - y = (g - g~) + (R^T - I)(y - g~); zero if still */
		dx += wk * (load4(m->t[0] + k) + load4(m->m[0] + k) * ex +
		            load4(m->m[1] + k) * ey + load4(m->m[2] + k) * ez);
		dy += wk * (load4(m->t[1] + k) + load4(m->m[3] + k) * ex +
		            load4(m->m[4] + k) * ey + load4(m->m[5] + k) * ez);
		dz += wk * (load4(m->t[2] + k) + load4(m->m[6] + k) * ex +
		            load4(m->m[7] + k) * ey + load4(m->m[8] + k) * ez);
		if (want_q) {
			q0 += wk * load4(m->q[0] + k);
			q1 += wk * load4(m->q[1] + k);
			q2 += wk * load4(m->q[2] + k);
			q3 += wk * load4(m->q[3] + k);
		}
	}
	s->w += sum4(w);
	s->wm += sum4(wm);
	s->d[0] += sum4(dx);
	s->d[1] += sum4(dy);
	s->d[2] += sum4(dz);
	s->q[0] += sum4(q0);
	s->q[1] += sum4(q1);
	s->q[2] += sum4(q2);
	s->q[3] += sum4(q3);
}

/* The cell of p, or 0 when p lies in the outer ring of cells, out of
 * every point's reach. */
static int inner_cell(const drape_map *m, const float p[3], int32_t c[3])
{
	for (int a = 0; a < 3; a++) {
		double u = ((double)p[a] - m->origin[a]) * m->inv_cell;
		if (!(u >= 1 && u < m->dim[a] - 1))
			return 0;
		c[a] = (int32_t)u;
	}
	return 1;
}

static void normalize_quat(const float qs[4], float q[4])
{
	float len = sqrtf(qs[0] * qs[0] + qs[1] * qs[1] + qs[2] * qs[2] +
	                  qs[3] * qs[3]);
	for (int e = 0; e < 4; e++)
		q[e] = qs[e] / len;
}

int map_near_moved(const drape_map *m, const float p[3])
{
	int32_t c[3];
	return inner_cell(m, p, c) &&
	       m->near_moved[cell_index(m, c[0], c[1], c[2])];
}

int drape_map_reaches(const drape_map *m, const float y[3])
{
	return map_near_moved(m, y);
}

/* The blend at p, whose cell c is near a moved point. */
static int blend_in_cell(const drape_map *m, const float p[3],
                         const int32_t c[3], float d[3], float qs[4])
{
	sums s;
	memset(&s, 0, sizeof s);
	/* cells k - 1 .. k + 1 of a column are one run of points */
	for (int32_t i = c[0] - 1; i <= c[0] + 1; i++)
		for (int32_t j = c[1] - 1; j <= c[1] + 1; j++)
			scan_run(m, p, m->start[cell_index(m, i, j, c[2] - 1)],
			         m->start[cell_index(m, i, j, c[2] + 2)], qs != NULL,
			         &s);
	if (!(s.wm > 0))
		return 0;
	for (int a = 0; a < 3; a++)
		d[a] = s.d[a] / s.w;
	if (qs)
		for (int a = 0; a < 4; a++)
			qs[a] = s.q[a] / s.w;
	return 1;
}

int map_blend_exact(const drape_map *m, const float p[3], float d[3],
                    float qs[4])
{
	int32_t c[3];
	return inner_cell(m, p, c) &&
	       m->near_moved[cell_index(m, c[0], c[1], c[2])] &&
	       blend_in_cell(m, p, c, d, qs);
}

int drape_map_eval(const drape_map *m, const float y[3], float x[3],
                   float q[4])
{
	float p[3] = {y[0], y[1], y[2]}, d[3], qs[4];
	int32_t c[3];
	/* the identity fast path: one byte */
	if (!inner_cell(m, p, c) ||
	    !m->near_moved[cell_index(m, c[0], c[1], c[2])]) {
		identity(y, x, q);
		return 0;
	}
	if (m->table.count && map_table_blend(m, p, d, qs)) {
		for (int a = 0; a < 3; a++)
			x[a] = p[a] + d[a];
		if (q)
			normalize_quat(qs, q);
		return 1;
	}
	if (!blend_in_cell(m, p, c, d, q ? qs : NULL)) {
		identity(y, x, q);
		return 0;
	}
	float blend[3] = {p[0] + d[0], p[1] + d[1], p[2] + d[2]};
	/* onto the surface.  A blend of guesses from two sheets (floor and
	 * wall, where an edit piles the cloth at a crease) can land out of
	 * the band, in the air between them: then it slides there from y,
	 * which is on the surface, by the solver's surface step, and lands on
	 * the sheet the step meets.  Past an open edge it floats on in the
	 * edge's plane, as the points do. */
	float on[3];
	if (grid_project(&m->bake->grid, blend, on)) {
		memcpy(blend, on, sizeof on);
	} else {
		solve_surface_step(&m->bake->grid, p, blend, 1.0f);
		if (grid_project(&m->bake->grid, blend, on))
			memcpy(blend, on, sizeof on);
	}
	memcpy(x, blend, sizeof blend);
	if (q)
		normalize_quat(qs, q);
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
