/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The inverse map over a frame, a query per block of pixels half a sigma
 * across (screen_map.h). */
#include "screen_map.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

int screen_map_init(screen_map *s, int w, int h)
{
	memset(s, 0, sizeof *s);
	s->w = w;
	s->h = h;
	/* room for blocks of one pixel */
	size_t n = (size_t)w * (size_t)h;
	s->sample = malloc(n * sizeof *s->sample);
	s->yx = malloc(6 * n * sizeof *s->yx);
	s->q = malloc(4 * n * sizeof *s->q);
	s->n = malloc(3 * n * sizeof *s->n);
	if (!s->sample || !s->yx || !s->q || !s->n) {
		screen_map_free(s);
		return -1;
	}
	s->yy = s->yx + n;
	s->yz = s->yx + 2 * n;
	s->xx = s->yx + 3 * n;
	s->xy = s->yx + 4 * n;
	s->xz = s->yx + 5 * n;
	return 0;
}

void screen_map_free(screen_map *s)
{
	free(s->sample);
	free(s->yx);
	free(s->q);
	free(s->n);
	memset(s, 0, sizeof *s);
}

static void identity(const float *y, float *x, float *q)
{
	memcpy(x, y, 3 * sizeof *x);
	q[0] = q[1] = q[2] = 0;
	q[3] = 1;
}

/* Samples facing more than about 25 degrees apart lie on different
 * surfaces (the mesh is flat-shaded). */
#define SAME_FACING 0.9f

/* Squared distance from y to sample k, or infinity when there is no
 * sample (k < 0) or it faces another way (another sheet). */
static float sample_distance2(const screen_map *s, int32_t k, const float *y, const float *ny)
{
	if (k < 0)
		return INFINITY;
	const float *nk = s->n + 3 * (size_t)k;
	if (fabsf(nk[0] * ny[0] + nk[1] * ny[1] + nk[2] * ny[2]) < SAME_FACING)
		return INFINITY;
	float ex = s->yx[k] - y[0], ey = s->yy[k] - y[1], ez = s->yz[k] - y[2];
	return ex * ex + ey * ey + ez * ez;
}

void screen_map_eval(screen_map *s, const drape_map *map, const float *pos, const float *nrm,
                     int block, float far, float *x, float *q)
{
	const int w = s->w, h = s->h, B = block < 1 ? 1 : block;
	const int bw = (w + B - 1) / B, bh = (h + B - 1) / B;
	s->block = B;
	if (!map) {
		for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
			identity(pos + 4 * i, x + 3 * i, q + 4 * i);
		s->exact = 0;
		return;
	}
	/* each block's sample: its first pixel on a surface */
	size_t count = 0;
	for (int by = 0; by < bh; by++)
		for (int bx = 0; bx < bw; bx++) {
			int32_t pick = -1;
			/* from the block's middle outwards, so that a sample
			 * stands for its block well */
			for (int k = 0; k < B * B && pick < 0; k++) {
				int px = B * bx + (B / 2 + (k % B)) % B,
				    py = B * by + (B / 2 + (k / B)) % B;
				size_t i = (size_t)py * (size_t)w + (size_t)px;
				if (px < w && py < h && pos[4 * i + 3] == 1)
					pick = (int32_t)i;
			}
			size_t b = (size_t)by * (size_t)bw + (size_t)bx;
			s->sample[b] = pick;
			if (pick >= 0) {
				s->yx[count] = pos[4 * (size_t)pick];
				s->yy[count] = pos[4 * (size_t)pick + 1];
				s->yz[count] = pos[4 * (size_t)pick + 2];
				memcpy(s->n + 3 * count, nrm + 4 * (size_t)pick, 3 * sizeof *s->n);
				/* the block now names its slot in the batch */
				s->sample[b] = (int32_t)count++;
			}
		}
	drape_map_eval_batch(map, count, s->yx, s->yy, s->yz, s->xx, s->xy, s->xz, s->q, 0);
	const float far2 = far * far, near2 = far2 / 16;
	size_t exact = 0;
#pragma omp parallel for schedule(static) reduction(+ : exact)
	for (int py = 0; py < h; py++)
		for (int px = 0; px < w; px++) {
			size_t i = (size_t)py * (size_t)w + (size_t)px;
			const float *y = pos + 4 * i, *ny = nrm + 4 * i;
			if (y[3] != 1) {
				identity(y, x + 3 * i, q + 4 * i);
				continue;
			}
			int bx = px / B, by = py / B;
			/* most pixels: their own block's sample, on the same
			 * sheet a voxel or less away, will do; else the nearest
			 * of the nine around */
			int32_t best = s->sample[(size_t)by * (size_t)bw + (size_t)bx];
			if (!(sample_distance2(s, best, y, ny) <= near2)) {
				float best2 = far2;
				best = -1;
				for (int dy = -1; dy <= 1; dy++)
					for (int dx = -1; dx <= 1; dx++) {
						int cx = bx + dx, cy = by + dy;
						if (cx < 0 || cy < 0 || cx >= bw || cy >= bh)
							continue;
						int32_t k =
						    s->sample[(size_t)cy * (size_t)bw + (size_t)cx];
						float d2 = sample_distance2(s, k, y, ny);
						if (d2 <= best2) {
							best2 = d2;
							best = k;
						}
					}
			}
			if (best < 0) {
				drape_map_eval(map, y, x + 3 * i, q + 4 * i);
				exact++;
				continue;
			}
			x[3 * i] = y[0] + (s->xx[best] - s->yx[best]);
			x[3 * i + 1] = y[1] + (s->xy[best] - s->yy[best]);
			x[3 * i + 2] = y[2] + (s->xz[best] - s->yz[best]);
			memcpy(q + 4 * i, s->q + 4 * (size_t)best, 4 * sizeof *q);
		}
	s->exact = exact;
}
