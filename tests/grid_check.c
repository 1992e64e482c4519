/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * grid_check BAKE sphere CX CY CZ R [CX CY CZ R]...
 * grid_check BAKE box X0 Y0 Z0 X1 Y1 Z1
 *
 * A bake's offset grid against the exact closest points of one analytic
 * surface (or of several disjoint spheres: the nearest one's): prints "ACTIVE
 * FRACTION WORST", the active voxels, the fraction within 0.1 voxel of the
 * exact closest point and the worst error in voxels.  For the scene-bake tests,
 * where POV-Ray's own shapes were baked.
 */
#include "../src/drape.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

#define MAX_SPHERES 16
static int spheres = 1;

static void sphere_closest(const double *s, const double q[3], double out[3])
{
	double best = INFINITY;
	for (int i = 0; i < spheres; i++, s += 4) {
		double d[3] = {q[0] - s[0], q[1] - s[1], q[2] - s[2]};
		double l = sqrt(dot(d, d));
		if (fabs(l - s[3]) >= best)
			continue;
		best = fabs(l - s[3]);
		for (int k = 0; k < 3; k++)
			out[k] = s[k] + s[3] * d[k] / l;
	}
}

static void box_closest(const double *b, const double q[3], double out[3])
{
	double best = INFINITY;
	for (int f = 0; f < 6; f++) {
		int a = f / 2;
		double p[3];
		for (int k = 0; k < 3; k++)
			p[k] = fmin(fmax(q[k], b[k]), b[k + 3]);
		p[a] = f % 2 ? b[a + 3] : b[a];
		double e[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
		if (dot(e, e) < best) {
			best = dot(e, e);
			memcpy(out, p, sizeof p);
		}
	}
}

int main(int argc, char **argv)
{
	if (argc < 3) {
		fprintf(
		    stderr,
		    "usage: grid_check BAKE sphere CX CY CZ R [CX CY CZ R]... "
		    "| box X0 Y0 Z0 X1 Y1 Z1\n");
		return 1;
	}
	int sphere = strcmp(argv[2], "sphere") == 0;
	if (sphere)
		spheres = (argc - 3) / 4;
	int n = sphere ? 4 * spheres : 6;
	if ((!sphere && strcmp(argv[2], "box")) || argc != 3 + n ||
	    spheres < 1 || spheres > MAX_SPHERES) {
		fprintf(stderr, "grid_check: sphere wants 4 numbers a sphere "
		                "(1 to 16 of them), box 6\n");
		return 1;
	}
	double p[4 * MAX_SPHERES];
	for (int i = 0; i < n; i++)
		p[i] = atof(argv[3 + i]);
	drape_bake *bake = NULL;
	drape_error err;
	if (drape_bake_read(argv[1], &bake, &err)) {
		fprintf(stderr, "grid_check: %s\n", err.message);
		return 2;
	}
	drape_grid_view g;
	drape_bake_grid(bake, &g);
	double v = g.voxel_size, worst = 0;
	size_t active = 0, good = 0;
	for (size_t b = 0; b < g.brick_count; b++)
		for (unsigned o = 0; o < DRAPE_BRICK_VOXELS; o++) {
			if (!(g.mask[8 * b + (o >> 6)] >> (o & 63) & 1))
				continue;
			double q[3] = {
			    (g.origin[3 * b] + (int)(o >> 6)) * v,
			    (g.origin[3 * b + 1] + (int)(o >> 3 & 7)) * v,
			    (g.origin[3 * b + 2] + (int)(o & 7)) * v};
			double c[3];
			drape_grid_voxel_closest(&g, b, o, c);
			double exact[3];
			if (sphere)
				sphere_closest(p, q, exact);
			else
				box_closest(p, q, exact);
			double e[3] = {c[0] - exact[0], c[1] - exact[1],
			               c[2] - exact[2]};
			double error = sqrt(dot(e, e)) / v;
			/* where two closest points tie (a box's diagonals),
			 * either is right: the same distance, on the surface */
			double dq[3] = {c[0] - q[0], c[1] - q[1], c[2] - q[2]},
			       de[3] = {exact[0] - q[0], exact[1] - q[1],
			                exact[2] - q[2]};
			double tie =
			    fabs(sqrt(dot(dq, dq)) - sqrt(dot(de, de))) / v;
			double cd[3] = {c[0], c[1], c[2]}, on[3];
			if (sphere)
				sphere_closest(p, cd, on);
			else
				box_closest(p, cd, on);
			double off[3] = {on[0] - c[0], on[1] - c[1],
			                 on[2] - c[2]};
			if (tie < 0.02 && sqrt(dot(off, off)) / v < 0.02)
				error = fmin(error, tie);
			worst = isnan(error) || error > worst ? error : worst;
			active++;
			good += error <= 0.1;
		}
	printf("%zu %.6f %.4f\n", active,
	       active ? (double)good / (double)active : 0.0, worst);
	drape_bake_free(bake);
	return 0;
}
