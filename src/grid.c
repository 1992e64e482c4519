/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "grid.h"

#include "error_internal.h"
#include "hash.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void grid_init(offset_grid *g)
{
	memset(g, 0, sizeof *g);
}

void grid_free(offset_grid *g)
{
	free(g->origin);
	free(g->mask);
	free(g->rank);
	free(g->offset);
	free(g->value);
	free(g->table);
	grid_init(g);
}

drape_status grid_alloc(offset_grid *g, size_t n, drape_error *err)
{
	grid_free(g);
	if (n >= UINT32_MAX / 2)
		return err_fail(err, DRAPE_E_INPUT,
		                "offset grid too large (%zu bricks)", n);
	size_t m = n ? n : 1;
	g->origin = malloc(3 * m * sizeof *g->origin);
	g->mask = calloc(8 * m, sizeof *g->mask);
	g->value = calloc(3 * GRID_BRICK_VOXELS * m, sizeof *g->value);
	if (!g->origin || !g->mask || !g->value) {
		grid_free(g);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for %zu grid bricks", n);
	}
	g->brick_count = n;
	return DRAPE_OK;
}

void grid_drop_empty_bricks(offset_grid *g)
{
	size_t kept = 0;
	for (size_t b = 0; b < g->brick_count; b++) {
		const uint64_t *m = g->mask + 8 * b;
		if (!(m[0] | m[1] | m[2] | m[3] | m[4] | m[5] | m[6] | m[7]))
			continue;
		if (kept != b) {
			memcpy(g->origin + 3 * kept, g->origin + 3 * b,
			       3 * sizeof *g->origin);
			memcpy(g->mask + 8 * kept, m, 8 * sizeof *g->mask);
			memcpy(g->value + 3 * GRID_BRICK_VOXELS * kept,
			       g->value + 3 * GRID_BRICK_VOXELS * b,
			       3 * GRID_BRICK_VOXELS * sizeof *g->value);
		}
		kept++;
	}
	g->brick_count = kept;
}

static size_t slot_of(int32_t i, int32_t j, int32_t k, size_t size)
{
	uint64_t key = (uint64_t)(uint32_t)i * 0x9e3779b97f4a7c15ull ^
	               (uint64_t)(uint32_t)j * 0xc2b2ae3d27d4eb4full ^
	               (uint64_t)(uint32_t)k * 0x165667b19e3779f9ull;
	return (size_t)(hash_mix64(key) & (size - 1));
}

float grid_offset_unit(double max_abs)
{
	/* the smallest power of two that brings max_abs within 16 bits */
	float unit = 1.0f / 32768.0f;
	while (unit < 1.0f && max_abs / unit > 32767.0)
		unit *= 2.0f;
	return unit;
}

static double voxel_centre(const offset_grid *g, size_t b, unsigned v, int a)
{
	const int32_t c =
	    g->origin[3 * b + (size_t)a] + (int32_t)(a == 0   ? v >> 6
	                                             : a == 1 ? v >> 3 & 7
	                                                      : v & 7);
	return (double)c;
}

/* The staging floats to 16-bit offsets of the active voxels alone. */
static drape_status pack_offsets(offset_grid *g, drape_error *err)
{
	const double inv = 1.0 / g->voxel_size;
	size_t m = g->brick_count ? g->brick_count : 1;
	free(g->rank);
	g->rank = malloc(8 * m * sizeof *g->rank);
	if (!g->rank)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory packing the grid");
	size_t active = 0;
	double max_abs = 0;
	for (size_t b = 0; b < g->brick_count; b++)
		for (unsigned w = 0; w < 8; w++) {
			if (active > UINT32_MAX)
				return err_fail(err, DRAPE_E_INPUT,
				                "offset grid too large (%zu "
				                "active voxels)",
				                active);
			g->rank[8 * b + w] = (uint32_t)active;
			uint64_t word = g->mask[8 * b + w];
			active += grid_popcount64(word);
			for (; word; word &= word - 1) {
				unsigned v =
				    64 * w + (unsigned)__builtin_ctzll(word);
				const float *p =
				    g->value + 3 * (GRID_BRICK_VOXELS * b + v);
				for (int a = 0; a < 3; a++) {
					double d =
					    fabs(p[a] * inv -
					         voxel_centre(g, b, v, a));
					max_abs = d > max_abs ? d : max_abs;
				}
			}
		}
	if (!(max_abs < 32767.0))
		return err_fail(err, DRAPE_E_INPUT,
		                "a closest point %.3g voxels from its voxel",
		                max_abs);
	free(g->offset);
	g->offset = malloc(3 * (active ? active : 1) * sizeof *g->offset);
	if (!g->offset)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory packing the grid");
	g->offset_unit = grid_offset_unit(max_abs);
	const double per_unit = 1.0 / g->offset_unit;
	int16_t *q = g->offset;
	for (size_t b = 0; b < g->brick_count; b++)
		for (unsigned w = 0; w < 8; w++)
			for (uint64_t word = g->mask[8 * b + w]; word;
			     word &= word - 1) {
				unsigned v =
				    64 * w + (unsigned)__builtin_ctzll(word);
				const float *p =
				    g->value + 3 * (GRID_BRICK_VOXELS * b + v);
				for (int a = 0; a < 3; a++)
					*q++ = (int16_t)lrint(
					    (p[a] * inv -
					     voxel_centre(g, b, v, a)) *
					    per_unit);
			}
	g->active_count = active;
	free(g->value);
	g->value = NULL;
	return DRAPE_OK;
}

void grid_voxel_point(const offset_grid *g, size_t b, unsigned v, float out[3])
{
	const int16_t *q = g->offset + 3 * grid_voxel_index(g, b, v);
	for (int a = 0; a < 3; a++)
		out[a] = (float)((voxel_centre(g, b, v, a) +
		                  (double)q[a] * g->offset_unit) *
		                 g->voxel_size);
}

drape_status grid_index(offset_grid *g, drape_error *err)
{
	if (g->value) {
		drape_status st = pack_offsets(g, err);
		if (st)
			return st;
	}
	size_t size = 16;
	while (size < 2 * g->brick_count)
		size *= 2;
	free(g->table);
	g->table = malloc(size * sizeof *g->table);
	if (!g->table)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory indexing the grid");
	memset(g->table, 0xff, size * sizeof *g->table);
	g->table_size = size;
	for (size_t b = 0; b < g->brick_count; b++) {
		const int32_t *o = g->origin + 3 * b;
		if ((o[0] | o[1] | o[2]) & (GRID_BRICK_DIM - 1))
			return err_fail(err, DRAPE_E_INPUT,
			                "grid brick origin (%d, %d, %d) is not "
			                "a multiple of %d",
			                o[0], o[1], o[2], GRID_BRICK_DIM);
		size_t s = slot_of(o[0], o[1], o[2], size);
		while (g->table[s] != UINT32_MAX) {
			const int32_t *q = g->origin + 3 * g->table[s];
			if (q[0] == o[0] && q[1] == o[1] && q[2] == o[2])
				return err_fail(err, DRAPE_E_INPUT,
				                "duplicate grid brick");
			s = (s + 1) & (size - 1);
		}
		g->table[s] = (uint32_t)b;
	}
	return DRAPE_OK;
}

long grid_find_brick(const offset_grid *g, int32_t i, int32_t j, int32_t k)
{
	if (!g->table_size)
		return -1;
	int32_t oi = i & ~(GRID_BRICK_DIM - 1), oj = j & ~(GRID_BRICK_DIM - 1),
	        ok = k & ~(GRID_BRICK_DIM - 1);
	size_t s = slot_of(oi, oj, ok, g->table_size);
	for (;;) {
		uint32_t b = g->table[s];
		if (b == UINT32_MAX)
			return -1;
		const int32_t *q = g->origin + 3 * (size_t)b;
		if (q[0] == oi && q[1] == oj && q[2] == ok)
			return (long)b;
		s = (s + 1) & (g->table_size - 1);
	}
}

size_t grid_active_voxels(const offset_grid *g)
{
	return g->active_count;
}

int grid_closest(const offset_grid *g, const float p[3], float out[3])
{
	const double inv = 1.0 / g->voxel_size;
	double u[3] = {p[0] * inv, p[1] * inv, p[2] * inv};
	int32_t base[3];
	double f[3];
	for (int a = 0; a < 3; a++) {
		double fl = floor(u[a]);
		if (!(fl > -2e9 && fl < 2e9))
			return 0;
		base[a] = (int32_t)fl;
		f[a] = u[a] - fl;
	}
	/* Fast path, by far the most common inside the band: the eight
	 * corners lie in one brick and are all active.  Then the offsets'
	 * interpolation plus p is just the interpolation of the points. */
	if ((base[0] & 7) != 7 && (base[1] & 7) != 7 && (base[2] & 7) != 7) {
		long brick = grid_find_brick(g, base[0], base[1], base[2]);
		if (brick < 0)
			return 0;
		unsigned o = (unsigned)((base[0] & 7) << 6 |
		                        (base[1] & 7) << 3 | (base[2] & 7));
		const uint64_t *mask = g->mask + 8 * (size_t)brick;
		static const unsigned corner[8] = {0, 1, 8, 9, 64, 65, 72, 73};
		int all = 1;
		for (int c = 0; c < 8; c++)
			all &= grid_voxel_active(mask, o + corner[c]);
		if (all) {
			const int16_t *q[8];
			for (int c = 0; c < 8; c++)
				q[c] = g->offset +
				       3 * grid_voxel_index(g, (size_t)brick,
				                            o + corner[c]);
			const float unit = g->offset_unit;
			const float fx = (float)f[0], fy = (float)f[1],
			            fz = (float)f[2];
			float spread = 0;
			for (int a = 0; a < 3; a++) {
				float d[8];
				/* corner c = (dx, dy, dz) at offset 64dx + 8dy
				 * + dz; its closest point, in voxels from the
				 * cell's corner 0, is its own corner plus d */
				for (int c = 0; c < 8; c++)
					d[c] = (float)q[c][a] * unit;
				float lo = 1e30f, hi = -1e30f;
				for (int c = 0; c < 8; c++) {
					float at =
					    (float)(c >> (2 - a) & 1) + d[c];
					lo = at < lo ? at : lo;
					hi = at > hi ? at : hi;
				}
				spread = hi - lo > spread ? hi - lo : spread;
				float c00 = d[0] + fz * (d[1] - d[0]);
				float c01 = d[2] + fz * (d[3] - d[2]);
				float c10 = d[4] + fz * (d[5] - d[4]);
				float c11 = d[6] + fz * (d[7] - d[6]);
				float c0 = c00 + fy * (c01 - c00);
				float c1 = c10 + fy * (c11 - c10);
				out[a] = (float)(p[a] + (c0 + fx * (c1 - c0)) *
				                            g->voxel_size);
			}
			/* corners a voxel apart on one smooth sheet have
			 * closest points about a voxel apart; farther means the
			 * cell sees two sheets (a crease) */
			return spread > GRID_SPREAD_VOXELS ? GRID_CREASE
			                                   : GRID_SMOOTH;
		}
	}
	/* Usually all eight corners share one brick: look it up once. */
	long brick = -1;
	int32_t bi = INT32_MIN, bj = 0, bk = 0;
	double acc[3] = {0, 0, 0}, wsum = 0;
	for (int c = 0; c < 8; c++) {
		int32_t i = base[0] + (c >> 2 & 1), j = base[1] + (c >> 1 & 1),
		        k = base[2] + (c & 1);
		int32_t oi = i & ~(GRID_BRICK_DIM - 1),
		        oj = j & ~(GRID_BRICK_DIM - 1),
		        ok = k & ~(GRID_BRICK_DIM - 1);
		if (oi != bi || oj != bj || ok != bk) {
			brick = grid_find_brick(g, i, j, k);
			bi = oi;
			bj = oj;
			bk = ok;
		}
		if (brick < 0)
			continue;
		unsigned off =
		    (unsigned)((i & 7) << 6 | (j & 7) << 3 | (k & 7));
		const uint64_t *mask = g->mask + 8 * (size_t)brick;
		if (!grid_voxel_active(mask, off))
			continue;
		double w = ((c >> 2 & 1) ? f[0] : 1 - f[0]) *
		           ((c >> 1 & 1) ? f[1] : 1 - f[1]) *
		           ((c & 1) ? f[2] : 1 - f[2]);
		/* Interpolate the offset from the voxel centre to its closest
		 * point, not the point itself: with all eight corners the two
		 * agree, but at the edge of the band, where corners are
		 * missing, the point would be pulled back towards the last
		 * active voxels along the surface. */
		const int16_t *q =
		    g->offset + 3 * grid_voxel_index(g, (size_t)brick, off);
		acc[0] += w * (double)q[0];
		acc[1] += w * (double)q[1];
		acc[2] += w * (double)q[2];
		wsum += w;
	}
	if (!(wsum > 0))
		return 0;
	const double step = g->offset_unit * g->voxel_size;
	for (int a = 0; a < 3; a++)
		out[a] = (float)(p[a] + acc[a] / wsum * step);
	return GRID_CREASE; /* not known to be smooth */
}

int grid_project(const offset_grid *g, const float p[3], float out[3])
{
	int found = grid_closest(g, p, out);
	float again[3];
	if (found == GRID_CREASE && grid_closest(g, out, again))
		memcpy(out, again, sizeof again);
	return found != GRID_OUTSIDE;
}

/*
 * The surface step for a point moving from p to q (paper Eq. 3 relaxed by
 * projection): q onto the surface, blended by weight ws.  A large step can
 * leave the narrow band, where the grid knows no closest point; then the
 * point where the step leaves the band (found by bisection) gives the
 * local tangent plane, and q goes onto that plane, and from there onto the
 * surface.  So points slide along the surface instead of flying off it.
 * Where that plane leads on past the band (along the floor and through the
 * wall, at a crease) the step is retried towards the plane's point, which
 * meets the wall's far side; a point never ends off the band unless, as
 * beyond an open edge, the step runs in the plane of the surface it leaves:
 * then it keeps floating in that plane (paper 4.5).
 */
void grid_surface_step(const offset_grid *g, const float p[3], float q[3],
                       float ws)
{
	float c[3];
	if (grid_project(g, q, c)) {
		q[0] += ws * (c[0] - q[0]);
		q[1] += ws * (c[1] - q[1]);
		q[2] += ws * (c[2] - q[2]);
		return;
	}
	if (!grid_closest(g, p, c))
		return; /* p itself is off the band (floating): move freely */
	float target[3] = {q[0], q[1], q[2]}, m[3];
	for (int round = 0; round < 3; round++) {
		float d[3] = {target[0] - p[0], target[1] - p[1],
		              target[2] - p[2]};
		float in = 0, out = 1;
		for (int k = 0; k < 6; k++) {
			float f = 0.5f * (in + out);
			m[0] = p[0] + f * d[0];
			m[1] = p[1] + f * d[1];
			m[2] = p[2] + f * d[2];
			if (grid_closest(g, m, c))
				in = f;
			else
				out = f;
		}
		m[0] = p[0] + in * d[0];
		m[1] = p[1] + in * d[1];
		m[2] = p[2] + in * d[2];
		grid_closest(g, m, c);
		float n[3] = {m[0] - c[0], m[1] - c[1], m[2] - c[2]};
		float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
		if (!(len > 1e-3f * (float)g->voxel_size))
			return; /* the step runs along the surface: q floats on
			           in its plane, as past an open edge */
		float h =
		    ((target[0] - c[0]) * n[0] + (target[1] - c[1]) * n[1] +
		     (target[2] - c[2]) * n[2]) /
		    (len * len);
		for (int a = 0; a < 3; a++)
			target[a] -= h * n[a];
		/* the plane of the first exit can lead on past the band (along
		 * the floor and through the wall at a crease): then try again
		 * from that plane, whose step meets the next sheet */
		float t[3];
		if (grid_project(g, target, t)) {
			memcpy(target, t, sizeof t);
			break;
		}
		if (round == 2)
			memcpy(target, c,
			       sizeof c); /* the last surface point seen */
	}
	for (int a = 0; a < 3; a++)
		q[a] += ws * (target[a] - q[a]);
}
