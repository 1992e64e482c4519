/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "scan_thin.h"

#include <math.h>
#include <stdlib.h>

/* faces at most 25 degrees off the ray's axis: a sphere's rim, met at a
 * graze, is not a wall */
#define FACING 0.9f

static int by_t(const void *a, const void *b)
{
	const thin_hit *x = a, *y = b;
	return (x->t > y->t) - (x->t < y->t);
}

void thin_walls_of_ray(thin_hit *hits, size_t n, double within, thin_walls *w)
{
	for (size_t k = 0; k < n; k++)
		w->area += hits[k].area;
	if (n < 2)
		return;
	qsort(hits, n, sizeof *hits, by_t);
	size_t counted = n; /* the hit the last wall counted (a slab's face
	                       may end one wall and begin the next) */
	for (size_t k = 0; k + 1 < n; k++) {
		const thin_hit *a = &hits[k], *b = &hits[k + 1];
		double gap = b->t - a->t;
		/* turned opposite ways: into a solid and out (a wall), or
		 * out and into it again (a slit); a ray along an edge may
		 * meet both faces at once */
		if (!(gap < within) || !(gap > 1e-6 * within) ||
		    !(fabsf(a->axial) > FACING) ||
		    !(fabsf(b->axial) > FACING) || !(a->axial * b->axial < 0))
			continue;
		double area = (counted == k ? 0 : a->area) + b->area;
		w->thin_area += area;
		w->gap_area += gap * area;
		counted = k + 1;
	}
}
