/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A scan's samples sorted by the brick (8 x 8 x 8 voxels) they lie in, for
 * the grid: which bricks have samples, which lie in the band round them,
 * and each sample's voxel, worked out once.
 */
#ifndef DRAPE_SCAN_BRICKS_H
#define DRAPE_SCAN_BRICKS_H

#include "scan.h"

#include <stddef.h>
#include <stdint.h>

typedef struct scan_bricks {
	int64_t base[3]; /* brick coordinates of key 0 */
	size_t count;    /* bricks holding samples */
	uint64_t *key;   /* sorted */
	size_t *first;   /* count + 1: their samples in `sample` */
	uint32_t *sample;
	/* 3 per entry of `sample`: its voxel, less 8 base (within 2^24) */
	int32_t *voxel;
} scan_bricks;

/* The samples by brick, with room for `reach` bricks round each. */
drape_status scan_bricks_sort(const struct drape_scan *sc, int reach,
                              scan_bricks *bk, drape_error *err);
/* The bricks within reach of a brick with samples, in key order. */
drape_status scan_bricks_in_band(const scan_bricks *bk, int reach,
                                 uint64_t **out, size_t *count,
                                 drape_error *err);
/* A brick's key (its coordinates less base), and back. */
uint64_t scan_bricks_key(const scan_bricks *bk, int64_t bx, int64_t by,
                         int64_t bz);
void scan_bricks_coords(const scan_bricks *bk, uint64_t key, int64_t b[3]);
/* The index of the brick with that key among those with samples, or -1. */
long scan_bricks_find(const scan_bricks *bk, uint64_t key);
void scan_bricks_free(scan_bricks *bk);

#endif
