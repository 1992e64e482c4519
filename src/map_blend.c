/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The map's blend at a point, before its projection onto the surface:
 * the weighted guesses of the points in the 3 x 3 x 3 cells around it
 * (paper Eq. 5).  The hot loop of every exact query and of the table's
 * build: structure of arrays, four points at a time, no allocation, no
 * branch on whether a point moved (a still point adds exact zeros).
 */
#include "map_internal.h"

#include <math.h>
#include <string.h>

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
	for (uint32_t k = a; k < b; k += MAP_SCAN_LANES) {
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

int map_inner_cell(const drape_map *m, const float p[3], int32_t c[3])
{
	for (int a = 0; a < 3; a++) {
		double u = ((double)p[a] - m->origin[a]) * m->inv_cell;
		if (!(u >= 1 && u < m->dim[a] - 1))
			return 0;
		c[a] = (int32_t)u;
	}
	return 1;
}

/* The blend at p, whose cell c is near a moved point. */
int map_blend_in_cell(const drape_map *m, const float p[3], const int32_t c[3],
                      float d[3], float qs[4])
{
	sums s;
	memset(&s, 0, sizeof s);
	/* cells k - 1 .. k + 1 of a column are one run of points */
	for (int32_t i = c[0] - 1; i <= c[0] + 1; i++)
		for (int32_t j = c[1] - 1; j <= c[1] + 1; j++)
			scan_run(m, p,
			         m->start[map_cell_index(m, i, j, c[2] - 1)],
			         m->start[map_cell_index(m, i, j, c[2] + 2)],
			         qs != NULL, &s);
	if (!(s.wm > 0))
		return 0;
	for (int a = 0; a < 3; a++)
		d[a] = s.d[a] / s.w;
	if (qs)
		for (int a = 0; a < 4; a++)
			qs[a] = s.q[a] / s.w;
	return 1;
}

int map_near_moved(const drape_map *m, const float p[3])
{
	int32_t c[3];
	return map_inner_cell(m, p, c) &&
	       m->near_moved[map_cell_index(m, c[0], c[1], c[2])];
}

int map_blend_exact(const drape_map *m, const float p[3], float d[3],
                    float qs[4])
{
	int32_t c[3];
	return map_inner_cell(m, p, c) &&
	       m->near_moved[map_cell_index(m, c[0], c[1], c[2])] &&
	       map_blend_in_cell(m, p, c, d, qs);
}
