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
	free(g->code);
	free(g->data);
	for (size_t b = 0; g->staged && b < g->brick_count; b++)
		free(g->staged[b]);
	free(g->staged);
	free(g->table);
	grid_init(g);
}

drape_status grid_alloc(offset_grid *g, size_t n, int staging, drape_error *err)
{
	grid_free(g);
	if (n >= UINT32_MAX / 2)
		return err_fail(err, DRAPE_E_INPUT,
		                "offset grid too large (%zu bricks)", n);
	size_t m = n ? n : 1;
	g->origin = malloc(3 * m * sizeof *g->origin);
	g->mask = calloc(8 * m, sizeof *g->mask);
	if (staging) {
		g->code = calloc(m, sizeof *g->code);
		g->staged = calloc(m, sizeof *g->staged);
	}
	if (!g->origin || !g->mask || (staging && (!g->code || !g->staged))) {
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
		if (!(m[0] | m[1] | m[2] | m[3] | m[4] | m[5] | m[6] | m[7])) {
			if (g->staged) {
				free(g->staged[b]);
				g->staged[b] = NULL;
			}
			continue;
		}
		if (kept != b) {
			memcpy(g->origin + 3 * kept, g->origin + 3 * b,
			       3 * sizeof *g->origin);
			memcpy(g->mask + 8 * kept, m, 8 * sizeof *g->mask);
			if (g->code)
				g->code[kept] = g->code[b];
			if (g->staged) {
				g->staged[kept] = g->staged[b];
				g->staged[b] = NULL;
			}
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

void grid_voxel_point(const offset_grid *g, size_t b, unsigned v, float out[3])
{
	float d[3];
	grid_voxel_offset(g, b, v, d);
	const int32_t *o = g->origin + 3 * b;
	const int32_t c[3] = {o[0] + (int32_t)(v >> 6),
	                      o[1] + (int32_t)(v >> 3 & 7),
	                      o[2] + (int32_t)(v & 7)};
	for (int a = 0; a < 3; a++)
		out[a] = (float)(((double)c[a] + (double)d[a]) * g->voxel_size);
}

drape_status grid_index(offset_grid *g, drape_error *err)
{
	if (g->staged) {
		drape_status st = grid_pack_join(g, err);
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
		while (g->table[s].brick != UINT32_MAX) {
			const int32_t *q = g->table[s].origin;
			if (q[0] == o[0] && q[1] == o[1] && q[2] == o[2])
				return err_fail(err, DRAPE_E_INPUT,
				                "duplicate grid brick");
			s = (s + 1) & (size - 1);
		}
		memcpy(g->table[s].origin, o, sizeof g->table[s].origin);
		g->table[s].brick = (uint32_t)b;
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
		const grid_slot *t = g->table + s;
		if (t->brick == UINT32_MAX)
			return -1;
		if (t->origin[0] == oi && t->origin[1] == oj &&
		    t->origin[2] == ok)
			return (long)t->brick;
		s = (s + 1) & (g->table_size - 1);
	}
}

size_t grid_active_voxels(const offset_grid *g)
{
	return g->active_count;
}

/* The ranks' bit counts take one instruction where the machine has it (the
 * same answer either way): the baseline x86-64 target has none.  Not under
 * the sanitizers, whose run-time is not up when an ifunc resolver runs. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) &&         \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("popcnt", "default")))
#endif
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
		/* the cell's corners: bits b, b + 1, b + 8, b + 9 of mask
		 * words x and x + 1 */
		const unsigned x = (unsigned)(base[0] & 7),
		               b = (unsigned)((base[1] & 7) << 3 |
		                              (base[2] & 7));
		const uint64_t *mask = g->mask + 8 * (size_t)brick;
		const uint64_t w0 = mask[x] >> b, w1 = mask[x + 1] >> b;
		const uint64_t corners = UINT64_C(0x303);
		if ((w0 & corners) == corners && (w1 & corners) == corners) {
			const grid_code *code = g->code + brick;
			const uint64_t below = (UINT64_C(1) << b) - 1;
			/* ranks of the corners (dx, dy, 0); (dx, dy, 1) follow
			 */
			unsigned r[4];
			r[0] = code->rank[x] + grid_popcount64(mask[x] & below);
			r[2] = code->rank[x + 1] +
			       grid_popcount64(mask[x + 1] & below);
			r[1] = r[0] + grid_popcount64(w0 & 0xff);
			r[3] = r[2] + grid_popcount64(w1 & 0xff);
			/* the corners' residuals, in steps */
			float q[3][8];
			if (code->start & GRID_WIDE_START) {
				const uint8_t *at =
				    g->data + (code->start & ~GRID_WIDE_START);
				for (int c = 0; c < 8; c++) {
					int16_t v[3];
					memcpy(v,
					       at + 6 * (r[c >> 1] + (c & 1)),
					       sizeof v);
					for (int a = 0; a < 3; a++)
						q[a][c] = (float)v[a];
				}
			} else {
				const int8_t *at =
				    (const int8_t *)(g->data + code->start);
				for (int c = 0; c < 8; c++) {
					const int8_t *v =
					    at + 3 * (r[c >> 1] + (c & 1));
					for (int a = 0; a < 3; a++)
						q[a][c] = (float)v[a];
				}
			}
			const float fx = (float)f[0], fy = (float)f[1],
			            fz = (float)f[2], unit = code->unit;
			const float x0 = (float)x, y0 = (float)(base[1] & 7),
			            z0 = (float)(base[2] & 7);
			float spread = 0;
			for (int a = 0; a < 3; a++) {
				const float *m = code->model + 4 * a;
				const float *v = q[a];
				/* corner c = (dx, dy, dz)'s closest point, in
				 * voxels from the cell's corner 0: its own
				 * corner plus the fit there (affine: steps s
				 * from corner 0's) plus its residual */
				const float s0 = m[0] + (a == 0),
				            s1 = m[1] + (a == 1),
				            s2 = m[2] + (a == 2);
				const float f0 = grid_fit(code, a, x0, y0, z0);
				const float e0 = f0, e2 = f0 + s1, e4 = f0 + s0,
				            e6 = e4 + s1;
				const float at[8] = {
				    e0 + unit * v[0], e0 + s2 + unit * v[1],
				    e2 + unit * v[2], e2 + s2 + unit * v[3],
				    e4 + unit * v[4], e4 + s2 + unit * v[5],
				    e6 + unit * v[6], e6 + s2 + unit * v[7]};
				float lo = at[0], hi = at[0];
				for (int c = 1; c < 8; c++) {
					lo = at[c] < lo ? at[c] : lo;
					hi = at[c] > hi ? at[c] : hi;
				}
				spread = hi - lo > spread ? hi - lo : spread;
				/* the fit is affine, so its blend is the fit at
				 * p; the residuals blend trilinearly */
				float c00 = v[0] + fz * (v[1] - v[0]);
				float c01 = v[2] + fz * (v[3] - v[2]);
				float c10 = v[4] + fz * (v[5] - v[4]);
				float c11 = v[6] + fz * (v[7] - v[6]);
				float c0 = c00 + fy * (c01 - c00);
				float c1 = c10 + fy * (c11 - c10);
				float d = f0 + fx * m[0] + fy * m[1] +
				          fz * m[2] +
				          unit * (c0 + fx * (c1 - c0));
				out[a] = (float)(p[a] + d * g->voxel_size);
			}
			/* corners a voxel apart on one smooth sheet have
			 * closest points about a voxel apart; farther means the
			 * cell sees two sheets (a crease) */
			return spread > GRID_SPREAD_VOXELS ? GRID_CREASE
			                                   : GRID_SMOOTH;
		}
	}
	/* The corners lie in at most two bricks along each axis where the cell
	 * crosses a brick's seam: look each up once. */
	const int seam = ((base[0] & 7) == 7) << 2 | ((base[1] & 7) == 7) << 1 |
	                 ((base[2] & 7) == 7);
	long bricks[8] = {-2, -2, -2, -2, -2, -2, -2, -2};
	double acc[3] = {0, 0, 0}, wsum = 0;
	for (int c = 0; c < 8; c++) {
		int32_t i = base[0] + (c >> 2 & 1), j = base[1] + (c >> 1 & 1),
		        k = base[2] + (c & 1);
		long *brick_of = bricks + (c & seam);
		if (*brick_of == -2)
			*brick_of = grid_find_brick(g, i, j, k);
		const long brick = *brick_of;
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
		float d[3];
		grid_voxel_offset(g, (size_t)brick, off, d);
		acc[0] += w * (double)d[0];
		acc[1] += w * (double)d[1];
		acc[2] += w * (double)d[2];
		wsum += w;
	}
	if (!(wsum > 0))
		return 0;
	for (int a = 0; a < 3; a++)
		out[a] = (float)(p[a] + acc[a] / wsum * g->voxel_size);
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
