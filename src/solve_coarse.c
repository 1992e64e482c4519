/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The coarsest level, solved as-rigid-as-possible (Sorkine and Alexa 2007)
 * on its spring graph, alternating with the surface projection.
 *
 * Plain relaxation of a cloth held at one place converges very slowly
 * (measured: the largest move shrinks by only 2 % per Gauss-Seidel sweep),
 * because the cloth's large-scale motion must creep out spring by spring.
 * The local/global iteration reaches a rigid motion in one step: the local
 * step fits each point's rotation to its neighbours, the global step solves
 * the graph Laplacian for the positions those rotations ask for (conjugate
 * gradients, warm-started), and the surface step puts the points back on
 * the surface.  Every finer level inherits this solution through Eq. 6.
 * Sequential and in double precision, so deterministic.
 */
#include "solve_internal.h"

#include "error_internal.h"
#include "grid.h"
#include "rotation.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define CG_ITERATIONS 200

static int by_u32(const void *a, const void *b)
{
	uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
	return x < y ? -1 : x > y;
}

void coarse_free(coarse_system *c)
{
	free(c->row);
	free(c->col);
	free(c->active);
	free(c->work);
	memset(c, 0, sizeof *c);
}

/* The symmetric spring graph of level 0, and which points it solves:
 * the free ones that a spring path links to a held point (the rest have
 * nothing to move them). */
drape_status coarse_setup(solve_state *s, coarse_system *c, drape_error *err)
{
	const solver_level *l = &s->solver->level[0];
	size_t n = l->count;
	memset(c, 0, sizeof *c);
	c->n = n;
	uint32_t *deg = calloc(n + 1, sizeof *deg);
	c->row = calloc(n + 1, sizeof *c->row);
	c->active = calloc(n ? n : 1, 1);
	c->work = malloc(7 * 3 * (n ? n : 1) * sizeof *c->work);
	if (!deg || !c->row || !c->active || !c->work) {
		free(deg);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	for (size_t i = 0; i < n; i++)
		for (int k = 0; k < SOLVER_K; k++) {
			uint32_t j = l->nbr[i * SOLVER_K + k];
			if (j == i)
				continue;
			deg[i]++;
			deg[j]++;
		}
	for (size_t i = 0; i < n; i++)
		c->row[i + 1] = c->row[i] + deg[i];
	c->col = malloc((c->row[n] ? c->row[n] : 1) * sizeof *c->col);
	if (!c->col) {
		free(deg);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	memset(deg, 0, (n + 1) * sizeof *deg);
	for (size_t i = 0; i < n; i++)
		for (int k = 0; k < SOLVER_K; k++) {
			uint32_t j = l->nbr[i * SOLVER_K + k];
			if (j == i)
				continue;
			c->col[c->row[i] + deg[i]++] = j;
			c->col[c->row[j] + deg[j]++] = (uint32_t)i;
		}
	/* sort each row and drop the duplicates of mutual neighbours */
	uint32_t at = 0;
	for (size_t i = 0; i < n; i++) {
		uint32_t a = c->row[i], b = c->row[i + 1];
		qsort(c->col + a, b - a, sizeof *c->col, by_u32);
		c->row[i] = at;
		for (uint32_t e = a; e < b; e++)
			if (e == a || c->col[e] != c->col[e - 1])
				c->col[at++] = c->col[e];
	}
	c->row[n] = at;
	free(deg);

	/* active: free and reachable from a held point */
	uint32_t *queue = malloc((n ? n : 1) * sizeof *queue);
	uint8_t *seen = calloc(n ? n : 1, 1);
	if (!queue || !seen) {
		free(queue);
		free(seen);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	size_t head = 0, tail = 0;
	for (size_t i = 0; i < n; i++)
		if (s->fixed[i]) {
			seen[i] = 1;
			queue[tail++] = (uint32_t)i;
		}
	while (head < tail) {
		uint32_t i = queue[head++];
		if (!s->fixed[i])
			c->active[i] = 1;
		for (uint32_t e = c->row[i]; e < c->row[i + 1]; e++)
			if (!seen[c->col[e]]) {
				seen[c->col[e]] = 1;
				queue[tail++] = c->col[e];
			}
	}
	free(queue);
	free(seen);
	return DRAPE_OK;
}

/* y = L x on the active points, x given for all (inactive entries 0). */
static void laplacian(const coarse_system *c, const double *x, double *y)
{
	for (size_t i = 0; i < c->n; i++) {
		if (!c->active[i])
			continue;
		for (int a = 0; a < 3; a++) {
			double v =
			    (double)(c->row[i + 1] - c->row[i]) * x[3 * i + a];
			for (uint32_t e = c->row[i]; e < c->row[i + 1]; e++) {
				uint32_t j = c->col[e];
				if (c->active[j])
					v -= x[3 * j + a];
			}
			y[3 * i + a] = v;
		}
	}
}

static double dot_active(const coarse_system *c, const double *a,
                         const double *b)
{
	double s = 0;
	for (size_t i = 0; i < c->n; i++)
		if (c->active[i])
			s += a[3 * i] * b[3 * i] + a[3 * i + 1] * b[3 * i + 1] +
			     a[3 * i + 2] * b[3 * i + 2];
	return s;
}

/* Conjugate gradients for L x = b on the active points, from x. */
static void conjugate_gradients(const coarse_system *c, const double *b,
                                double *x, double *r, double *p, double *q,
                                double tol2)
{
	size_t n3 = 3 * c->n;
	laplacian(c, x, q);
	for (size_t k = 0; k < n3; k++)
		r[k] = c->active[k / 3] ? b[k] - q[k] : 0;
	memcpy(p, r, n3 * sizeof *p);
	double rr = dot_active(c, r, r);
	for (int it = 0; it < CG_ITERATIONS && rr > tol2; it++) {
		laplacian(c, p, q);
		double pq = dot_active(c, p, q);
		if (!(pq > 0))
			break;
		double alpha = rr / pq;
		for (size_t k = 0; k < n3; k++)
			if (c->active[k / 3]) {
				x[k] += alpha * p[k];
				r[k] -= alpha * q[k];
			}
		double rr2 = dot_active(c, r, r);
		double beta = rr2 / rr;
		rr = rr2;
		for (size_t k = 0; k < n3; k++)
			p[k] = c->active[k / 3] ? r[k] + beta * p[k] : 0;
	}
}

int coarse_solve(solve_state *s, coarse_system *c, float tol, int iterations)
{
	const offset_grid *g = &s->bake->grid;
	size_t n = c->n;
	double *x = c->work, *b = x + 3 * n, *r = b + 3 * n, *p = r + 3 * n,
	       *q = p + 3 * n;
	double scale = s->bake->rM;
	int it;
	for (it = 0; it < iterations; it++) {
		/* global step: L x = sum (R_i + R_j)/2 (r_i - r_j) + held */
		for (size_t i = 0; i < n; i++) {
			x[3 * i] = s->x[i];
			x[3 * i + 1] = s->y[i];
			x[3 * i + 2] = s->z[i];
			if (!c->active[i]) {
				b[3 * i] = b[3 * i + 1] = b[3 * i + 2] = 0;
				continue;
			}
			double acc[3] = {0, 0, 0};
			for (uint32_t e = c->row[i]; e < c->row[i + 1]; e++) {
				uint32_t j = c->col[e];
				float d[3] = {s->rx[i] - s->rx[j],
				              s->ry[i] - s->ry[j],
				              s->rz[i] - s->rz[j]},
				      ri[3], rj[3];
				quat_rotate(s->q + 4 * i, d, ri);
				quat_rotate(s->q + 4 * (size_t)j, d, rj);
				for (int a = 0; a < 3; a++)
					acc[a] += 0.5 * ((double)ri[a] + rj[a]);
				if (!c->active[j]) {
					acc[0] += s->x[j];
					acc[1] += s->y[j];
					acc[2] += s->z[j];
				}
			}
			memcpy(b + 3 * i, acc, sizeof acc);
		}
		double tol2 = 1e-14 * scale * scale * (double)n;
		conjugate_gradients(c, b, x, r, p, q, tol2);
		/* surface step */
		float moved = 0;
		for (size_t i = 0; i < n; i++) {
			if (!c->active[i])
				continue;
			float from[3] = {s->x[i], s->y[i], s->z[i]};
			float to[3] = {(float)x[3 * i], (float)x[3 * i + 1],
			               (float)x[3 * i + 2]};
			grid_surface_step(g, from, to, s->w_surface);
			float dx = to[0] - from[0], dy = to[1] - from[1],
			      dz = to[2] - from[2];
			float d2 = dx * dx + dy * dy + dz * dz;
			moved = d2 > moved ? d2 : moved;
			s->x[i] = to[0];
			s->y[i] = to[1];
			s->z[i] = to[2];
		}
		s->updates += n;
		if (sqrtf(moved) < tol)
			break;
		/* local step: each point's rotation from its neighbours */
		for (size_t i = 0; i < n; i++) {
			float m[9] = {0};
			for (uint32_t e = c->row[i]; e < c->row[i + 1]; e++) {
				uint32_t j = c->col[e];
				float d[3] = {s->x[j] - s->x[i],
				              s->y[j] - s->y[i],
				              s->z[j] - s->z[i]};
				float w[3] = {s->rx[j] - s->rx[i],
				              s->ry[j] - s->ry[i],
				              s->rz[j] - s->rz[i]};
				for (int u = 0; u < 3; u++)
					for (int v = 0; v < 3; v++)
						m[3 * u + v] += d[u] * w[v];
			}
			quat_extract_rotation(m, s->q + 4 * i, 8);
		}
	}
	return it;
}
