/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "knn.h"

#include "error_internal.h"
#include "hash.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static size_t slot_for(const knn_index *ix, int64_t i, int64_t j, int64_t k)
{
	uint64_t key = (uint64_t)i * 0x9e3779b97f4a7c15ull ^
	               (uint64_t)j * 0xc2b2ae3d27d4eb4full ^
	               (uint64_t)k * 0x165667b19e3779f9ull;
	size_t s = (size_t)hash_mix64(key) & (ix->table_size - 1);
	while (ix->length[s]) {
		const int64_t *c = ix->cell_key + 3 * s;
		if (c[0] == i && c[1] == j && c[2] == k)
			break;
		s = (s + 1) & (ix->table_size - 1);
	}
	return s;
}

void knn_free(knn_index *ix)
{
	free(ix->cell_key);
	free(ix->start);
	free(ix->length);
	free(ix->sorted);
	memset(ix, 0, sizeof *ix);
}

drape_status knn_build(knn_index *ix, const float *x, const float *y,
                       const float *z, const int32_t *object, size_t count,
                       double cell, drape_error *err)
{
	memset(ix, 0, sizeof *ix);
	ix->x = x;
	ix->y = y;
	ix->z = z;
	ix->object = object;
	ix->count = count;
	ix->cell = cell;
	ix->inv_cell = 1.0 / cell;
	size_t size = 16;
	while (size < 2 * count)
		size *= 2;
	ix->table_size = size;
	ix->cell_key = malloc(3 * size * sizeof *ix->cell_key);
	ix->start = calloc(size, sizeof *ix->start);
	ix->length = calloc(size, sizeof *ix->length);
	ix->sorted = malloc((count ? count : 1) * sizeof *ix->sorted);
	uint32_t *slot_of = malloc((count ? count : 1) * sizeof *slot_of);
	if (!ix->cell_key || !ix->start || !ix->length || !ix->sorted ||
	    !slot_of) {
		free(slot_of);
		knn_free(ix);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory (kNN)");
	}
	/* count per cell, then place ids in id order (a stable bucket sort) */
	for (size_t p = 0; p < count; p++) {
		int64_t i = (int64_t)floor(x[p] * ix->inv_cell),
		        j = (int64_t)floor(y[p] * ix->inv_cell),
		        k = (int64_t)floor(z[p] * ix->inv_cell);
		size_t s = slot_for(ix, i, j, k);
		if (!ix->length[s]) {
			ix->cell_key[3 * s] = i;
			ix->cell_key[3 * s + 1] = j;
			ix->cell_key[3 * s + 2] = k;
		}
		ix->length[s]++;
		slot_of[p] = (uint32_t)s;
	}
	uint32_t at = 0;
	for (size_t s = 0; s < size; s++) {
		ix->start[s] = at;
		at += ix->length[s];
	}
	uint32_t *fill = calloc(size, sizeof *fill);
	if (!fill) {
		free(slot_of);
		knn_free(ix);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory (kNN)");
	}
	for (size_t p = 0; p < count; p++) {
		size_t s = slot_of[p];
		ix->sorted[ix->start[s] + fill[s]++] = (uint32_t)p;
	}
	free(fill);
	free(slot_of);
	return DRAPE_OK;
}

/* Keeps the k best (dist2, id) pairs sorted, by insertion. */
static void keep_best(uint32_t *ids, double *d2, size_t *n, size_t k,
                      uint32_t id, double d)
{
	if (*n == k && (d > d2[k - 1] || (d == d2[k - 1] && id > ids[k - 1])))
		return;
	size_t i = *n < k ? (*n)++ : k - 1;
	while (i > 0 &&
	       (d2[i - 1] > d || (d2[i - 1] == d && ids[i - 1] > id))) {
		ids[i] = ids[i - 1];
		d2[i] = d2[i - 1];
		i--;
	}
	ids[i] = id;
	d2[i] = d;
}

size_t knn_query(const knn_index *ix, const double p[3], size_t k,
                 uint32_t self, int32_t object, uint32_t *ids, double *dist2)
{
	if (k == 0 || ix->count == 0)
		return 0;
	double local[64];
	double *d2 = dist2 ? dist2 : (k <= 64 ? local : NULL);
	if (!d2)
		return 0;
	int64_t ci = (int64_t)floor(p[0] * ix->inv_cell),
	        cj = (int64_t)floor(p[1] * ix->inv_cell),
	        ck = (int64_t)floor(p[2] * ix->inv_cell);
	size_t n = 0;
	int filter = object >= 0 && ix->object;
	/* Visit shells of cells at Chebyshev distance r; stop once the k-th
	 * distance is within the guaranteed radius r * cell. */
	for (int64_t r = 0;; r++) {
		for (int64_t di = -r; di <= r; di++)
			for (int64_t dj = -r; dj <= r; dj++)
				for (int64_t dk = -r; dk <= r; dk++) {
					if (llabs(di) != r && llabs(dj) != r &&
					    llabs(dk) != r)
						continue;
					size_t s = slot_for(ix, ci + di,
					                    cj + dj, ck + dk);
					for (uint32_t q = 0; q < ix->length[s];
					     q++) {
						uint32_t id =
						    ix->sorted[ix->start[s] +
						               q];
						if (id == self ||
						    (filter &&
						     ix->object[id] != object))
							continue;
						double dx = ix->x[id] - p[0],
						       dy = ix->y[id] - p[1],
						       dz = ix->z[id] - p[2];
						keep_best(ids, d2, &n, k, id,
						          dx * dx + dy * dy +
						              dz * dz);
					}
				}
		double reach = (double)r * ix->cell;
		if (n == k && d2[k - 1] <= reach * reach)
			break;
		if (r > 64) {
			/* sparse (or a filtered object far away): a full scan
			 */
			n = 0;
			for (size_t id = 0; id < ix->count; id++) {
				if (id == self ||
				    (filter && ix->object[id] != object))
					continue;
				double dx = ix->x[id] - p[0],
				       dy = ix->y[id] - p[1],
				       dz = ix->z[id] - p[2];
				keep_best(ids, d2, &n, k, (uint32_t)id,
				          dx * dx + dy * dy + dz * dz);
			}
			break;
		}
	}
	return n;
}
