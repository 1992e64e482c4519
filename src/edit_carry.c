/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A block's positions carried by a motion: the handles of an edit that
 * follows a moving object (`follow Car`) are written where they are at an
 * animation's reference frame, and each frame carries them by that
 * object's motion before the solve.  Every position moves: the drags'
 * sources and targets, the pins, the region's centre and the sketches'
 * control points (so the sketch is sampled from the carried curves).
 */
#include "edit_internal.h"

static void carry(const double m[12], double v[3])
{
	double x = v[0], y = v[1], z = v[2];
	for (int i = 0; i < 3; i++)
		v[i] = m[4 * i] * x + m[4 * i + 1] * y + m[4 * i + 2] * z +
		       m[4 * i + 3];
}

void drape_edit_carry(drape_edit *e, const double m[12])
{
	for (size_t i = 0; i < e->constraint_count; i++) {
		carry(m, e->constraints[i].from);
		carry(m, e->constraints[i].to);
	}
	for (size_t i = 0; i < e->sketch_count; i++) {
		/* the edit owns its sketches' arrays */
		double *from = (double *)e->sketches[i].from;
		double *to = (double *)e->sketches[i].to;
		for (size_t k = 0; k < e->sketches[i].from_count; k++)
			carry(m, from + 3 * k);
		for (size_t k = 0; k < e->sketches[i].to_count; k++)
			carry(m, to + 3 * k);
	}
	if (e->region.present)
		carry(m, e->region.center);
}
