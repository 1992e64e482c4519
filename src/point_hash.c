/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "point_hash.h"

#include "error_internal.h"
#include "hash.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Starts small: a greedy selection keeps a fraction of its candidates,
 * and a table sized for them all would be mostly empty and far from the
 * cache. */
#define FIRST_SLOTS 1024

static int table_alloc(point_hash *h, size_t size)
{
	h->slot = malloc(size * sizeof *h->slot);
	if (!h->slot)
		return -1;
	for (size_t s = 0; s < size; s++)
		h->slot[s].head = UINT32_MAX;
	h->size = size;
	h->used = 0;
	return 0;
}

drape_status point_hash_init(point_hash *h, double cell, size_t max_points,
                             const float *x, const float *y, const float *z,
                             drape_error *err)
{
	memset(h, 0, sizeof *h);
	h->inv_cell = 1.0 / cell;
	h->max_points = max_points;
	h->x = x;
	h->y = y;
	h->z = z;
	if (table_alloc(h, FIRST_SLOTS)) {
		point_hash_free(h);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for a point hash");
	}
	return DRAPE_OK;
}

void point_hash_free(point_hash *h)
{
	free(h->slot);
	free(h->entry);
	memset(h, 0, sizeof *h);
}

/* Where a cell's slot search starts. */
static size_t home_slot(const point_hash *h, int64_t i, int64_t j, int64_t k)
{
	uint64_t key = (uint64_t)i * 0x9e3779b97f4a7c15ull ^
	               (uint64_t)j * 0xc2b2ae3d27d4eb4full ^
	               (uint64_t)k * 0x165667b19e3779f9ull;
	return (size_t)hash_mix64(key) & (h->size - 1);
}

/* The cell's slot, from its home s: its own, or the empty one it would
 * take. */
static size_t slot_from(const point_hash *h, size_t s, int64_t i, int64_t j,
                        int64_t k)
{
	while (h->slot[s].head != UINT32_MAX) {
		const point_hash_slot *c = &h->slot[s];
		if (c->i == i && c->j == j && c->k == k)
			break;
		s = (s + 1) & (h->size - 1);
	}
	return s;
}

static size_t find_slot(const point_hash *h, int64_t i, int64_t j, int64_t k)
{
	return slot_from(h, home_slot(h, i, j, k), i, j, k);
}

static int64_t cell_of(double v, double inv)
{
	return (int64_t)floor(v * inv);
}

/* Twice the slots, the cells moved over (their point lists stay). */
static int grow(point_hash *h)
{
	point_hash old = *h;
	if (table_alloc(h, 2 * old.size)) {
		*h = old;
		return -1;
	}
	for (size_t s = 0; s < old.size; s++)
		if (old.slot[s].head != UINT32_MAX) {
			const point_hash_slot *c = &old.slot[s];
			h->slot[find_slot(h, c->i, c->j, c->k)] = *c;
			h->used++;
		}
	free(old.slot);
	return 0;
}

int point_hash_insert(point_hash *h, uint32_t id)
{
	if (2 * (h->used + 1) > h->size && grow(h))
		return -1;
	if (h->count == h->cap) {
		size_t cap = h->cap ? 2 * h->cap : FIRST_SLOTS;
		if (cap > h->max_points)
			cap = h->max_points > h->count ? h->max_points
			                               : h->count + 1;
		point_hash_entry *e = realloc(h->entry, cap * sizeof *e);
		if (!e)
			return -1;
		h->entry = e;
		h->cap = cap;
	}
	int64_t i = cell_of(h->x[id], h->inv_cell),
	        j = cell_of(h->y[id], h->inv_cell),
	        k = cell_of(h->z[id], h->inv_cell);
	point_hash_slot *c = &h->slot[find_slot(h, i, j, k)];
	if (c->head == UINT32_MAX) {
		c->i = i;
		c->j = j;
		c->k = k;
		h->used++;
	}
	h->entry[h->count] =
	    (point_hash_entry){h->x[id], h->y[id], h->z[id], c->head, id};
	c->head = (uint32_t)h->count++;
	return 0;
}

/* The smallest squared distance from p to an inserted point other than
 * `self` in the cells from lo to hi; stops at the first one below
 * `enough`. */
static double nearest2(const point_hash *h, const double p[3], uint32_t self,
                       double enough, const int64_t lo[3], const int64_t hi[3])
{
	/* the cells' slots asked for all at once, their cache misses
	 * overlapping, before the first is read (27: three cells along each
	 * axis, as the queries ask) */
	size_t home[27];
	int n = 0;
	for (int64_t ci = lo[0]; ci <= hi[0]; ci++)
		for (int64_t cj = lo[1]; cj <= hi[1]; cj++)
			for (int64_t ck = lo[2]; ck <= hi[2] && n < 27; ck++) {
				home[n] = home_slot(h, ci, cj, ck);
				__builtin_prefetch(&h->slot[home[n++]]);
			}
	double best = INFINITY;
	n = 0;
	for (int64_t ci = lo[0]; ci <= hi[0]; ci++)
		for (int64_t cj = lo[1]; cj <= hi[1]; cj++)
			for (int64_t ck = lo[2]; ck <= hi[2]; ck++) {
				size_t s =
				    n < 27 ? home[n] : home_slot(h, ci, cj, ck);
				s = slot_from(h, s, ci, cj, ck);
				n++;
				for (uint32_t q = h->slot[s].head;
				     q != UINT32_MAX; q = h->entry[q].next) {
					const point_hash_entry *e =
					    &h->entry[q];
					if (e->id == self)
						continue;
					double dx = e->x - p[0],
					       dy = e->y - p[1],
					       dz = e->z - p[2];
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
	/* a point within r lies in a cell the box p +- r meets: as r is at
	 * most a cell, two of them along each axis (three at a boundary) */
	int64_t lo[3], hi[3];
	for (int a = 0; a < 3; a++) {
		lo[a] = cell_of(p[a] - r, h->inv_cell);
		hi[a] = cell_of(p[a] + r, h->inv_cell);
	}
	return nearest2(h, p, self, r * r, lo, hi) < r * r;
}

double point_hash_nearest2(const point_hash *h, uint32_t id)
{
	double p[3] = {h->x[id], h->y[id], h->z[id]};
	double cell2 = 1.0 / (h->inv_cell * h->inv_cell);
	int64_t lo[3], hi[3];
	for (int a = 0; a < 3; a++) {
		lo[a] = cell_of(p[a], h->inv_cell) - 1;
		hi[a] = lo[a] + 2;
	}
	double best = nearest2(h, p, id, 0, lo, hi);
	return best <= cell2 ? best : INFINITY;
}
