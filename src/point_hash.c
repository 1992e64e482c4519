/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "point_hash.h"

#include "error_internal.h"
#include "hash.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

drape_status point_hash_init(point_hash *h, double cell, size_t max_points,
                             const float *x, const float *y, const float *z,
                             drape_error *err)
{
	memset(h, 0, sizeof *h);
	size_t size = 16;
	while (size < 2 * max_points)
		size *= 2;
	h->inv_cell = 1.0 / cell;
	h->size = size;
	h->cell_i = malloc(3 * size * sizeof *h->cell_i);
	h->head = malloc(size * sizeof *h->head);
	h->next = malloc((max_points ? max_points : 1) * sizeof *h->next);
	h->x = x;
	h->y = y;
	h->z = z;
	if (!h->cell_i || !h->head || !h->next) {
		point_hash_free(h);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for a point hash");
	}
	memset(h->head, 0xff, size * sizeof *h->head);
	return DRAPE_OK;
}

void point_hash_free(point_hash *h)
{
	free(h->cell_i);
	free(h->head);
	free(h->next);
	memset(h, 0, sizeof *h);
}

static size_t find_slot(const point_hash *h, int64_t i, int64_t j, int64_t k)
{
	uint64_t key = (uint64_t)i * 0x9e3779b97f4a7c15ull ^
	               (uint64_t)j * 0xc2b2ae3d27d4eb4full ^
	               (uint64_t)k * 0x165667b19e3779f9ull;
	size_t s = (size_t)hash_mix64(key) & (h->size - 1);
	while (h->head[s] != UINT32_MAX) {
		const int64_t *c = h->cell_i + 3 * s;
		if (c[0] == i && c[1] == j && c[2] == k)
			break;
		s = (s + 1) & (h->size - 1);
	}
	return s;
}

static int64_t cell_of(double v, double inv)
{
	return (int64_t)floor(v * inv);
}

void point_hash_insert(point_hash *h, uint32_t id)
{
	int64_t i = cell_of(h->x[id], h->inv_cell),
	        j = cell_of(h->y[id], h->inv_cell),
	        k = cell_of(h->z[id], h->inv_cell);
	size_t s = find_slot(h, i, j, k);
	if (h->head[s] == UINT32_MAX) {
		h->cell_i[3 * s] = i;
		h->cell_i[3 * s + 1] = j;
		h->cell_i[3 * s + 2] = k;
	}
	h->next[id] = h->head[s];
	h->head[s] = id;
}

/* The smallest squared distance from p to an inserted point other than
 * `self` in the 27 cells around p; stops at the first one below `enough`. */
static double nearest2(const point_hash *h, const double p[3], uint32_t self,
                       double enough)
{
	int64_t ci = cell_of(p[0], h->inv_cell),
	        cj = cell_of(p[1], h->inv_cell),
	        ck = cell_of(p[2], h->inv_cell);
	double best = INFINITY;
	for (int64_t di = -1; di <= 1; di++)
		for (int64_t dj = -1; dj <= 1; dj++)
			for (int64_t dk = -1; dk <= 1; dk++) {
				size_t s =
				    find_slot(h, ci + di, cj + dj, ck + dk);
				for (uint32_t q = h->head[s]; q != UINT32_MAX;
				     q = h->next[q]) {
					if (q == self)
						continue;
					double dx = h->x[q] - p[0],
					       dy = h->y[q] - p[1],
					       dz = h->z[q] - p[2];
					double d2 = dx * dx + dy * dy + dz * dz;
					if (d2 < best)
						best = d2;
					if (best < enough)
						return best;
				}
			}
	return best;
}

int point_hash_any_within(const point_hash *h, const double p[3], double r,
                          uint32_t self)
{
	return nearest2(h, p, self, r * r) < r * r;
}

double point_hash_nearest2(const point_hash *h, uint32_t id)
{
	double p[3] = {h->x[id], h->y[id], h->z[id]};
	double cell2 = 1.0 / (h->inv_cell * h->inv_cell);
	double best = nearest2(h, p, id, 0);
	return best <= cell2 ? best : INFINITY;
}
