/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Quality figures of a solve: how well constraints are met, how close the
 * points stay to the surface, how much springs stretch, foldovers. */
#include "solve_internal.h"

#include "grid.h"
#include "rotation.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void solve_constraint_image(const solve_state *s, size_t c, double out[3])
{
	/* the region's flow carried the source itself */
	if (s->flow_image) {
		memcpy(out, s->flow_image + 3 * c, 3 * sizeof *out);
		return;
	}
	/* g(x_c) = sum w_i (g~_i + R_i (x_c - g_i)), Gaussian in the rest
	 * distance, over the constraint's finest neighbours */
	const solve_constraint *sc = &s->constraints[c];
	double sigma2 = s->bake->rM * s->bake->rM, wsum = 0;
	double acc[3] = {0, 0, 0};
	for (int k = 0; k < SOLVER_K; k++) {
		uint32_t i = s->constraint_nbr[c * SOLVER_K + k];
		float d[3] = {(float)(sc->from[0] - s->rx[i]),
		              (float)(sc->from[1] - s->ry[i]),
		              (float)(sc->from[2] - s->rz[i])},
		      r[3];
		double d2 = (double)d[0] * d[0] + (double)d[1] * d[1] +
		            (double)d[2] * d[2];
		double w = exp(-0.5 * d2 / sigma2);
		quat_rotate(s->q + 4 * (size_t)i, d, r);
		acc[0] += w * (s->x[i] + r[0]);
		acc[1] += w * (s->y[i] + r[1]);
		acc[2] += w * (s->z[i] + r[2]);
		wsum += w;
	}
	for (int a = 0; a < 3; a++)
		out[a] = wsum > 0 ? acc[a] / wsum : sc->to[a];
}

double solve_constraint_error(const solve_state *s, size_t c)
{
	double g[3];
	solve_constraint_image(s, c, g);
	const double *t = s->constraints[c].to;
	return sqrt((g[0] - t[0]) * (g[0] - t[0]) +
	            (g[1] - t[1]) * (g[1] - t[1]) +
	            (g[2] - t[2]) * (g[2] - t[2]));
}

static int by_value(const void *a, const void *b)
{
	float x = *(const float *)a, y = *(const float *)b;
	return x < y ? -1 : x > y;
}

/* Does the neighbourhood of i map onto the surface mirrored? */
static int folded(const solve_state *s, size_t i)
{
	const solver_level *l = &s->solver->level[s->solver->levels - 1];
	const struct drape_bake *b = s->bake;
	float n[3] = {b->nx[i], b->ny[i], b->nz[i]};
	/* a tangent frame (t1, t2) of the rest surface */
	float t1[3] = {0, -n[2], n[1]};
	if (fabsf(n[0]) > 0.5f) {
		t1[0] = -n[1];
		t1[1] = n[0];
		t1[2] = 0;
	}
	float len = sqrtf(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
	if (!(len > 0))
		return 0;
	for (int a = 0; a < 3; a++)
		t1[a] /= len;
	float t2[3] = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2],
	               n[0] * t1[1] - n[1] * t1[0]};
	/* M = sum d~ d^T; M2_ab = (R t_a) . (M t_b) */
	float m[9] = {0};
	const uint32_t *nb = l->nbr + i * SOLVER_K;
	for (int k = 0; k < SOLVER_K; k++) {
		uint32_t j = nb[k];
		float d[3] = {s->x[j] - s->x[i], s->y[j] - s->y[i],
		              s->z[j] - s->z[i]};
		float r[3] = {s->rx[j] - s->rx[i], s->ry[j] - s->ry[i],
		              s->rz[j] - s->rz[i]};
		for (int u = 0; u < 3; u++)
			for (int v = 0; v < 3; v++)
				m[3 * u + v] += d[u] * r[v];
	}
	const float *t[2] = {t1, t2};
	float rt[2][3], mt[2][3], m2[2][2];
	for (int a = 0; a < 2; a++) {
		quat_rotate(s->q + 4 * i, t[a], rt[a]);
		for (int u = 0; u < 3; u++)
			mt[a][u] = m[3 * u] * t[a][0] + m[3 * u + 1] * t[a][1] +
			           m[3 * u + 2] * t[a][2];
	}
	for (int a = 0; a < 2; a++)
		for (int c = 0; c < 2; c++)
			m2[a][c] = rt[a][0] * mt[c][0] + rt[a][1] * mt[c][1] +
			           rt[a][2] * mt[c][2];
	return m2[0][0] * m2[1][1] - m2[0][1] * m2[1][0] < 0;
}

void solve_report_fill(solve_state *s, drape_solve_report *r)
{
	r->points = s->n;
	r->constraints = s->c;
	double sum = 0, worst = 0;
	for (size_t c = 0; c < s->c; c++) {
		double e = solve_constraint_error(s, c);
		sum += e;
		worst = e > worst ? e : worst;
	}
	r->constraint_error_max = worst;
	r->constraint_error_mean = s->c ? sum / (double)s->c : 0;

	const offset_grid *g = &s->bake->grid;
	float *dist = malloc((s->n ? s->n : 1) * sizeof *dist);
	size_t nd = 0;
	r->off_band = 0;
	for (size_t i = 0; i < s->n && dist; i++) {
		float p[3] = {s->x[i], s->y[i], s->z[i]}, q[3];
		/* the projection the solver uses */
		if (!grid_project(g, p, q)) {
			r->off_band++;
			continue;
		}
		float dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
		dist[nd++] =
		    sqrtf(dx * dx + dy * dy + dz * dz) / (float)g->voxel_size;
	}
	if (dist && nd) {
		qsort(dist, nd, sizeof *dist, by_value);
		r->surface_p50 = dist[nd / 2];
		r->surface_p99 = dist[(size_t)(0.99 * (double)(nd - 1))];
		r->surface_max = dist[nd - 1];
	}
	free(dist);

	const solver_level *l = &s->solver->level[s->solver->levels - 1];
	double ssum = 0, smax = 0;
	size_t springs = 0;
	r->foldovers = 0;
	for (size_t i = 0; i < s->n; i++) {
		for (int k = 0; k < SOLVER_K; k++) {
			uint32_t j = l->nbr[i * SOLVER_K + k];
			float rest = l->rest[i * SOLVER_K + k];
			if (!(rest > 0))
				continue;
			float dx = s->x[j] - s->x[i], dy = s->y[j] - s->y[i],
			      dz = s->z[j] - s->z[i];
			double e =
			    fabs(sqrt(dx * dx + dy * dy + dz * dz) / rest - 1);
			ssum += e;
			smax = e > smax ? e : smax;
			springs++;
		}
		if (!s->outside[i] && folded(s, i))
			r->foldovers++;
	}
	r->strain_mean = springs ? ssum / (double)springs : 0;
	r->strain_max = smax;
	r->point_updates = s->updates;
}
