/* SPDX-License-Identifier: GPL-3.0-or-later */
/* k nearest neighbours among a fixed set of points (a cell-sorted index). */
#ifndef DRAPE_KNN_H
#define DRAPE_KNN_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct knn_index {
	const float *x, *y, *z;
	const int32_t *object; /* may be NULL: no object filter */
	size_t count;          /* the points are ids 0 .. count-1 */
	double cell, inv_cell;
	size_t table_size;
	int64_t *cell_key; /* 3 per slot */
	uint32_t *start;   /* per slot: first position in `sorted` */
	uint32_t *length;  /* per slot: 0 = empty */
	uint32_t *sorted;  /* ids grouped by cell */
} knn_index;

drape_status knn_build(knn_index *ix, const float *x, const float *y,
                       const float *z, const int32_t *object, size_t count,
                       double cell, drape_error *err);
void knn_free(knn_index *ix);

/*
 * The k nearest indexed points to p (excluding id `self`, UINT32_MAX for
 * none), of object `object` when it is >= 0 and the index has objects.
 * Writes ids nearest first, ties broken by id; returns how many were found
 * (fewer than k only when the set has fewer).  dist2 may be NULL.
 */
size_t knn_query(const knn_index *ix, const double p[3], size_t k,
                 uint32_t self, int32_t object, uint32_t *ids, double *dist2);

#ifdef __cplusplus
}
#endif

#endif
