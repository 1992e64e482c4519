/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The inverse map over a frame's visible surfaces, at one query per block
 * of BxB pixels.  Each pixel takes its block's (or a neighbouring
 * block's) displacement x - y and rotation, from whichever of the nine
 * blocks around it has its sample nearest in space and facing the same
 * way: on a smooth sheet the map's displacement is smooth at the scale of
 * sigma (several voxels, many pixels), so four pixels share one query; at
 * an object's outline, or where a box stands on the floor, the sample
 * comes from the pixel's own surface.  A pixel with no such sample within
 * `far` is queried on its own.
 */
#ifndef DRAPE_PREVIEW_SCREEN_MAP_H
#define DRAPE_PREVIEW_SCREEN_MAP_H

#include "drape.h"

#include <stddef.h>

typedef struct screen_map {
	int w, h, block;         /* pixels; the last block size */
	int32_t *sample;         /* per block: its sampled pixel, or -1 */
	float *yx, *yy, *yz;     /* the samples' y ... */
	float *n;                /* ... normal (3 each) ... */
	float *xx, *xy, *xz, *q; /* ... and their x and rotation */
	size_t exact;            /* pixels queried on their own, last time */
} screen_map;

int screen_map_init(screen_map *s, int w, int h);
void screen_map_free(screen_map *s);

/* pos, nrm: 4 floats per pixel (pos.w = 1 on a baked surface, else 0 or
 * 2).  Writes x (3 per pixel) and q (4 per pixel, x y z w); the identity
 * where map is NULL or a pixel is off the baked surfaces. */
void screen_map_eval(screen_map *s, const drape_map *map, const float *pos, const float *nrm,
                     int block, float far, float *x, float *q);

#endif
