/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Fidelity of the solver on generated scenes with analytic answers. */
#include "harness.h"
#include "mesh_fixture.h"
#include "solve_fixture.h"

#include "drape.h"

#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

TEST(plane_drag_is_a_rigid_translation)
{
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s = solve_scene(
	    "plane", 4, 128, 8000,
	    "drape { texture drag <0.5, 0.5, 0>, <0.6, 0.52, 0> }", &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	double worst = 0;
	for (size_t i = 0; i < p.count; i++) {
		double dx = p.x[i] - p.rest_x[i] - 0.1,
		       dy = p.y[i] - p.rest_y[i] - 0.02,
		       dz = p.z[i] - p.rest_z[i];
		double d = sqrt(dx * dx + dy * dy + dz * dz);
		worst = worse(worst, d);
	}
	printf("# worst deviation from the translation: %.3g\n", worst);
	CHECK(worst <= 1e-4 * sqrt(2.0));
	CHECK(r.foldovers == 0);
	drape_solution_free(s);
	drape_bake_free(b);
}

static double dist_to_segment(const float *p, const double a[3],
                              const double b[3])
{
	double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
	double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
	double t = (ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2]) /
	           (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]);
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	double d[3] = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
	return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

TEST(sphere_drag_is_a_rigid_rotation)
{
	double th = 20 * M_PI / 180;
	char text[256];
	snprintf(text, sizeof text,
	         "drape { texture drag <1, 0, 0>, <%.17g, %.17g, 0> }", cos(th),
	         sin(th));
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s =
	    solve_scene("sphere", 48, 128, 6000, text, &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	double worst = 0;
	for (size_t i = 0; i < p.count; i++) {
		double x = cos(th) * p.rest_x[i] - sin(th) * p.rest_y[i];
		double y = sin(th) * p.rest_x[i] + cos(th) * p.rest_y[i];
		double dx = p.x[i] - x, dy = p.y[i] - y,
		       dz = p.z[i] - p.rest_z[i];
		double d = sqrt(dx * dx + dy * dy + dz * dz);
		worst = worse(worst, d);
	}
	printf("# worst deviation from the rotation: %.3g (radius 1)\n", worst);
	CHECK(worst <= 0.01);
	CHECK(r.foldovers == 0);
	drape_solution_free(s);
	drape_bake_free(b);
}

/* The L of floor (z = 0) and wall (x = 0) unfolds into a plane: u runs
 * along the floor and on down the wall, so surface distances are plane
 * distances in (u, y). */
static double unfolded_u(float x, float z)
{
	return x >= z ? x : -z;
}

TEST(drag_over_the_edge_slides_onto_the_wall)
{
	/* no pin and no region: the whole cloth slides by the drag's surface
	 * length, 0.3 along the floor plus 0.1 up the wall */
	const double slide = 0.4;
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s = solve_scene(
	    "corner", 8, 128, 12000,
	    "drape { shadow drag <0.3, 0.5, 0>, <0, 0.5, 0.1> }", &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	/* the points that stay over the mesh (the rest slid past the top
	 * of the wall, where they float in its plane by design) */
	size_t n = 0, climbed = 0, on_floor = 0;
	double surf = 0, slip = 0;
	double *u = malloc(2 * p.count * sizeof *u);
	double *ru = u + p.count;
	for (size_t i = 0; i < p.count; i++) {
		u[i] = unfolded_u(p.x[i], p.z[i]);
		ru[i] = unfolded_u(p.rest_x[i], p.rest_z[i]);
		if (p.level[i] < 0 || u[i] < -0.95 || p.y[i] < 0.05 ||
		    p.y[i] > 0.95)
			continue;
		n++;
		double d = fmin(fabs(p.x[i]), fabs(p.z[i])) / sum.voxel_size;
		surf = worse(surf, d);
		double e = hypot(u[i] - (ru[i] - slide), p.y[i] - p.rest_y[i]);
		slip = worse(slip, e);
		if (ru[i] >= 0 && ru[i] < slide) {
			on_floor++;
			climbed += u[i] < 0;
		}
	}
	/* surface strain over neighbour pairs closer than 2 r_M at rest */
	double lim = 2 * sum.rM, ssum = 0, smax = 0;
	size_t pairs = 0, over = 0;
	for (size_t i = 0; i < p.count; i++) {
		if (p.level[i] != sum.levels - 1 || u[i] < -0.95)
			continue;
		for (size_t j = i + 1; j < p.count; j++) {
			if (p.level[j] < 0 || u[j] < -0.95)
				continue;
			double d0 =
			    hypot(ru[i] - ru[j], p.rest_y[i] - p.rest_y[j]);
			if (d0 > lim || !(d0 > 0))
				continue;
			double d1 = hypot(u[i] - u[j], p.y[i] - p.y[j]);
			double e = fabs(d1 / d0 - 1);
			ssum += e;
			smax = worse(smax, e);
			over += e > 0.05;
			pairs++;
		}
	}
	free(u);
	printf("# %zu of %zu floor points in the slid strip climbed the wall\n",
	       climbed, on_floor);
	printf("# over the mesh: %zu points, surface distance max %.3g "
	       "voxels, slip from the rigid slide max %.3g (r_M %.3g)\n",
	       n, surf, slip, sum.rM);
	printf("# surface strain over %zu pairs: mean %.3g max %.3g, %zu "
	       "pairs over 5 %%\n",
	       pairs, ssum / (double)(pairs ? pairs : 1), smax, over);
	CHECK(on_floor > 100 && climbed == on_floor);
	CHECK(surf <= 0.5);
	CHECK(pairs > 1000 && over == 0);
	CHECK(r.foldovers == 0);
	drape_solution_free(s);
	drape_bake_free(b);
}

TEST(outside_the_region_nothing_moves)
{
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s =
	    solve_scene("plane", 4, 96, 4000,
	                "drape { texture drag <0.5, 0.5, 0>, <0.55, 0.5, "
	                "0> region { <0.5, 0.5, 0>, 0.3 } }",
	                &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	size_t outside = 0, moved = 0;
	for (size_t i = 0; i < p.count; i++) {
		if (p.level[i] < 0)
			continue;
		double dx = p.rest_x[i] - 0.5, dy = p.rest_y[i] - 0.5;
		if (sqrt(dx * dx + dy * dy) < 0.3)
			continue;
		outside++;
		if (memcmp(&p.x[i], &p.rest_x[i], 4) ||
		    memcmp(&p.y[i], &p.rest_y[i], 4) ||
		    memcmp(&p.z[i], &p.rest_z[i], 4) || p.q[4 * i + 3] != 1)
			moved++;
	}
	CHECK(outside > 1000 && moved == 0);
	CHECK(r.constraint_error_max <= 1e-3 * sqrt(2.0));
	drape_solution_free(s);
	drape_bake_free(b);
}

TEST(opposite_drags_make_a_rotation_field)
{
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s =
	    solve_scene("plane", 4, 96, 5000,
	                "drape { texture drag <0.4, 0.5, 0>, <0.4, "
	                "0.45, 0> drag <0.6, 0.5, 0>, <0.6, 0.55, 0> }",
	                &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	/* the rotation about z of the points near the centre */
	double want = atan2(0.1, 0.2), sum = 0;
	size_t n = 0;
	for (size_t i = 0; i < p.count; i++) {
		double dx = p.rest_x[i] - 0.5, dy = p.rest_y[i] - 0.5;
		if (p.level[i] < 0 || sqrt(dx * dx + dy * dy) > 0.05)
			continue;
		const float *q = p.q + 4 * i;
		sum += 2 * atan2(q[2], q[3]);
		n++;
	}
	double got = n ? sum / (double)n : 0;
	printf("# rotation at the centre %.2f degrees, constraints say %.2f\n",
	       got * 180 / M_PI, want * 180 / M_PI);
	CHECK(n > 3);
	CHECK(fabs(got - want) < 3 * M_PI / 180);
	drape_solution_free(s);
	drape_bake_free(b);
}

TEST(sketch_carries_the_source_curve_onto_the_target)
{
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s = solve_scene(
	    "plane", 4, 96, 5000,
	    "drape { texture sketch { from <0.3, 0.4, 0>, <0.5, 0.4, 0>, "
	    "<0.7, 0.4, 0> to <0.3, 0.5, 0>, <0.5, 0.5, 0>, <0.7, 0.5, 0> "
	    "samples 16 } region { <0.5, 0.45, 0>, 0.4 } }",
	    &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	double a[3] = {0.3, 0.4, 0}, bb[3] = {0.7, 0.4, 0};
	double ta[3] = {0.3, 0.5, 0}, tb[3] = {0.7, 0.5, 0};
	double worst = 0, rM = p.r_M;
	size_t n = 0;
	for (size_t i = 0; i < p.count; i++) {
		float rest[3] = {p.rest_x[i], p.rest_y[i], p.rest_z[i]};
		float got[3] = {p.x[i], p.y[i], p.z[i]};
		if (p.level[i] < 0 ||
		    dist_to_segment(rest, a, bb) > 0.25 * rM ||
		    rest[0] < 0.32 || rest[0] > 0.68)
			continue;
		double d = dist_to_segment(got, ta, tb);
		worst = worse(worst, d);
		n++;
	}
	printf("# %zu points on the source curve, worst distance to the "
	       "target %.3g r_M\n",
	       n, worst / rM);
	CHECK(n > 5 && worst <= 0.5 * rM);
	drape_solution_free(s);
	drape_bake_free(b);
}

TEST(same_solution_for_one_and_two_threads)
{
	drape_bake *b = bake_of("corner", 4, 64, 3000);
	CHECK(b != NULL);
	if (!b)
		return;
	const char *t = "drape { shadow drag <0.4, 0.5, 0>, <0, 0.5, 0.2> pin "
	                "<0.9, 0.9, 0> }";
	drape_solve_report r;
	drape_error e;
	drape_solution *s1 = solve(b, t, &r, 1, &e),
	               *s2 = solve(b, t, &r, 2, &e);
	CHECK(solutions_equal(s1, s2));
	drape_solution_free(s1);
	drape_solution_free(s2);
	drape_bake_free(b);
}

/* A solution written and read again is the solve's, bit for bit (a kept
 * solution must map as the solve did): positions, rest positions,
 * rotations, levels, and the map it builds.  A drag of length 0 too, whose
 * points stand exactly where they rest: a position off by a rounding there
 * would be a point that moved. */
TEST(a_solution_file_gives_the_solve_back_bit_for_bit)
{
	drape_bake *b = bake_of("corner", 4, 64, 3000);
	CHECK(b != NULL);
	if (!b)
		return;
	const char *texts[2] = {
	    "drape { shadow drag <0.4, 0.5, 0>, <0, 0.5, 0.2> }",
	    "drape { shadow drag <0.4, 0.5, 0>, <0.4, 0.5, 0> }"};
	for (int k = 0; k < 2; k++) {
		drape_solve_report r;
		drape_error e;
		drape_solution *s = solve(b, texts[k], &r, 1, &e);
		char path[400];
		snprintf(path, sizeof path, "%s/kept%d.vdb", fixture_dir, k);
		drape_solution **back = NULL;
		size_t count = 0;
		CHECK(s &&
		      drape_solutions_write((const drape_solution *const *)&s,
		                            1, path, &e) == DRAPE_OK);
		CHECK(drape_solutions_read(path, &back, &count, &e) ==
		      DRAPE_OK);
		CHECK(count == 1);
		if (!s || count != 1) {
			drape_solution_free(s);
			continue;
		}
		drape_solution_points a, c;
		drape_solution_get_points(s, &a);
		drape_solution_get_points(back[0], &c);
		CHECK(solutions_equal(s, back[0]));
		CHECK(memcmp(a.rest_x, c.rest_x, 4 * a.count) == 0 &&
		      memcmp(a.rest_y, c.rest_y, 4 * a.count) == 0 &&
		      memcmp(a.rest_z, c.rest_z, 4 * a.count) == 0 &&
		      memcmp(a.level, c.level, 4 * a.count) == 0);
		CHECK(a.components == c.components && a.r_M == c.r_M);
		drape_map *m1 = NULL, *m2 = NULL;
		drape_map_options mo;
		drape_map_options_init(&mo);
		CHECK(drape_map_new(b, s, &mo, &m1, &e) == DRAPE_OK);
		CHECK(drape_map_new(b, back[0], &mo, &m2, &e) == DRAPE_OK);
		CHECK(m1 && m2 &&
		      drape_map_moved_points(m1) == drape_map_moved_points(m2));
		if (m1 && m2)
			printf("# drag %d: %zu moved points, read back: %zu\n",
			       k, drape_map_moved_points(m1),
			       drape_map_moved_points(m2));
		drape_map_free(m1);
		drape_map_free(m2);
		drape_solution_free(back[0]);
		free(back);
		drape_solution_free(s);
	}
	drape_bake_free(b);
}

int main(void)
{
	RUN(plane_drag_is_a_rigid_translation);
	RUN(sphere_drag_is_a_rigid_rotation);
	RUN_TODO(drag_over_the_edge_slides_onto_the_wall,
	         "the far cloth lags the slide by up to 12 r_M: 24 % of "
	         "neighbour pairs strained over 5 % (bar: none), 4 % of the "
	         "climbing strip stays on the floor (issue 4)");
	RUN(outside_the_region_nothing_moves);
	RUN(opposite_drags_make_a_rotation_field);
	RUN(sketch_carries_the_source_curve_onto_the_target);
	RUN(same_solution_for_one_and_two_threads);
	RUN(a_solution_file_gives_the_solve_back_bit_for_bit);
	fixture_cleanup();
	return harness_done();
}
