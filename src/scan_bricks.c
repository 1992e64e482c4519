/* SPDX-License-Identifier: GPL-3.0-or-later */
/* A scan's samples by brick (scan_bricks.h). */
#include "scan_bricks.h"

#include "error_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int64_t floor_div8(int64_t v)
{
	return v >= 0 ? v / 8 : -((-v + 7) / 8);
}

/* 64-bit keys in order. */

static int radix_order64(const uint64_t *key, size_t n, uint32_t *order)
{
	uint32_t *tmp = malloc((n ? n : 1) * sizeof *tmp);
	if (!tmp)
		return -1;
	for (size_t i = 0; i < n; i++)
		order[i] = (uint32_t)i;
	for (int shift = 0; shift < 64; shift += 8) {
		size_t count[257] = {0};
		for (size_t i = 0; i < n; i++)
			count[(key[order[i]] >> shift & 0xff) + 1]++;
		if (count[1] == n)
			continue; /* this byte is 0 everywhere */
		for (int b = 0; b < 256; b++)
			count[b + 1] += count[b];
		for (size_t i = 0; i < n; i++)
			tmp[count[key[order[i]] >> shift & 0xff]++] = order[i];
		memcpy(order, tmp, n * sizeof *order);
	}
	free(tmp);
	return 0;
}

/* 21 bits of each coordinate, less base */
#define KEY_BITS 21
#define KEY_MASK ((1u << KEY_BITS) - 1)

uint64_t scan_bricks_key(const scan_bricks *bk, int64_t bx, int64_t by,
                         int64_t bz)
{
	return (uint64_t)(bx - bk->base[0]) << (2 * KEY_BITS) |
	       (uint64_t)(by - bk->base[1]) << KEY_BITS |
	       (uint64_t)(bz - bk->base[2]);
}

void scan_bricks_coords(const scan_bricks *bk, uint64_t key, int64_t b[3])
{
	b[0] = (int64_t)(key >> (2 * KEY_BITS)) + bk->base[0];
	b[1] = (int64_t)(key >> KEY_BITS & KEY_MASK) + bk->base[1];
	b[2] = (int64_t)(key & KEY_MASK) + bk->base[2];
}

static void voxel_of(double v, double x, double y, double z, int64_t c[3])
{
	c[0] = (int64_t)llround(x / v);
	c[1] = (int64_t)llround(y / v);
	c[2] = (int64_t)llround(z / v);
}

long scan_bricks_find(const scan_bricks *bk, uint64_t key)
{
	size_t lo = 0, hi = bk->count;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (bk->key[mid] < key)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < bk->count && bk->key[lo] == key ? (long)lo : -1;
}

void scan_bricks_free(scan_bricks *bk)
{
	free(bk->key);
	free(bk->first);
	free(bk->sample);
	free(bk->voxel);
	memset(bk, 0, sizeof *bk);
}

drape_status scan_bricks_sort(const struct drape_scan *sc, int reach,
                              scan_bricks *bk, drape_error *err)
{
	const double v = sc->voxel;
	int64_t c[3];
	for (int a = 0; a < 3; a++)
		bk->base[a] = INT64_MAX;
	for (size_t i = 0; i < sc->grid.count; i++) {
		voxel_of(v, sc->grid.x[i], sc->grid.y[i], sc->grid.z[i], c);
		for (int a = 0; a < 3; a++)
			if (floor_div8(c[a]) - reach < bk->base[a])
				bk->base[a] = floor_div8(c[a]) - reach;
	}
	size_t n = sc->grid.count;
	uint64_t *keys = calloc(n ? n : 1, sizeof *keys);
	uint32_t *order = malloc((n ? n : 1) * sizeof *order);
	bk->sample = order;
	if (!keys || !order) {
		free(keys);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	for (size_t i = 0; i < n; i++) {
		voxel_of(v, sc->grid.x[i], sc->grid.y[i], sc->grid.z[i], c);
		int64_t b[3] = {floor_div8(c[0]), floor_div8(c[1]),
		                floor_div8(c[2])};
		for (int a = 0; a < 3; a++)
			if (b[a] - bk->base[a] + reach >= (int64_t)KEY_MASK) {
				free(keys);
				return err_fail(
				    err, DRAPE_E_INPUT,
				    "the scene is too large for its "
				    "voxel: lower --resolution");
			}
		keys[i] = scan_bricks_key(bk, b[0], b[1], b[2]);
	}
	if (radix_order64(keys, n, order)) {
		free(keys);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t runs = 0;
	for (size_t i = 0; i < n; i++)
		runs += i == 0 || keys[order[i]] != keys[order[i - 1]];
	bk->key = malloc((runs ? runs : 1) * sizeof *bk->key);
	bk->first = malloc((runs + 1) * sizeof *bk->first);
	if (!bk->key || !bk->first) {
		free(keys);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t r = 0;
	for (size_t i = 0; i < n; i++)
		if (i == 0 || keys[order[i]] != keys[order[i - 1]]) {
			bk->key[r] = keys[order[i]];
			bk->first[r++] = i;
		}
	bk->first[r] = n;
	bk->count = runs;
	free(keys);
	/* worked out once here, not again by each brick that gathers it */
	bk->voxel = malloc((n ? 3 * n : 1) * sizeof *bk->voxel);
	if (!bk->voxel)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	for (size_t i = 0; i < n; i++) {
		uint32_t id = order[i];
		voxel_of(v, sc->grid.x[id], sc->grid.y[id], sc->grid.z[id], c);
		for (int a = 0; a < 3; a++)
			bk->voxel[3 * i + a] =
			    (int32_t)(c[a] - 8 * bk->base[a]);
	}
	return DRAPE_OK;
}

drape_status scan_bricks_in_band(const scan_bricks *bk, int reach,
                                 uint64_t **out, size_t *count,
                                 drape_error *err)
{
	size_t side = (size_t)(2 * reach + 1);
	size_t n = bk->count * side * side * side;
	uint64_t *keys = malloc((n ? n : 1) * sizeof *keys);
	uint32_t *order = malloc((n ? n : 1) * sizeof *order);
	if (!keys || !order || n >= UINT32_MAX) {
		free(keys);
		free(order);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t k = 0;
	for (size_t i = 0; i < bk->count; i++) {
		int64_t bx = (int64_t)(bk->key[i] >> (2 * KEY_BITS)),
		        by = (int64_t)(bk->key[i] >> KEY_BITS & KEY_MASK),
		        bz = (int64_t)(bk->key[i] & KEY_MASK);
		for (int dx = -reach; dx <= reach; dx++)
			for (int dy = -reach; dy <= reach; dy++)
				for (int dz = -reach; dz <= reach; dz++)
					keys[k++] = (uint64_t)(bx + dx)
					                << (2 * KEY_BITS) |
					            (uint64_t)(by + dy)
					                << KEY_BITS |
					            (uint64_t)(bz + dz);
	}
	if (radix_order64(keys, n, order)) {
		free(keys);
		free(order);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t u = 0;
	for (size_t i = 0; i < n; i++)
		if (i == 0 || keys[order[i]] != keys[order[i - 1]])
			order[u++] = order[i];
	uint64_t *unique = malloc((u ? u : 1) * sizeof *unique);
	if (!unique) {
		free(keys);
		free(order);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	for (size_t i = 0; i < u; i++)
		unique[i] = keys[order[i]];
	free(keys);
	free(order);
	*out = unique;
	*count = u;
	return DRAPE_OK;
}
