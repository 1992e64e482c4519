/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The geometry povray-drape applies around a map query: where a remapped
 * shading point is lifted to, and which ray a remapped reflection or
 * refraction sends.  Plain doubles, no POV-Ray types, so that it is
 * tested here rather than through whole renders.
 *
 * The arithmetic is written in the order POV-Ray's Vector3d would do it
 * (these lines were C++ inside POV-Ray before): the same scene renders
 * the same bytes.
 */
#ifndef DRAPE_RAY_TURN_H
#define DRAPE_RAY_TURN_H

/* out = q v q*, q = (x, y, z, w) a unit quaternion.  out may alias v. */
void ray_rotate(const double q[4], const double v[3], double out[3]);

/* x moved `lift` along the direction of n (nothing when n is zero). */
void ray_lift(double x[3], const double n[3], double lift);

/*
 * The ray that x sends instead of the one leaving origin (an edited
 * reflection, ior 0, or refraction: the relative ior; 1 for a plain
 * transmission), for the eye at `from` looking along `incoming`.  q is
 * the map's rotation R^-1 at origin; normal the surface normal there.
 * x's own incident direction is reflected or refracted about the normal
 * turned by q; an eye on the surface itself (no direction to x) keeps
 * incoming, turned; where x refracts nothing (total internal
 * reflection) the ray at origin is kept, turned.  The new origin is x,
 * `voxel` off its surface on the side the ray leaves to.  Returns 0 and
 * leaves origin and direction when the turned normal is zero.
 */
int ray_turn(const double x[3], const double q[4], double ior,
             const double from[3], const double incoming[3],
             const double normal[3], double voxel, double origin[3],
             double direction[3]);

#endif
