/* SPDX-License-Identifier: GPL-3.0-or-later */
/* A uniform hash grid over points, for "is any point within r?" queries
 * while points are being added (Poisson-disk selection, spacing checks). */
#ifndef DRAPE_POINT_HASH_H
#define DRAPE_POINT_HASH_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>

typedef struct point_hash_slot {
	int64_t i, j, k; /* the cell */
	uint32_t head;   /* its first point, UINT32_MAX: an empty slot */
} point_hash_slot;

/* An inserted point, with its position: a query reads the points of a
 * cell from here, one cache line each, not from the caller's arrays. */
typedef struct point_hash_entry {
	float x, y, z;
	uint32_t next; /* the next entry of its cell, UINT32_MAX: none */
	uint32_t id;
} point_hash_entry;

typedef struct point_hash {
	double inv_cell;
	size_t size, used; /* slots (a power of two), and cells in them */
	point_hash_slot *slot;
	size_t count, cap, max_points;
	point_hash_entry *entry; /* in insertion order */
	const float *x, *y, *z;  /* positions, indexed by point id */
} point_hash;

/* Room for max_points points of ids < max_points; cells of size `cell`. */
drape_status point_hash_init(point_hash *h, double cell, size_t max_points,
                             const float *x, const float *y, const float *z,
                             drape_error *err);
void point_hash_free(point_hash *h);
/* -1: out of memory (the table could not grow), the point not added. */
int point_hash_insert(point_hash *h, uint32_t id);
/* Is a point other than `self` strictly closer than r (r <= cell) to p? */
int point_hash_any_within(const point_hash *h, const double p[3], double r,
                          uint32_t self);
/* Squared distance from point id to its nearest inserted neighbour within
 * one cell size; INFINITY if none. */
double point_hash_nearest2(const point_hash *h, uint32_t id);

#endif
