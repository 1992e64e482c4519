/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Packing a brick's closest points into its code and residuals.  Within a
 * brick the offset from a voxel centre to its closest point is nearly
 * affine in the voxel's position (exactly so for a plane: the offset is
 * minus the distance along the normal), so each brick stores the least-
 * squares affine fit and each active voxel its residual.  Where the
 * residuals stay within 127 steps of at most 0.0115 voxel, a component
 * takes 8 bits and the rounding moves a point by under 0.01 voxel; across
 * creases and thin parts, where they do not, 16 bits.
 */
#include "grid.h"

#include "error_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NARROW_STEP_MAX 0.0115 /* sqrt(3) / 2 of it: under 0.01 voxel */

drape_status grid_pack_begin(offset_grid *g, drape_error *err)
{
	size_t m = g->brick_count ? g->brick_count : 1;
	free(g->code);
	free(g->data);
	g->code = calloc(m, sizeof *g->code);
	size_t active = 0;
	for (size_t b = 0; g->code && b < g->brick_count; b++) {
		unsigned before = 0;
		for (unsigned w = 0; w < 8; w++) {
			g->code[b].rank[w] = (uint16_t)before;
			before += grid_popcount64(g->mask[8 * b + w]);
		}
		active += before;
	}
	/* the widest packing bounds the data; grid_pack_end trims it */
	if (active > (GRID_WIDE_START - 1) / 6)
		return err_fail(err, DRAPE_E_INPUT,
		                "offset grid too large (%zu active voxels)",
		                active);
	g->data = malloc(6 * (active ? active : 1));
	if (!g->code || !g->data)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory packing the grid");
	g->active_count = active;
	g->data_bytes = 0;
	return DRAPE_OK;
}

/* Solves the 4 x 4 system a x = r for three right-hand sides (Gaussian
 * elimination with partial pivoting, in a fixed order). */
static void solve4(double a[4][4], double r[3][4], double x[3][4])
{
	for (int c = 0; c < 4; c++) {
		int p = c;
		for (int i = c + 1; i < 4; i++)
			if (fabs(a[i][c]) > fabs(a[p][c]))
				p = i;
		for (int k = 0; k < 4; k++) {
			double t = a[c][k];
			a[c][k] = a[p][k];
			a[p][k] = t;
		}
		for (int s = 0; s < 3; s++) {
			double t = r[s][c];
			r[s][c] = r[s][p];
			r[s][p] = t;
		}
		for (int i = c + 1; i < 4; i++) {
			double f = a[i][c] / a[c][c];
			for (int k = c; k < 4; k++)
				a[i][k] -= f * a[c][k];
			for (int s = 0; s < 3; s++)
				r[s][i] -= f * r[s][c];
		}
	}
	for (int s = 0; s < 3; s++)
		for (int c = 3; c >= 0; c--) {
			double v = r[s][c];
			for (int k = c + 1; k < 4; k++)
				v -= a[c][k] * x[s][k];
			x[s][c] = v / a[c][c];
		}
}

void grid_pack_brick(offset_grid *g, size_t b, const float *points)
{
	const double inv = 1.0 / g->voxel_size;
	const int32_t *o = g->origin + 3 * b;
	const uint64_t *mask = g->mask + 8 * b;
	/* offsets of the active voxels, in voxels, and the normal equations
	 * of the fit over (x - 3.5, y - 3.5, z - 3.5, 1); a small ridge
	 * keeps a flat or tiny set of voxels solvable */
	static const double ridge = 1e-3;
	double a[4][4] = {{ridge, 0, 0, 0},
	                  {0, ridge, 0, 0},
	                  {0, 0, ridge, 0},
	                  {0, 0, 0, ridge}};
	double r[3][4] = {{0}};
	for (unsigned v = 0; v < GRID_BRICK_VOXELS; v++) {
		if (!grid_voxel_active(mask, v))
			continue;
		const double x[4] = {(double)(v >> 6) - 3.5,
		                     (double)(v >> 3 & 7) - 3.5,
		                     (double)(v & 7) - 3.5, 1};
		const int32_t c[3] = {o[0] + (int32_t)(v >> 6),
		                      o[1] + (int32_t)(v >> 3 & 7),
		                      o[2] + (int32_t)(v & 7)};
		for (int s = 0; s < 3; s++) {
			double d = points[3 * v + s] * inv - (double)c[s];
			for (int i = 0; i < 4; i++)
				r[s][i] += x[i] * d;
		}
		for (int i = 0; i < 4; i++)
			for (int k = 0; k < 4; k++)
				a[i][k] += x[i] * x[k];
	}
	grid_code *code = g->code + b;
	double fit[3][4];
	solve4(a, r, fit);
	for (int s = 0; s < 3; s++)
		for (int i = 0; i < 4; i++)
			code->model[4 * s + i] = (float)fit[s][i];
	/* the residuals against the fit as lookups evaluate it, in floats */
	double worst = 0;
	for (int pass = 0; pass < 2; pass++) {
		const int wide = worst > 127 * NARROW_STEP_MAX;
		const double limit = wide ? 32767 : 127;
		const double unit = worst > 0 ? worst / limit : 1;
		if (pass == 1) {
			code->unit = (float)unit;
			code->start = (uint32_t)g->data_bytes |
			              (wide ? GRID_WIDE_START : 0);
		}
		uint8_t *at = g->data + g->data_bytes;
		for (unsigned v = 0; v < GRID_BRICK_VOXELS; v++) {
			if (!grid_voxel_active(mask, v))
				continue;
			const float x = (float)(v >> 6),
			            y = (float)(v >> 3 & 7), z = (float)(v & 7);
			const int32_t c[3] = {o[0] + (int32_t)(v >> 6),
			                      o[1] + (int32_t)(v >> 3 & 7),
			                      o[2] + (int32_t)(v & 7)};
			for (int s = 0; s < 3; s++) {
				double res = points[3 * v + s] * inv -
				             (double)c[s] -
				             (double)grid_fit(code, s, x, y, z);
				if (pass == 0) {
					worst = fmax(worst, fabs(res));
					continue;
				}
				double q = nearbyint(res / (double)code->unit);
				q = q > limit ? limit : q < -limit ? -limit : q;
				if (wide) {
					int16_t w = (int16_t)q;
					memcpy(at, &w, sizeof w);
					at += 2;
				} else {
					*at++ = (uint8_t)(int8_t)q;
				}
			}
		}
		if (pass == 1)
			g->data_bytes = (size_t)(at - g->data);
	}
}

void grid_pack_end(offset_grid *g)
{
	uint8_t *trimmed = realloc(g->data, g->data_bytes ? g->data_bytes : 1);
	if (trimmed)
		g->data = trimmed;
}
