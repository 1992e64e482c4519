/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The inverse map: identity where nothing moved, the inverse of the
 * solver's forward map where it did, continuity, thread independence. */
#include "harness.h"
#include "mesh_fixture.h"
#include "solve_fixture.h"

#include "drape.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Bakes SHAPE, solves TEXT on it and builds the map; on failure a failed
 * check, 0, and nothing left to free. */
static int open_scene(const char *shape, int n, int resolution, uint64_t points,
                      const char *text, drape_bake **b, drape_solution **s,
                      drape_map **m, drape_solution_points *p)
{
	drape_solve_report r;
	drape_error e;
	*m = NULL;
	*s = solve_scene(shape, n, resolution, points, text, b, &r, p);
	CHECK(*s != NULL);
	if (!*s)
		return 0;
	if (drape_map_new(*b, *s, NULL, m, &e))
		printf("# map: %s\n", e.message);
	CHECK(*m != NULL);
	if (!*m) {
		drape_solution_free(*s);
		drape_bake_free(*b);
		return 0;
	}
	return 1;
}

static void close_scene(drape_bake *b, drape_solution *s, drape_map *m)
{
	drape_map_free(m);
	drape_solution_free(s);
	drape_bake_free(b);
}

/* A reproducible point of the unit square. */
static float unit(uint64_t *state)
{
	*state = *state * 6364136223846793005ull + 1442695040888963407ull;
	return (float)((*state >> 40) * (1.0 / 16777216.0));
}

/* The forward map g(x) = sum w (g~_i + R_i (x - g_i)) over the rest
 * positions, by brute force, with the map's weight. */
static void forward(const drape_solution_points *p, double sigma,
                    const float x[3], double out[3])
{
	double r2 = 9 * sigma * sigma, wsum = 0, acc[3] = {0, 0, 0};
	for (size_t i = 0; i < p->count; i++) {
		double d[3] = {x[0] - p->rest_x[i], x[1] - p->rest_y[i],
		               x[2] - p->rest_z[i]};
		double t = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / r2;
		if (t >= 1)
			continue;
		double w = (1 - t) * (1 - t) * (1 - t) * (1 - t);
		const float *q = p->q + 4 * i;
		double qx = q[0], qy = q[1], qz = q[2], qw = q[3];
		/* v + 2 qw (q x v) + 2 q x (q x v) */
		double c[3] = {qy * d[2] - qz * d[1], qz * d[0] - qx * d[2],
		               qx * d[1] - qy * d[0]};
		double cc[3] = {qy * c[2] - qz * c[1], qz * c[0] - qx * c[2],
		                qx * c[1] - qy * c[0]};
		double g[3] = {p->x[i], p->y[i], p->z[i]};
		for (int a = 0; a < 3; a++)
			acc[a] += w * (g[a] + d[a] + 2 * qw * c[a] + 2 * cc[a]);
		wsum += w;
	}
	for (int a = 0; a < 3; a++)
		out[a] = acc[a] / wsum;
}

TEST(no_constraints_is_the_identity)
{
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene("sphere", 32, 96, 4000, "drape { texture }", &b, &s, &m,
	                &p))
		return;
	CHECK(drape_map_moved_points(m) == 0);
	size_t differ = 0, moved = 0;
	uint64_t st = 1;
	for (int k = 0; k < 20000; k++) {
		/* points on and near the unit sphere */
		float u = 2 * unit(&st) - 1, v = 6.2831853f * unit(&st);
		float rr = sqrtf(1 - u * u) * (1 + 0.01f * (unit(&st) - 0.5f));
		float y[3] = {rr * cosf(v), rr * sinf(v), u}, x[3], q[4];
		moved += (size_t)drape_map_eval(m, y, x, q);
		differ += memcmp(x, y, sizeof x) != 0 || q[3] != 1;
	}
	CHECK(moved == 0 && differ == 0);
	close_scene(b, s, m);
}

TEST(plane_translation_is_inverted)
{
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene("plane", 4, 128, 8000,
	                "drape { texture drag <0.5, 0.5, 0>, <0.6, 0.52, 0> }",
	                &b, &s, &m, &p))
		return;
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	double worst_round = 0, worst_shift = 0, worst_off = 0;
	uint64_t st = 7;
	for (int k = 0; k < 2000; k++) {
		float y[3] = {0.25f + 0.5f * unit(&st),
		              0.25f + 0.5f * unit(&st), 0},
		      x[3];
		CHECK(drape_map_eval(m, y, x, NULL) == 1);
		double g[3];
		forward(&p, drape_map_sigma(m), x, g);
		double e = sqrt((g[0] - y[0]) * (g[0] - y[0]) +
		                (g[1] - y[1]) * (g[1] - y[1]) +
		                (g[2] - y[2]) * (g[2] - y[2]));
		worst_round = worse(worst_round, e);
		double sx = x[0] - (y[0] - 0.1), sy = x[1] - (y[1] - 0.02);
		double sh = sqrt(sx * sx + sy * sy);
		worst_shift = worse(worst_shift, sh);
		double off = fabs(x[2]) / sum.voxel_size;
		worst_off = worse(worst_off, off);
	}
	printf("# g(g^-1(y)) - y worst %.3g, x from y - (0.1, 0.02) worst "
	       "%.3g, x off the surface worst %.3g voxels\n",
	       worst_round, worst_shift, worst_off);
	CHECK(worst_round <= 1e-4 * sqrt(2.0));
	/* the design's bar: a plane and one drag is a rigid translation
	 * within 1e-4 of the extent (here 1) */
	CHECK(worst_shift <= 1e-4);
	CHECK(worst_off <= 0.1);
	close_scene(b, s, m);
}

TEST(the_wall_takes_its_signal_from_the_floor)
{
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene("corner", 8, 128, 12000,
	                "drape { shadow drag <0.3, 0.5, 0>, <0, 0.5, 0.1> }",
	                &b, &s, &m, &p))
		return;
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	float y[3] = {0, 0.5f, 0.1f}, x[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1};
	CHECK(drape_map_eval(m, y, x, q) == 1);
	double d = sqrt((x[0] - 0.3) * (x[0] - 0.3) +
	                (x[1] - 0.5) * (x[1] - 0.5) + x[2] * x[2]);
	/* the wall's normal (1, 0, 0) turned back to the floor's (0, 0, 1) */
	float n[3] = {1 - 2 * (q[1] * q[1] + q[2] * q[2]),
	              2 * (q[0] * q[1] + q[2] * q[3]),
	              2 * (q[0] * q[2] - q[1] * q[3])};
	printf("# the drag target maps to (%.4f, %.4f, %.4f), %.2f r_M from "
	       "the source; the wall normal turns to (%.2f, %.2f, %.2f)\n",
	       x[0], x[1], x[2], d / sum.rM, n[0], n[1], n[2]);
	CHECK(d <= sum.rM);
	CHECK(fabs(x[2]) <= 0.1 * sum.voxel_size);
	CHECK(n[2] > 0.9);
	close_scene(b, s, m);
}

TEST(a_blend_between_two_sheets_still_lands_on_a_surface)
{
	/* a drag large for its region piles the cloth up at the crease, and
	 * the blend at the target mixes floor and wall origins (doc/solve.md):
	 * the answer must still be a surface point, not one in the air */
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene(
	        "corner", 8, 128, 12000,
	        "drape { shadow drag <0.35, 0.5, 0>, <0, 0.5, 0.15> region { "
	        "<0.2, 0.5, 0.05>, 0.45 } }",
	        &b, &s, &m, &p))
		return;
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	double worst = 0;
	int moved = 0;
	for (int k = 0; k <= 20; k++) {
		/* up the wall through the target */
		float y[3] = {0, 0.5f, 0.02f + 0.01f * (float)k}, x[3];
		moved += drape_map_eval(m, y, x, NULL);
		double off = fmin(fabs(x[0]), fabs(x[2])) / sum.voxel_size;
		worst = worse(worst, off);
	}
	printf(
	    "# up the wall through the target: %d of 21 points moved, mapped "
	    "points at most %.3g voxels off the surface\n",
	    moved, worst);
	/* all of them lie within the edit: an identity map must not pass */
	CHECK(moved == 21);
	CHECK(worst <= 0.1);
	close_scene(b, s, m);
}

TEST(continuous_across_the_edge_of_the_edit)
{
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene(
	        "plane", 4, 128, 8000,
	        "drape { texture drag <0.5, 0.5, 0>, <0.56, 0.5, 0> region { "
	        "<0.5, 0.5, 0>, 0.25 } }",
	        &b, &s, &m, &p))
		return;
	double sigma = drape_map_sigma(m), step = 0.1 * sigma;
	double worst = 0;
	size_t far = 0, far_identity = 0, moved = 0;
	float prev[3] = {0, 0, 0};
	for (int k = 0; 0.05 + k * step < 0.95; k++) {
		float y[3] = {(float)(0.05 + k * step), 0.5f, 0}, x[3];
		moved += (size_t)drape_map_eval(m, y, x, NULL);
		if (k > 0) {
			double d = sqrt((x[0] - prev[0]) * (x[0] - prev[0]) +
			                (x[1] - prev[1]) * (x[1] - prev[1]) +
			                (x[2] - prev[2]) * (x[2] - prev[2]));
			worst = worse(worst, d);
		}
		memcpy(prev, x, sizeof x);
		/* beyond the region and the weight's reach */
		if (fabs(y[0] - 0.5) > 0.25 + 3 * sigma + 0.01) {
			far++;
			far_identity += memcmp(x, y, sizeof x) == 0;
		}
	}
	printf("# along the line: %zu points moved, largest jump %.2f steps; "
	       "%zu of %zu far points exactly in place\n",
	       moved, worst / step, far_identity, far);
	CHECK(moved > 100);
	CHECK(worst <= 3 * step);
	CHECK(far > 20 && far_identity == far);
	close_scene(b, s, m);
}

/* drape_map_options.tabulate (the renderer's map): the same answers as the
 * exact map to a small fraction of a voxel, the identity where the exact
 * map is the identity, and the same table for any thread count. */
TEST(a_tabulated_map_answers_as_the_exact_one)
{
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene("corner", 8, 128, 12000,
	                "drape { shadow drag <0.35, 0.5, 0>, <0, 0.5, 0.15> "
	                "region { <0.2, 0.5, 0.05>, 0.45 } }",
	                &b, &s, &m, &p))
		return;
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);
	drape_map_options o;
	drape_map_options_init(&o);
	o.tabulate = 1;
	o.threads = 1;
	drape_map *t1 = NULL, *t2 = NULL;
	drape_error e;
	CHECK(drape_map_new(b, s, &o, &t1, &e) == DRAPE_OK);
	o.threads = 2;
	CHECK(drape_map_new(b, s, &o, &t2, &e) == DRAPE_OK);
	if (t1 && t2) {
		size_t n = 20000, moved = 0, far = 0, same_flag = 0,
		       same_threads = 0, identity_kept = 0, identities = 0;
		double sum_d = 0, worst = 0;
		uint64_t st = 11;
		for (size_t i = 0; i < n; i++) {
			/* half on the floor z = 0, half on the wall x = 0 */
			float u = unit(&st), v = unit(&st);
			float y[3] = {i % 2 ? 0 : u, v, i % 2 ? u : 0}, xe[3],
			      xt[3], x2[3], qe[4], qt[4], q2[4];
			int me = drape_map_eval(m, y, xe, qe);
			int mt = drape_map_eval(t1, y, xt, qt);
			drape_map_eval(t2, y, x2, q2);
			same_flag += me == mt;
			same_threads += memcmp(xt, x2, sizeof xt) == 0 &&
			                memcmp(qt, q2, sizeof qt) == 0;
			if (!me) {
				identities++;
				identity_kept += memcmp(xt, y, sizeof xt) == 0;
				continue;
			}
			moved++;
			double d =
			    sqrt((double)(xe[0] - xt[0]) * (xe[0] - xt[0]) +
			         (double)(xe[1] - xt[1]) * (xe[1] - xt[1]) +
			         (double)(xe[2] - xt[2]) * (xe[2] - xt[2])) /
			    sum.voxel_size;
			sum_d += d;
			worst = worse(worst, d);
			far += d > 0.5;
		}
		printf(
		    "# %zu of %zu queries moved; tabulated vs exact: mean %.4f, "
		    "worst %.3f voxels, %zu over half a voxel; %zu identities "
		    "kept of %zu\n",
		    moved, n, moved ? sum_d / (double)moved : 0, worst, far,
		    identity_kept, identities);
		CHECK(moved > n / 10);
		CHECK(same_flag == n);
		CHECK(identity_kept == identities);
		CHECK(same_threads == n);
		CHECK(sum_d <= 0.05 * (double)moved);
		CHECK(far * 200 <= moved);
	}
	drape_map_free(t1);
	drape_map_free(t2);
	close_scene(b, s, m);
}

TEST(threads_give_the_same_answers)
{
	drape_bake *b;
	drape_solution *s;
	drape_map *m;
	drape_solution_points p;
	if (!open_scene(
	        "plane", 4, 128, 8000,
	        "drape { texture drag <0.4, 0.5, 0>, <0.5, 0.6, 0> drag <0.7, "
	        "0.3, 0>, <0.6, 0.3, 0> }",
	        &b, &s, &m, &p))
		return;
	size_t n = 100000;
	float *in = malloc(3 * n * sizeof *in),
	      *o1 = malloc(7 * n * sizeof *o1),
	      *o4 = malloc(7 * n * sizeof *o4);
	CHECK(in && o1 && o4);
	if (in && o1 && o4) {
		uint64_t st = 3;
		for (size_t i = 0; i < n; i++) {
			in[i] = unit(&st);
			in[n + i] = unit(&st);
			in[2 * n + i] = 0;
		}
		drape_map_eval_batch(m, n, in, in + n, in + 2 * n, o1, o1 + n,
		                     o1 + 2 * n, o1 + 3 * n, 1);
		drape_map_eval_batch(m, n, in, in + n, in + 2 * n, o4, o4 + n,
		                     o4 + 2 * n, o4 + 3 * n, 4);
		CHECK(memcmp(o1, o4, 7 * n * sizeof *o1) == 0);
		/* and the batch is the single query */
		size_t same = 0;
		for (size_t i = 0; i < n; i += 97) {
			float y[3] = {in[i], in[n + i], in[2 * n + i]}, x[3],
			      q[4];
			drape_map_eval(m, y, x, q);
			same += x[0] == o1[i] && x[1] == o1[n + i] &&
			        x[2] == o1[2 * n + i] &&
			        memcmp(q, o1 + 3 * n + 4 * i, sizeof q) == 0;
		}
		CHECK(same == (n + 96) / 97);
	}
	free(in);
	free(o1);
	free(o4);
	close_scene(b, s, m);
}

TEST(a_solution_of_another_bake_is_refused)
{
	drape_bake *b1 = bake_of("plane", 4, 64, 2000);
	drape_bake *b2 = bake_of("sphere", 16, 64, 2000);
	CHECK(b1 && b2);
	if (!b1 || !b2) {
		drape_bake_free(b1);
		drape_bake_free(b2);
		return;
	}
	drape_solve_report r;
	drape_error e;
	drape_solution *s = solve(b1, "drape { texture }", &r, 1, &e);
	drape_map *m = NULL;
	CHECK(s && drape_map_new(b2, s, NULL, &m, &e) == DRAPE_E_INPUT);
	CHECK(m == NULL && strstr(e.message, "another bake") != NULL);
	drape_solution_free(s);
	drape_bake_free(b1);
	drape_bake_free(b2);
}

int main(void)
{
	RUN(no_constraints_is_the_identity);
	RUN(plane_translation_is_inverted);
	RUN(the_wall_takes_its_signal_from_the_floor);
	RUN(a_blend_between_two_sheets_still_lands_on_a_surface);
	RUN(continuous_across_the_edge_of_the_edit);
	RUN(threads_give_the_same_answers);
	RUN(a_tabulated_map_answers_as_the_exact_one);
	RUN(a_solution_of_another_bake_is_refused);
	fixture_cleanup();
	return harness_done();
}
