/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Lifts and turned rays around a map query (see ray_turn.h). */
#include "ray_turn.h"

#include <math.h>

/* POV-Ray's EPSILON: an eye closer than this to x has no direction */
#define EYE_ON_SURFACE 1.0e-10

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double length(const double a[3])
{
	return sqrt(dot(a, a));
}

static void cross(const double a[3], const double b[3], double out[3])
{
	double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
	               a[0] * b[1] - a[1] * b[0]};
	out[0] = c[0];
	out[1] = c[1];
	out[2] = c[2];
}

/* a / |a|, as Vector3d::normalize (a zero vector stays zero). */
static void normalize(double a[3])
{
	double l = length(a);
	if (l != 0)
		for (int k = 0; k < 3; k++)
			a[k] /= l;
}

void ray_rotate(const double q[4], const double v[3], double out[3])
{
	double t[3], c[3];
	cross(q, v, t);
	for (int k = 0; k < 3; k++)
		t[k] *= 2.0;
	cross(q, t, c);
	for (int k = 0; k < 3; k++)
		out[k] = v[k] + t[k] * q[3] + c[k];
}

void ray_lift(double x[3], const double n[3], double lift)
{
	double len = length(n);
	if (len > 0.0)
		for (int k = 0; k < 3; k++)
			x[k] += n[k] * (lift / len);
}

/* Heckbert's refraction of b about n, as POV-Ray's TraceRefractionRay
 * does it, with the normal facing the eye; 0 on total internal
 * reflection. */
static int refract(const double b[3], const double n[3], double ior,
                   double d[3])
{
	double facing[3];
	int towards = dot(b, n) <= 0.0;
	for (int k = 0; k < 3; k++)
		facing[k] = towards ? n[k] : -n[k];
	double c = -dot(b, facing);
	double t = 1.0 + ior * ior * (c * c - 1.0);
	if (t < 0.0)
		return 0;
	double s = ior * c - sqrt(t);
	for (int k = 0; k < 3; k++)
		d[k] = b[k] * ior + facing[k] * s;
	normalize(d);
	return 1;
}

int ray_turn(const double x[3], const double q[4], double ior,
             const double from[3], const double incoming[3],
             const double normal[3], double voxel, double origin[3],
             double direction[3])
{
	double n[3], b[3], d[3];
	ray_rotate(q, normal, n);
	for (int k = 0; k < 3; k++)
		b[k] = x[k] - from[k];
	if (length(n) == 0.0)
		return 0;
	if (length(b) < EYE_ON_SURFACE)
		ray_rotate(q, incoming, b);
	normalize(n);
	normalize(b);
	if (ior == 0.0) {
		double twice = 2.0 * dot(b, n);
		for (int k = 0; k < 3; k++)
			d[k] = b[k] - n[k] * twice;
	} else if (ior == 1.0) {
		for (int k = 0; k < 3; k++)
			d[k] = b[k];
	} else if (!refract(b, n, ior, d)) {
		ray_rotate(q, direction, d);
		normalize(d);
	}
	double side = dot(d, n) >= 0.0 ? voxel : -voxel;
	for (int k = 0; k < 3; k++) {
		origin[k] = x[k] + n[k] * side;
		direction[k] = d[k];
	}
	return 1;
}
