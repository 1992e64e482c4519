/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Walls thinner than the bake can tell apart.  A ray along an axis that
 * meets a face turned to it, then within two voxels a face turned away
 * from it, has crossed a wall (a floor box, a table top) whose two sides
 * fall within one voxel's reach: the grid's closest points there jump
 * from one side to the other, and an edit mixes them.  The scan measures
 * how much of each object lies on such walls, so the bake can say so.
 */
#ifndef DRAPE_SCAN_THIN_H
#define DRAPE_SCAN_THIN_H

#include <stddef.h>

/* One hit of a ray along an axis: where, its normal's component along
 * the ray (unit normal), and the area it was kept for (0: not a sample). */
typedef struct thin_hit {
	double t;
	float axial;
	float area;
} thin_hit;

/* An object's thin walls: its sampled area, the part of it on walls
 * thinner than two voxels, and that part's gaps (each weighted by its
 * area: over thin_area, the typical thickness; a few coincident faces of
 * a CSG do not make it 0). */
typedef struct thin_walls {
	double area, thin_area, gap_area;
} thin_walls;

/* Sorts one ray's hits along it and adds to w what they show.  within:
 * two voxels. */
void thin_walls_of_ray(thin_hit *hits, size_t n, double within, thin_walls *w);

#endif
