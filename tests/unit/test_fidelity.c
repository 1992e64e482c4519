/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The handle holds and the cloth never folds (the fidelity issue): long
 * drags inside a region on a plane, over a floor-to-wall crease and on a
 * sphere, several drags, a drag beside a pin, a sketch.  The map's answer
 * at each target is checked against the source, and the map's Jacobian is
 * measured here on the analytic surface (tangents known exactly), apart
 * from the measure drape solve reports, which is checked too.
 */
#include "harness.h"
#include "mesh_fixture.h"
#include "solve_fixture.h"

#include "drape.h"

#include <string.h>

typedef enum { PLANE, CORNER, SPHERE } shape;

/* Unit normal and tangents of the analytic surface at p. */
static void frame(shape sh, const double p[3], double n[3], double t1[3],
                  double t2[3])
{
	memset(n, 0, 3 * sizeof *n);
	memset(t1, 0, 3 * sizeof *t1);
	memset(t2, 0, 3 * sizeof *t2);
	if (sh == PLANE || (sh == CORNER && fabs(p[2]) <= fabs(p[0]))) {
		n[2] = 1; /* the floor z = 0 */
		t1[0] = 1;
		t2[1] = 1;
	} else if (sh == CORNER) {
		n[0] = 1; /* the wall x = 0 */
		t1[1] = 1;
		t2[2] = 1;
	} else {
		double r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
		double th = acos(p[2] / r), ph = atan2(p[1], p[0]);
		n[0] = p[0] / r;
		n[1] = p[1] / r;
		n[2] = p[2] / r;
		t1[0] = cos(th) * cos(ph);
		t1[1] = cos(th) * sin(ph);
		t1[2] = -sin(th);
		t2[0] = -sin(ph);
		t2[1] = cos(ph);
	}
}

/* p onto the analytic surface. */
static void onto(shape sh, double p[3])
{
	if (sh == SPHERE) {
		double r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
		for (int a = 0; a < 3; a++)
			p[a] /= r;
	}
}

/* Surface samples h apart over the analytic surface, inside the ball
 * (c, R); returns the count written to out (3 per sample). */
static size_t samples(shape sh, const double c[3], double R, double h,
                      double *out, size_t cap)
{
	size_t n = 0;
	if (sh == SPHERE) {
		int rings = (int)(M_PI / h);
		for (int i = 0; i < rings; i++) {
			double th = (i + 0.5) * M_PI / rings;
			int m = (int)(2 * M_PI * sin(th) / h);
			for (int j = 0; j < m && n < cap; j++) {
				double ph = (j + 0.5) * 2 * M_PI / m;
				double p[3] = {sin(th) * cos(ph),
				               sin(th) * sin(ph), cos(th)};
				double d = sqrt(pow(p[0] - c[0], 2) +
				                pow(p[1] - c[1], 2) +
				                pow(p[2] - c[2], 2));
				if (d < R)
					memcpy(out + 3 * n++, p, sizeof p);
			}
		}
		return n;
	}
	int k = (int)(1 / h);
	for (int sheet = 0; sheet < (sh == CORNER ? 2 : 1); sheet++)
		for (int i = 0; i < k; i++)
			for (int j = 0; j < k && n < cap; j++) {
				double u = (i + 0.5) * h, v = (j + 0.5) * h;
				double p[3] = {u, v, 0};
				if (sheet) {
					p[0] = 0;
					p[1] = u;
					p[2] = v;
				}
				double d = sqrt(pow(p[0] - c[0], 2) +
				                pow(p[1] - c[1], 2) +
				                pow(p[2] - c[2], 2));
				if (d < R)
					memcpy(out + 3 * n++, p, sizeof p);
			}
	return n;
}

typedef struct fidelity {
	double handle_voxels; /* worst |g^-1(target) - source| */
	size_t samples, folded;
	double det_min;
	drape_map_area report;
} fidelity;

/* The map of sol measured: at every constraint point (target -> source)
 * and on a grid of the analytic surface over the region. */
static int measure(shape sh, const drape_bake *b, const drape_solution *sol,
                   const double c[3], double R, fidelity *out)
{
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	drape_map *m = NULL;
	drape_error e;
	if (drape_map_new(b, sol, NULL, &m, &e)) {
		printf("# map: %s\n", e.message);
		return 0;
	}
	memset(out, 0, sizeof *out);
	drape_solution_points p;
	drape_solution_get_points(sol, &p);
	for (size_t i = 0; i < p.count; i++) {
		if (p.level[i] >= 0)
			continue;
		float y[3] = {p.x[i], p.y[i], p.z[i]}, x[3];
		drape_map_eval(m, y, x, NULL);
		double d = sqrt(pow(x[0] - p.rest_x[i], 2) +
		                pow(x[1] - p.rest_y[i], 2) +
		                pow(x[2] - p.rest_z[i], 2)) /
		           sum.voxel_size;
		out->handle_voxels = worse(out->handle_voxels, d);
	}
	size_t cap = 200000;
	double *s = malloc(3 * cap * sizeof *s);
	double h = 2 * sum.voxel_size, eps = 0.25 * sum.voxel_size;
	size_t n = s ? samples(sh, c, R, h, s, cap) : 0;
	out->det_min = INFINITY;
	for (size_t k = 0; k < n; k++) {
		double nn[3], t1[3], t2[3], q[3][3];
		frame(sh, s + 3 * k, nn, t1, t2);
		float x[3][3];
		for (int w = 0; w < 3; w++) {
			for (int a = 0; a < 3; a++)
				q[w][a] = s[3 * k + a] + (w == 1   ? eps * t1[a]
				                          : w == 2 ? eps * t2[a]
				                                   : 0);
			onto(sh, q[w]);
			float y[3] = {(float)q[w][0], (float)q[w][1],
			              (float)q[w][2]};
			drape_map_eval(m, y, x[w], NULL);
		}
		double xd[3] = {x[0][0], x[0][1], x[0][2]}, nx[3], u1[3], u2[3];
		frame(sh, xd, nx, u1, u2);
		double a1[3], a2[3];
		for (int a = 0; a < 3; a++) {
			a1[a] = x[1][a] - x[0][a];
			a2[a] = x[2][a] - x[0][a];
		}
		double cr[3] = {a1[1] * a2[2] - a1[2] * a2[1],
		                a1[2] * a2[0] - a1[0] * a2[2],
		                a1[0] * a2[1] - a1[1] * a2[0]};
		double det = (cr[0] * nx[0] + cr[1] * nx[1] + cr[2] * nx[2]) /
		             (eps * eps);
		out->det_min = det < out->det_min ? det : out->det_min;
		out->folded += !(det > 0);
		out->samples++;
	}
	free(s);
	int ok = !drape_map_area_report(m, 0, &out->report, &e);
	drape_map_free(m);
	printf("# handles within %.3g voxels; %zu of %zu samples folded, "
	       "det min %.3g; the report: %zu of %zu folded, area change "
	       "mean %.3g max %.3g, handles within %.3g voxels\n",
	       out->handle_voxels, out->folded, out->samples, out->det_min,
	       out->report.folded, out->report.samples, out->report.change_mean,
	       out->report.change_max, out->report.handle_max / sum.voxel_size);
	return ok && n > 100;
}

/* Solves text on the bake and checks the bars: every handle within a
 * voxel, no fold on the surface or in the report. */
static void holds(shape sh, drape_bake *b, const char *text, const double c[3],
                  double R)
{
	drape_solve_report r;
	drape_error e;
	drape_solution *sol = solve(b, text, &r, 0, &e);
	CHECK(sol != NULL);
	if (!sol)
		return;
	printf("# %s\n", text);
	CHECK(r.flow_steps > 0);
	fidelity f;
	CHECK(measure(sh, b, sol, c, R, &f));
	CHECK(f.handle_voxels <= 1);
	CHECK(f.folded == 0 && f.det_min > 0);
	CHECK(f.report.folded == 0);
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	CHECK(f.report.handles > 0 &&
	      f.report.handle_max <= 1.0001 * f.handle_voxels * sum.voxel_size);
	drape_solution_free(sol);
}

/* One edit of the table below, on a bake of a generated mesh. */
typedef struct edit_case {
	shape sh;
	const char *mesh; /* mkmesh's shape, at 64 and resolution 128 */
	const char *text;
	double c[3], R; /* the edit's region */
} edit_case;

static const edit_case plane_cases[] = {
    /* half and three quarters of the way to the region's edge */
    {PLANE,
     "plane",
     "drape { shadow drag <0.4, 0.5, 0>, <0.6, 0.5, 0> "
     "region { <0.4, 0.5, 0>, 0.4 } }",
     {0.4, 0.5, 0},
     0.4},
    {PLANE,
     "plane",
     "drape { shadow drag <0.4, 0.5, 0>, <0.7, 0.5, 0> "
     "region { <0.4, 0.5, 0>, 0.4 } }",
     {0.4, 0.5, 0},
     0.4},
};

static const edit_case several_cases[] = {
    {PLANE,
     "plane",
     "drape { shadow drag <0.3, 0.5, 0>, <0.45, 0.5, 0> "
     "drag <0.6, 0.3, 0>, <0.6, 0.45, 0> region { <0.45, 0.45, 0>, 0.4 } }",
     {0.45, 0.45, 0},
     0.4},
    {PLANE,
     "plane",
     "drape { shadow drag <0.4, 0.5, 0>, <0.6, 0.5, 0> "
     "pin <0.3, 0.5, 0> region { <0.4, 0.5, 0>, 0.4 } }",
     {0.4, 0.5, 0},
     0.4},
    {PLANE,
     "plane",
     "drape { shadow sketch { from <0.3, 0.4, 0>, <0.4, 0.45, 0>, "
     "<0.5, 0.5, 0>, <0.6, 0.45, 0> to <0.3, 0.55, 0>, "
     "<0.4, 0.6, 0>, <0.5, 0.62, 0>, <0.6, 0.6, 0> samples 16 } "
     "region { <0.45, 0.5, 0>, 0.35 } }",
     {0.45, 0.5, 0},
     0.35},
};

/* floor z = 0 and wall x = 0: from the floor up the wall, half and three
 * quarters of the way along the surface to the region's edge (0.3 on the
 * floor, then 0.335 up the wall) */
static const edit_case crease_cases[] = {
    {CORNER,
     "corner",
     "drape { shadow drag <0.3, 0.5, 0>, <0, 0.5, 0.0175> "
     "region { <0.3, 0.5, 0>, 0.45 } }",
     {0.3, 0.5, 0},
     0.45},
    {CORNER,
     "corner",
     "drape { shadow drag <0.3, 0.5, 0>, <0, 0.5, 0.176> "
     "region { <0.3, 0.5, 0>, 0.45 } }",
     {0.3, 0.5, 0},
     0.45},
};

/* the region reaches 47.2 degrees from the pole; the drag 3/4 of that,
 * 35.4 degrees */
static const edit_case sphere_cases[] = {
    {SPHERE,
     "sphere",
     "drape { shadow drag <0, 0, 1>, <0.5786, 0, 0.8156> "
     "region { <0, 0, 1>, 0.8 } }",
     {0, 0, 1},
     0.8},
};

/* Every case of a table (all on one mesh) holds. */
static void all_hold(const edit_case *cases, size_t n)
{
	drape_bake *b = bake_of(cases[0].mesh, 64, 128, 0);
	CHECK(b != NULL);
	for (size_t i = 0; b && i < n; i++)
		holds(cases[i].sh, b, cases[i].text, cases[i].c, cases[i].R);
	drape_bake_free(b);
}

#define ALL_HOLD(t) all_hold(t, sizeof t / sizeof *t)

TEST(long_drags_on_a_plane_hold)
{
	ALL_HOLD(plane_cases);
}
TEST(several_drags_a_pin_and_a_sketch_hold)
{
	ALL_HOLD(several_cases);
}
TEST(drags_over_a_crease_hold)
{
	ALL_HOLD(crease_cases);
}
TEST(long_drags_on_a_sphere_hold)
{
	ALL_HOLD(sphere_cases);
}

/* How far the map moves points on a circle `inside` voxels within the
 * region's sphere (centre c, radius R, on the plane z = 0), and how much
 * it changes area there: the worst over the circle. */
static void edge_change(const drape_map *m, const double c[2], double R,
                        double voxel, double inside, double *move, double *area)
{
	double eps = 0.1 * voxel;
	*move = *area = 0;
	for (int k = 0; k < 720; k++) {
		double a = k * M_PI / 360, rr = R - inside * voxel;
		float y[3] = {(float)(c[0] + rr * cos(a)),
		              (float)(c[1] + rr * sin(a)), 0},
		      x[3], x1[3], x2[3];
		float y1[3] = {y[0] + (float)eps, y[1], 0},
		      y2[3] = {y[0], y[1] + (float)eps, 0};
		if (y[0] < 0.01f || y[0] > 0.99f || y[1] < 0.01f ||
		    y[1] > 0.99f)
			continue;
		drape_map_eval(m, y, x, NULL);
		drape_map_eval(m, y1, x1, NULL);
		drape_map_eval(m, y2, x2, NULL);
		*move = worse(*move, hypot(x[0] - y[0], x[1] - y[1]) / voxel);
		double det = ((x1[0] - x[0]) * (x2[1] - x[1]) -
		              (x1[1] - x[1]) * (x2[0] - x[0])) /
		             (eps * eps);
		*area = worse(*area, fabs(det - 1));
	}
}

TEST(the_region_edge_is_seamless)
{
	/* the map meets the identity at the region's sphere with its value
	 * and its slope: approaching the sphere, how far it moves points
	 * and how much it changes area both fall towards zero (no kink).
	 * A drag of half the way; at three quarters the fourfold
	 * compression ahead of the handle reaches the sphere itself (see
	 * doc/solve.md), measured here and not held to this bar */
	drape_bake *b = bake_of("plane", 64, 128, 0);
	CHECK(b != NULL);
	if (!b)
		return;
	drape_solve_report r;
	drape_error e;
	for (int far = 0; far < 2; far++) {
		drape_solution *sol = solve(
		    b,
		    far ? "drape { shadow drag <0.4, 0.5, 0>, <0.7, 0.5, 0> "
		          "region { <0.4, 0.5, 0>, 0.4 } }"
		        : "drape { shadow drag <0.4, 0.5, 0>, <0.6, 0.5, 0> "
		          "region { <0.4, 0.5, 0>, 0.4 } }",
		    &r, 0, &e);
		drape_map *m = NULL;
		CHECK(sol && !drape_map_new(b, sol, NULL, &m, &e));
		if (m) {
			drape_bake_summary sum;
			drape_bake_summarize(b, &sum);
			const double c[2] = {0.4, 0.5};
			double m4, a4, m1, a1, m14, a14;
			edge_change(m, c, 0.4, sum.voxel_size, 4, &m4, &a4);
			edge_change(m, c, 0.4, sum.voxel_size, 1, &m1, &a1);
			edge_change(m, c, 0.4, sum.voxel_size, 0.25, &m14,
			            &a14);
			printf(
			    "# a drag %s of the way: 4, 1 and 1/4 voxels inside the "
			    "region's edge the map moves points by %.3g, %.3g, "
			    "%.3g voxels and changes area by %.3g, %.3g, %.3g\n",
			    far ? "3/4" : "1/2", m4, m1, m14, a4, a1, a14);
			if (!far) {
				CHECK(m14 < m1 && m1 < m4 && m14 < 0.05);
				CHECK(a14 < a1 && a1 < a4 && a14 < 0.1);
			}
		}
		drape_map_free(m);
		drape_solution_free(sol);
	}
	drape_bake_free(b);
}

TEST(a_flow_is_the_same_for_one_and_two_threads)
{
	drape_bake *b = bake_of("corner", 16, 64, 4000);
	CHECK(b != NULL);
	if (!b)
		return;
	const char *t = "drape { shadow drag <0.3, 0.5, 0>, <0, 0.5, 0.15> "
	                "pin <0.3, 0.3, 0> region { <0.3, 0.5, 0>, 0.45 } }";
	drape_solve_report r1, r2;
	drape_error e;
	drape_solution *s1 = solve(b, t, &r1, 1, &e),
	               *s2 = solve(b, t, &r2, 2, &e);
	CHECK(s1 && s2);
	CHECK(r1.flow_steps > 0 && r1.flow_steps == r2.flow_steps);
	CHECK(solutions_equal(s1, s2));
	drape_solution_free(s1);
	drape_solution_free(s2);
	drape_bake_free(b);
}

int main(void)
{
	RUN(long_drags_on_a_plane_hold);
	RUN(several_drags_a_pin_and_a_sketch_hold);
	RUN(drags_over_a_crease_hold);
	RUN(long_drags_on_a_sphere_hold);
	RUN(the_region_edge_is_seamless);
	RUN(a_flow_is_the_same_for_one_and_two_threads);
	fixture_cleanup();
	return harness_done();
}
