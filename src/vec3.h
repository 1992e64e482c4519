/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Small double-precision 3-vector helpers, shared by the files that need
 * them. */
#ifndef DRAPE_VEC3_H
#define DRAPE_VEC3_H

#include <math.h>

static inline double vec3_dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void vec3_cross(const double a[3], const double b[3],
                              double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Scales v to unit length; 0 (v unchanged) when it is too short. */
static inline int vec3_normalize(double v[3])
{
	double l = sqrt(vec3_dot(v, v));
	if (!(l > 1e-300))
		return 0;
	v[0] /= l;
	v[1] /= l;
	v[2] /= l;
	return 1;
}

#endif
