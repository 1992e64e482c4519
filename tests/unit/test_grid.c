/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The offset grid: exact closest points, the open-boundary rule, sampling. */
#include "harness.h"
#include "mesh_fixture.h"

#include "bake_internal.h"
#include "hash.h"
#include "mesh.h"

#include <string.h>

typedef struct v3 {
	double x, y, z;
} v3;
static v3 sub(v3 a, v3 b)
{
	return (v3){a.x - b.x, a.y - b.y, a.z - b.z};
}
static v3 add(v3 a, v3 b)
{
	return (v3){a.x + b.x, a.y + b.y, a.z + b.z};
}
static v3 mul(v3 a, double s)
{
	return (v3){a.x * s, a.y * s, a.z * s};
}
static double dot(v3 a, v3 b)
{
	return a.x * b.x + a.y * b.y + a.z * b.z;
}

/* Closest point on triangle abc to p (the Voronoi-region method). */
static v3 closest_on_triangle(v3 p, v3 a, v3 b, v3 c)
{
	v3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
	double d1 = dot(ab, ap), d2 = dot(ac, ap);
	if (d1 <= 0 && d2 <= 0)
		return a;
	v3 bp = sub(p, b);
	double d3 = dot(ab, bp), d4 = dot(ac, bp);
	if (d3 >= 0 && d4 <= d3)
		return b;
	double vc = d1 * d4 - d3 * d2;
	if (vc <= 0 && d1 >= 0 && d3 <= 0)
		return add(a, mul(ab, d1 / (d1 - d3)));
	v3 cp = sub(p, c);
	double d5 = dot(ab, cp), d6 = dot(ac, cp);
	if (d6 >= 0 && d5 <= d6)
		return c;
	double vb = d5 * d2 - d1 * d6;
	if (vb <= 0 && d2 >= 0 && d6 <= 0)
		return add(a, mul(ac, d2 / (d2 - d6)));
	double va = d3 * d6 - d5 * d4;
	if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
		return add(b,
		           mul(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
	double den = 1 / (va + vb + vc);
	return add(a, add(mul(ab, vb * den), mul(ac, vc * den)));
}

static v3 brute_closest(const mesh *m, v3 p)
{
	v3 best = {0, 0, 0};
	double bd = 1e300;
	for (size_t t = 0; t < m->triangle_count; t++) {
		const double *a = m->xyz + 3 * m->tri[3 * t];
		const double *b = m->xyz + 3 * m->tri[3 * t + 1];
		const double *c = m->xyz + 3 * m->tri[3 * t + 2];
		v3 q = closest_on_triangle(p, (v3){a[0], a[1], a[2]},
		                           (v3){b[0], b[1], b[2]},
		                           (v3){c[0], c[1], c[2]});
		double d = dot(sub(q, p), sub(q, p));
		if (d < bd) {
			bd = d;
			best = q;
		}
	}
	return best;
}

static drape_bake *bake_files(const char **paths, size_t n, int resolution)
{
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = resolution;
	o.points = 500;
	drape_bake *b = NULL;
	drape_error e;
	if (drape_bake_meshes(paths, n, &o, NULL, &b, &e)) {
		printf("# bake failed: %s\n", e.message);
		return NULL;
	}
	return b;
}

TEST(stored_points_are_exact_closest_points)
{
	/* closed shapes only, so no open-edge rule applies */
	const char *paths[2] = {fixture("sphere", 12, ".obj"),
	                        fixture("box", 3, ".off")};
	drape_bake *b = bake_files(paths, 2, 48);
	CHECK(b != NULL);
	if (!b)
		return;
	mesh m;
	mesh_init(&m);
	drape_error e;
	CHECK(mesh_read_file(&m, paths[0], 0, NULL, &e) == DRAPE_OK);
	CHECK(mesh_read_file(&m, paths[1], 1, NULL, &e) == DRAPE_OK);
	const offset_grid *g = &b->grid;
	double extent = 2.0, worst = 0;
	size_t tested = 0;
	for (size_t k = 0; k < 3000; k++) {
		size_t brick = (size_t)(hash_mix64(k) % g->brick_count);
		unsigned off = (unsigned)(hash_mix64(k ^ 77) % 512);
		if (!grid_voxel_active(g->mask + 8 * brick, off))
			continue;
		const int32_t *o = g->origin + 3 * brick;
		v3 p = {((double)o[0] + (off >> 6)) * g->voxel_size,
		        ((double)o[1] + (off >> 3 & 7)) * g->voxel_size,
		        ((double)o[2] + (off & 7)) * g->voxel_size};
		/* "a" closest point: where several are equally close (voxels
		 * on a box's diagonal planes) any of them is right, so compare
		 * distances and check that the stored point is on a surface */
		v3 want = brute_closest(&m, p);
		const float *gf = g->value + 3 * (512 * brick + off);
		v3 got = {gf[0], gf[1], gf[2]};
		double d_want = sqrt(dot(sub(want, p), sub(want, p)));
		double d_got = sqrt(dot(sub(got, p), sub(got, p)));
		v3 on = brute_closest(&m, got);
		double off_surface = sqrt(dot(sub(on, got), sub(on, got)));
		double d = fabs(d_got - d_want) + off_surface;
		worst = worse(worst, d);
		tested++;
	}
	printf("# %zu voxels, worst |stored - brute force| = %.3g\n", tested,
	       worst);
	CHECK(tested > 300);
	CHECK(worst <= 1e-5 * extent);
	mesh_free(&m);
	drape_bake_free(b);
}

TEST(band_is_active_only_near_surfaces)
{
	const char *paths[1] = {fixture("sphere", 12, ".obj")};
	drape_bake *b = bake_files(paths, 1, 40);
	CHECK(b != NULL);
	if (!b)
		return;
	const offset_grid *g = &b->grid;
	double vs = g->voxel_size, band = b->band * vs;
	size_t far = 0, active = 0;
	for (size_t brick = 0; brick < g->brick_count; brick++)
		for (unsigned off = 0; off < 512; off++) {
			if (!grid_voxel_active(g->mask + 8 * brick, off))
				continue;
			const int32_t *o = g->origin + 3 * brick;
			double x = ((double)o[0] + (off >> 6)) * vs,
			       y = ((double)o[1] + (off >> 3 & 7)) * vs,
			       z = ((double)o[2] + (off & 7)) * vs;
			/* the tessellated sphere lies within [cos(pi/12), 1] */
			double r = sqrt(x * x + y * y + z * z);
			if (r > 1 + band + vs || r < 0.96 - band - vs)
				far++;
			active++;
		}
	CHECK(active > 1000);
	CHECK(far == 0);
	drape_bake_free(b);
}

TEST(open_edge_extends_the_plane)
{
	const char *paths[1] = {fixture("quad", 1, ".obj")};
	drape_bake *b = bake_files(paths, 1, 32);
	CHECK(b != NULL);
	if (!b)
		return;
	const offset_grid *g = &b->grid;
	size_t outside = 0;
	double worst = 0;
	for (size_t brick = 0; brick < g->brick_count; brick++)
		for (unsigned off = 0; off < 512; off++) {
			if (!grid_voxel_active(g->mask + 8 * brick, off))
				continue;
			const int32_t *o = g->origin + 3 * brick;
			double x = ((double)o[0] + (off >> 6)) * g->voxel_size,
			       y = ((double)o[1] + (off >> 3 & 7)) *
			           g->voxel_size;
			const float *v = g->value + 3 * (512 * brick + off);
			/* every voxel maps to the plane z = 0 straight below
			 * it, also past the quad's open edges */
			double d = fabs(v[0] - x) + fabs(v[1] - y) + fabs(v[2]);
			worst = worse(worst, d);
			if (x < 0 || x > 1 || y < 0 || y > 1)
				outside++;
		}
	CHECK(outside > 100);
	CHECK(worst < 1e-6);
	drape_bake_free(b);
}

TEST(closed_edge_keeps_the_edge_point)
{
	/* on a closed box, a voxel beyond an edge maps onto the edge */
	const char *paths[1] = {fixture("box", 2, ".obj")};
	drape_bake *b = bake_files(paths, 1, 32);
	CHECK(b != NULL);
	if (!b)
		return;
	float p[3] = {1.02f, 0.5f, 1.02f}, q[3];
	CHECK(grid_closest(&b->grid, p, q));
	CHECK_NEAR(q[0], 1.0, 1e-4);
	CHECK_NEAR(q[1], 0.5, 1e-4);
	CHECK_NEAR(q[2], 1.0, 1e-4);
	drape_bake_free(b);
}

TEST(trilinear_lookup_projects_onto_a_plane)
{
	const char *paths[1] = {fixture("plane", 4, ".ply")};
	drape_bake *b = bake_files(paths, 1, 64);
	CHECK(b != NULL);
	if (!b)
		return;
	for (int k = 0; k < 200; k++) {
		float p[3] = {(float)hash_unit(3 * (uint64_t)k),
		              (float)hash_unit(3 * (uint64_t)k + 1),
		              (float)(0.04 *
		                      (hash_unit(3 * (uint64_t)k + 2) - 0.5))},
		      q[3];
		CHECK(drape_bake_closest(b, p, q));
		CHECK_NEAR(q[0], p[0], 1e-6);
		CHECK_NEAR(q[1], p[1], 1e-6);
		CHECK_NEAR(q[2], 0.0, 1e-7);
	}
	float far[3] = {0.5f, 0.5f, 0.5f}, q[3];
	CHECK(!drape_bake_closest(b, far, q));
	drape_bake_free(b);
}

int main(void)
{
	RUN(stored_points_are_exact_closest_points);
	RUN(band_is_active_only_near_surfaces);
	RUN(open_edge_extends_the_plane);
	RUN(closed_edge_keeps_the_edge_point);
	RUN(trilinear_lookup_projects_onto_a_plane);
	fixture_cleanup();
	return harness_done();
}
