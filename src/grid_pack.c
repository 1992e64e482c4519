/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Packing a brick's closest points into its code and residuals.  Within a
 * brick the offset from a voxel centre to its closest point is nearly
 * affine in the voxel's position (exactly so for a plane: the offset is
 * minus the distance along the normal), so each brick stores the least-
 * squares affine fit and each active voxel its residual.  Where the
 * residuals stay within 127 steps of at most 0.0115 voxel, a component
 * takes 8 bits and the rounding moves a point by under 0.01 voxel; across
 * creases and thin parts, where they do not, 16 bits.  Steps are 0.008
 * voxel or coarser: within 0.007 voxel, and small numbers for a file to
 * store (grid_file.c).
 */
#include "grid.h"

#include "error_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NARROW_STEP_MAX 0.0115 /* sqrt(3) / 2 of it: under 0.01 voxel */
#define STEP_MIN 0.008         /* rounding within 0.007 voxel */

/* Each brick's ranks from its mask; the active voxels of all of them. */
static size_t set_ranks(offset_grid *g)
{
	size_t active = 0;
	for (size_t b = 0; b < g->brick_count; b++) {
		unsigned before = 0;
		for (unsigned w = 0; w < 8; w++) {
			g->code[b].rank[w] = (uint16_t)before;
			before += grid_popcount64(g->mask[8 * b + w]);
		}
		active += before;
	}
	return active;
}

static drape_status too_large(size_t active, drape_error *err)
{
	return err_fail(err, DRAPE_E_INPUT,
	                "offset grid too large (%zu active voxels)", active);
}

drape_status grid_pack_begin(offset_grid *g, drape_error *err)
{
	size_t m = g->brick_count ? g->brick_count : 1;
	free(g->code);
	free(g->data);
	g->data = NULL;
	g->code = calloc(m, sizeof *g->code);
	if (!g->code)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory packing the grid");
	const size_t active = set_ranks(g);
	/* the widest packing bounds the data; grid_pack_end trims it */
	if (active > (GRID_WIDE_START - 1) / 6)
		return too_large(active, err);
	g->data = malloc(6 * (active ? active : 1));
	if (!g->data)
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

/* Fits brick b's offsets into code (all but its start's offset, which
 * holds only the wide bit) and writes its residuals to out; returns their
 * bytes. */
static size_t pack_brick(const offset_grid *g, size_t b, const float *points,
                         grid_code *code, uint8_t *out)
{
	const double inv = 1.0 / g->voxel_size;
	const int32_t *o = g->origin + 3 * b;
	const uint64_t *mask = g->mask + 8 * b;
	/* offsets of the active voxels, in voxels, and the normal equations
	 * of the fit over (x - 3.5, y - 3.5, z - 3.5, 1); a small ridge on
	 * the slopes keeps a flat or tiny set of voxels solvable (the
	 * constant stays free of it: a ridge there pulled a plane's offsets
	 * off it by 1e-5 voxel, which the steps no longer take up) */
	static const double ridge = 1e-6;
	double a[4][4] = {
	    {ridge, 0, 0, 0}, {0, ridge, 0, 0}, {0, 0, ridge, 0}, {0, 0, 0, 0}};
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
	if (a[3][3] == 0)
		a[3][3] = 1; /* no active voxel: a zero fit */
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
		/* no finer than STEP_MIN: finer steps buy accuracy
		 * far inside the bound at the price of bigger numbers, which
		 * a file then stores in more bits */
		const double unit =
		    worst > 0 ? fmax(worst / limit, STEP_MIN) : 1;
		if (pass == 1) {
			code->unit = (float)unit;
			code->start = wide ? GRID_WIDE_START : 0;
		}
		uint8_t *at = out;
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
			return (size_t)(at - out);
	}
	return 0;
}

void grid_pack_brick(offset_grid *g, size_t b, const float *points)
{
	grid_code *code = g->code + b;
	const size_t n =
	    pack_brick(g, b, points, code, g->data + g->data_bytes);
	code->start |= (uint32_t)g->data_bytes;
	g->data_bytes += n;
}

drape_status grid_stage_brick(offset_grid *g, size_t b, const float *points)
{
	size_t n = 0;
	for (unsigned w = 0; w < 8; w++)
		n += grid_popcount64(g->mask[8 * b + w]);
	free(g->staged[b]);
	g->staged[b] = malloc(6 * (n ? n : 1));
	if (!g->staged[b])
		return DRAPE_E_NOMEM;
	pack_brick(g, b, points, g->code + b, g->staged[b]);
	return DRAPE_OK;
}

drape_status grid_pack_join(offset_grid *g, drape_error *err)
{
	const size_t active = set_ranks(g);
	if (active > (GRID_WIDE_START - 1) / 6)
		return too_large(active, err);
	size_t bytes = 0;
	for (size_t b = 0; b < g->brick_count; b++) {
		const unsigned n =
		    g->code[b].rank[7] + grid_popcount64(g->mask[8 * b + 7]);
		bytes += n * (g->code[b].start & GRID_WIDE_START ? 6u : 3u);
	}
	free(g->data);
	g->data = malloc(bytes ? bytes : 1);
	if (!g->data)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory packing the grid");
	size_t at = 0;
	for (size_t b = 0; b < g->brick_count; b++) {
		grid_code *c = g->code + b;
		const unsigned n =
		    c->rank[7] + grid_popcount64(g->mask[8 * b + 7]);
		const size_t len = n * (c->start & GRID_WIDE_START ? 6u : 3u);
		if (len)
			memcpy(g->data + at, g->staged[b], len);
		free(g->staged[b]);
		c->start = (c->start & GRID_WIDE_START) | (uint32_t)at;
		at += len;
	}
	free(g->staged);
	g->staged = NULL;
	g->active_count = active;
	g->data_bytes = at;
	return DRAPE_OK;
}

void grid_pack_end(offset_grid *g)
{
	uint8_t *trimmed = realloc(g->data, g->data_bytes ? g->data_bytes : 1);
	if (trimmed)
		g->data = trimmed;
}
