/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Each moved point's guess made affine.  The paper's guess for where y
 * came from, g_i + R_i^-1 (y - g~_i), turns the offset but keeps its
 * length: where the cloth is compressed fourfold ahead of a long drag it
 * reaches four times too far, and neighbouring guesses disagree enough to
 * fold the blend.  The local inverse deformation G_i, fitted by least
 * squares to the rest and deformed offsets of the neighbours within the
 * weight's reach, is exact for any affine motion, so the blend of the
 * guesses g_i + G_i (y - g~_i) follows a smooth deformation to second
 * order.  The normal is one more pair in the fit (the rest normal to the
 * deformed one, R_i n), so G_i is whole for a surface's flat neighbourhood
 * and maps a query off the surface (the table's band voxels) off it by
 * the same height.  Where the fit is degenerate (too few neighbours, or
 * turned inside out) the point keeps R_i^-1.
 */
#include "map_internal.h"

#include "bake_internal.h"

#include <math.h>
#include <omp.h>

static int invert3(const double a[9], double o[9])
{
	double c0 = a[4] * a[8] - a[5] * a[7], c1 = a[5] * a[6] - a[3] * a[8],
	       c2 = a[3] * a[7] - a[4] * a[6];
	double det = a[0] * c0 + a[1] * c1 + a[2] * c2;
	double tr = a[0] + a[4] + a[8];
	if (!(det > 1e-9 * tr * tr * tr))
		return 0;
	double inv = 1 / det;
	o[0] = c0 * inv;
	o[1] = (a[2] * a[7] - a[1] * a[8]) * inv;
	o[2] = (a[1] * a[5] - a[2] * a[4]) * inv;
	o[3] = c1 * inv;
	o[4] = (a[0] * a[8] - a[2] * a[6]) * inv;
	o[5] = (a[2] * a[3] - a[0] * a[5]) * inv;
	o[6] = c2 * inv;
	o[7] = (a[1] * a[6] - a[0] * a[7]) * inv;
	o[8] = (a[0] * a[4] - a[1] * a[3]) * inv;
	return 1;
}

static double det3(const double a[9])
{
	return a[0] * (a[4] * a[8] - a[5] * a[7]) -
	       a[1] * (a[3] * a[8] - a[5] * a[6]) +
	       a[2] * (a[3] * a[7] - a[4] * a[6]);
}

/* Sums of point k's neighbours j within the reach: A = sum w e d^T and
 * B = sum w d d^T, d the deformed offset and e the rest one. */
static size_t gather(const drape_map *m, size_t k, double a[9], double b[9])
{
	const float p[3] = {m->gx[k], m->gy[k], m->gz[k]};
	int32_t c[3];
	size_t got = 0;
	if (!map_inner_cell(m, p, c))
		return 0;
	for (int32_t i = c[0] - 1; i <= c[0] + 1; i++)
		for (int32_t j = c[1] - 1; j <= c[1] + 1; j++) {
			uint32_t
			    lo = m->start[map_cell_index(m, i, j, c[2] - 1)],
			    hi = m->start[map_cell_index(m, i, j, c[2] + 2)];
			for (uint32_t n = lo; n < hi; n++) {
				if (n == k)
					continue;
				double d[3] = {m->gx[n] - p[0], m->gy[n] - p[1],
				               m->gz[n] - p[2]};
				double r2 =
				    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) *
				    m->inv_r2;
				if (!(r2 < 1))
					continue;
				double u = 1 - r2, w = u * u * u * u;
				double e[3] = {d[0] + m->t[0][n] - m->t[0][k],
				               d[1] + m->t[1][n] - m->t[1][k],
				               d[2] + m->t[2][n] - m->t[2][k]};
				for (int r = 0; r < 3; r++)
					for (int s = 0; s < 3; s++) {
						a[3 * r + s] += w * e[r] * d[s];
						b[3 * r + s] += w * d[r] * d[s];
					}
				got++;
			}
		}
	return got;
}

static void fit_point(drape_map *m, size_t k, const float rest_normal[3])
{
	double a[9] = {0}, b[9] = {0}, rt[9];
	if (gather(m, k, a, b) < 3)
		return;
	for (int e = 0; e < 9; e++)
		rt[e] = m->m[e][k] + (e % 4 == 0);
	/* R^-1 n_d = n_r: n_d = R n_r = (R^-1)^T n_r */
	double nr[3] = {rest_normal[0], rest_normal[1], rest_normal[2]}, nd[3];
	double len = sqrt(nr[0] * nr[0] + nr[1] * nr[1] + nr[2] * nr[2]);
	if (!(len > 0))
		return;
	for (int e = 0; e < 3; e++)
		nr[e] /= len;
	for (int e = 0; e < 3; e++)
		nd[e] = rt[e] * nr[0] + rt[3 + e] * nr[1] + rt[6 + e] * nr[2];
	double mu = b[0] + b[4] + b[8];
	for (int r = 0; r < 3; r++)
		for (int s = 0; s < 3; s++) {
			a[3 * r + s] += mu * nr[r] * nd[s];
			b[3 * r + s] += mu * nd[r] * nd[s];
		}
	double bi[9], g[9];
	if (!invert3(b, bi))
		return;
	for (int r = 0; r < 3; r++)
		for (int s = 0; s < 3; s++)
			g[3 * r + s] = a[3 * r] * bi[s] +
			               a[3 * r + 1] * bi[3 + s] +
			               a[3 * r + 2] * bi[6 + s];
	if (!(det3(g) > 0))
		return;
	for (int e = 0; e < 9; e++)
		m->m[e][k] = (float)(g[e] - (e % 4 == 0));
}

void map_fit_affine(drape_map *m, const uint32_t *order, int threads)
{
	const struct drape_bake *b = m->bake;
	int nt = threads > 0 ? threads : omp_get_max_threads();
	/* each point reads the others' positions and writes only its own
	 * G: any order, any thread count, the same bytes */
#pragma omp parallel for schedule(dynamic, 256) num_threads(nt)
	for (size_t k = 0; k < m->count; k++) {
		uint32_t i = order[k];
		if (!m->moved[k] || i >= b->point_count)
			continue;
		const float n[3] = {b->nx[i], b->ny[i], b->nz[i]};
		fit_point(m, k, n);
	}
}
