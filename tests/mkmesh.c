/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * mkmesh - writes the generated test geometry, so no third-party mesh needs
 * committing.  usage: mkmesh SHAPE N OUT.{obj,off,ply,stl}
 *   plane    unit square at z = 0, N x N quads
 *   corner   floor z = 0 and wall x = 0 (an L), N x N quads each
 *   sphere   unit sphere at the origin, N rings
 *   box      closed unit cube, N x N quads per face
 *   quad     one open quad (two triangles), N ignored
 */
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double *V;
static int *F, nv, nf, capv, capf;

static int vert(double x, double y, double z)
{
	if (nv == capv) {
		capv = capv ? 2 * capv : 1024;
		V = realloc(V, 3 * sizeof *V * (size_t)capv);
	}
	V[3 * nv] = x;
	V[3 * nv + 1] = y;
	V[3 * nv + 2] = z;
	return nv++;
}

static void tri(int a, int b, int c)
{
	if (nf == capf) {
		capf = capf ? 2 * capf : 1024;
		F = realloc(F, 3 * sizeof *F * (size_t)capf);
	}
	F[3 * nf] = a;
	F[3 * nf + 1] = b;
	F[3 * nf + 2] = c;
	nf++;
}

/* A grid of n x n quads spanning o + s*u + t*v, s, t in [0, 1]. */
static void patch(const double o[3], const double u[3], const double v[3],
                  int n)
{
	int base = nv;
	for (int j = 0; j <= n; j++)
		for (int i = 0; i <= n; i++) {
			double s = (double)i / n, t = (double)j / n;
			vert(o[0] + s * u[0] + t * v[0],
			     o[1] + s * u[1] + t * v[1],
			     o[2] + s * u[2] + t * v[2]);
		}
	for (int j = 0; j < n; j++)
		for (int i = 0; i < n; i++) {
			int a = base + j * (n + 1) + i, b = a + 1,
			    c = a + n + 1, d = c + 1;
			tri(a, b, d);
			tri(a, d, c);
		}
}

static void sphere(int n)
{
	int rings = n < 3 ? 3 : n, segs = 2 * rings;
	int top = vert(0, 0, 1);
	for (int r = 1; r < rings; r++) {
		double th = M_PI * r / rings;
		for (int s = 0; s < segs; s++) {
			double ph = 2 * M_PI * s / segs;
			vert(sin(th) * cos(ph), sin(th) * sin(ph), cos(th));
		}
	}
	int bottom = vert(0, 0, -1);
	for (int s = 0; s < segs; s++)
		tri(top, 1 + s, 1 + (s + 1) % segs);
	for (int r = 0; r < rings - 2; r++)
		for (int s = 0; s < segs; s++) {
			int a = 1 + r * segs + s,
			    b = 1 + r * segs + (s + 1) % segs;
			int c = a + segs, d = b + segs;
			tri(a, c, d);
			tri(a, d, b);
		}
	int last = 1 + (rings - 2) * segs;
	for (int s = 0; s < segs; s++)
		tri(last + s, bottom, last + (s + 1) % segs);
}

static void write_mesh(FILE *f, const char *ext)
{
	if (strcmp(ext, ".obj") == 0) {
		fprintf(f, "# mkmesh\n");
		for (int i = 0; i < nv; i++)
			fprintf(f, "v %.17g %.17g %.17g\n", V[3 * i],
			        V[3 * i + 1], V[3 * i + 2]);
		for (int i = 0; i < nf; i++)
			fprintf(f, "f %d %d %d\n", F[3 * i] + 1,
			        F[3 * i + 1] + 1, F[3 * i + 2] + 1);
	} else if (strcmp(ext, ".off") == 0) {
		fprintf(f, "OFF\n%d %d 0\n", nv, nf);
		for (int i = 0; i < nv; i++)
			fprintf(f, "%.17g %.17g %.17g\n", V[3 * i],
			        V[3 * i + 1], V[3 * i + 2]);
		for (int i = 0; i < nf; i++)
			fprintf(f, "3 %d %d %d\n", F[3 * i], F[3 * i + 1],
			        F[3 * i + 2]);
	} else if (strcmp(ext, ".ply") == 0) {
		fprintf(f,
		        "ply\nformat ascii 1.0\nelement vertex %d\n"
		        "property double x\nproperty double y\n"
		        "property double z\nelement face %d\n"
		        "property list uchar int vertex_indices\nend_header\n",
		        nv, nf);
		for (int i = 0; i < nv; i++)
			fprintf(f, "%.17g %.17g %.17g\n", V[3 * i],
			        V[3 * i + 1], V[3 * i + 2]);
		for (int i = 0; i < nf; i++)
			fprintf(f, "3 %d %d %d\n", F[3 * i], F[3 * i + 1],
			        F[3 * i + 2]);
	} else { /* .stl, ASCII */
		fprintf(f, "solid mkmesh\n");
		for (int i = 0; i < nf; i++) {
			fprintf(f, " facet normal 0 0 0\n  outer loop\n");
			for (int k = 0; k < 3; k++) {
				const double *p = V + 3 * F[3 * i + k];
				fprintf(f, "   vertex %.9g %.9g %.9g\n", p[0],
				        p[1], p[2]);
			}
			fprintf(f, "  endloop\n endfacet\n");
		}
		fprintf(f, "endsolid mkmesh\n");
	}
}

int main(int argc, char **argv)
{
	if (argc != 4) {
		fprintf(stderr, "usage: mkmesh plane|corner|sphere|box|quad N "
		                "OUT.{obj,off,ply,stl}\n");
		return 1;
	}
	int n = atoi(argv[2]);
	if (n < 1)
		n = 1;
	const char *shape = argv[1];
	if (strcmp(shape, "plane") == 0) {
		double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
		patch(o, u, v, n);
	} else if (strcmp(shape, "corner") == 0) {
		double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
		patch(o, u, v, n);
		double w[3] = {0, 0, 1};
		patch(o, v, w, n);
	} else if (strcmp(shape, "sphere") == 0) {
		sphere(n);
	} else if (strcmp(shape, "box") == 0) {
		static const double faces[6][9] = {
		    {0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 1, 1, 0, 0, 0, 1, 0},
		    {0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 1, 0, 0, 0, 1, 1, 0, 0},
		    {0, 0, 0, 0, 0, 1, 0, 1, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1}};
		for (int k = 0; k < 6; k++)
			patch(faces[k], faces[k] + 3, faces[k] + 6, n);
	} else if (strcmp(shape, "quad") == 0) {
		double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
		patch(o, u, v, 1);
	} else {
		fprintf(stderr, "mkmesh: unknown shape '%s'\n", shape);
		return 1;
	}
	const char *ext = strrchr(argv[3], '.');
	FILE *f = fopen(argv[3], "w");
	if (!f || !ext) {
		perror(argv[3]);
		return 1;
	}
	write_mesh(f, ext);
	return fclose(f) ? 1 : 0;
}
