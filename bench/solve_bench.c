/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * solve_bench - the solver on the floor-to-wall edit (an L of floor and
 * wall, a drag from the floor onto the wall): cold solve, warm update after
 * moving the target by one r_M, a scaling row, and the convergence of the
 * hierarchy against a single level.  Prints figures; asserts nothing.
 *
 *   solve_bench CORNER.obj [-p POINTS] [-j THREADS] [-r RESOLUTION]
 */
#include "drape.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static drape_edit *corner_edit(double target_z, drape_edit_list **keep)
{
	char text[256];
	snprintf(text, sizeof text,
	         "drape { shadow drag <0.35, 0.5, 0>, <0, 0.5, %.17g> region "
	         "{ <0.2, 0.5, 0.05>, 0.45 } }",
	         target_z);
	drape_error e;
	if (drape_edits_parse(text, strlen(text), "bench", keep, &e))
		return NULL;
	return drape_edit_list_get(*keep, 0);
}

int main(int argc, char **argv)
{
	long points = 20000;
	int threads = 0, resolution = 256, c;
	while ((c = getopt(argc, argv, "p:j:r:")) != -1) {
		if (c == 'p')
			points = atol(optarg);
		else if (c == 'j')
			threads = atoi(optarg);
		else if (c == 'r')
			resolution = atoi(optarg);
		else
			return 1;
	}
	if (optind + 1 != argc) {
		fprintf(stderr,
		        "usage: solve_bench CORNER.obj [-p N] [-j N]\n");
		return 1;
	}
	const char *paths[1] = {argv[optind]};
	drape_bake_options bo;
	drape_bake_options_init(&bo);
	bo.points = (uint64_t)points;
	bo.resolution = resolution;
	drape_bake *bake;
	drape_error e;
	if (drape_bake_meshes(paths, 1, &bo, NULL, &bake, &e)) {
		fprintf(stderr, "bake: %s\n", e.message);
		return 2;
	}
	drape_bake_summary sum;
	drape_bake_summarize(bake, &sum);
	double t0 = now();
	drape_solver *sv;
	if (drape_solver_new(bake, threads, &sv, &e))
		return 3;
	double t_setup = now() - t0;

	drape_solve_options o;
	drape_solve_options_init(&o);
	o.threads = threads;
	drape_edit_list *l1 = NULL, *l2 = NULL;
	drape_edit *cold = corner_edit(0.15, &l1);
	drape_edit *moved = corner_edit(0.15 + sum.rM, &l2);
	drape_solution *s1 = NULL, *s2 = NULL;
	drape_solve_report r1, r2;
	/* best of five, so that the first-touch of memory does not count;
	 * timed without the quality report, which an interactive loop does
	 * not ask for, and then once more with it for the figures */
	double best_cold = 1e9, best_warm = 1e9;
	for (int k = 0; k < 5; k++) {
		drape_solution_free(s1);
		drape_solution_free(s2);
		t0 = now();
		drape_solve(sv, cold, "bench", NULL, &o, &s1, NULL, &e);
		double tc = now() - t0;
		t0 = now();
		drape_solve(sv, moved, "bench", s1, &o, &s2, NULL, &e);
		double tw = now() - t0;
		best_cold = tc < best_cold ? tc : best_cold;
		best_warm = tw < best_warm ? tw : best_warm;
	}
	drape_solution_free(s2);
	t0 = now();
	drape_solve(sv, moved, "bench", s1, &o, &s2, &r2, &e);
	double reported_warm = now() - t0;
	drape_solution_free(s1);
	t0 = now();
	drape_solve(sv, cold, "bench", NULL, &o, &s1, &r1, &e);
	double reported_cold = now() - t0;
	/* the kernel's compute limit: SOLVER_K springs of ~15 flops per
	 * point update, at 2 flops per cycle per core at 3 GHz (no SIMD) */
	int nthreads = threads > 0 ? threads : 2;
	double limit =
	    (double)r1.point_updates * 18 * 15 / (2.0 * 3e9 * nthreads);
	printf("points=%llu levels=%d threads=%d solver_setup_ms=%.1f "
	       "cold_ms=%.1f cold_vcycles=%d cold_updates=%llu warm_ms=%.1f "
	       "warm_vcycles=%d ns_per_update=%.0f compute_limit_ms=%.1f "
	       "of_limit=%.0f%% with_report_ms=%.1f/%.1f "
	       "constraint_error=%.3g surface_max_voxels=%.3g foldovers=%zu "
	       "strain_mean=%.3g off_band=%zu\n",
	       (unsigned long long)sum.points, sum.levels, threads,
	       1e3 * t_setup, 1e3 * best_cold, r1.vcycles,
	       (unsigned long long)r1.point_updates, 1e3 * best_warm,
	       r2.vcycles, 1e9 * best_cold / (double)r1.point_updates,
	       1e3 * limit, 100 * limit / best_cold, 1e3 * reported_cold,
	       1e3 * reported_warm, r1.constraint_error_max, r1.surface_max,
	       r1.foldovers, r1.strain_mean, r1.off_band);
	static const char *phase[DRAPE_SOLVE_PHASES] = {
	    "setup", "coarse", "rotations", "transfer", "relax", "other"};
	printf("cold solve phases:");
	for (int k = 0; k < DRAPE_SOLVE_PHASES; k++)
		printf(" %s %.1f ms", phase[k], 1e3 * r1.phase_seconds[k]);
	printf("\nwarm update phases:");
	for (int k = 0; k < DRAPE_SOLVE_PHASES; k++)
		printf(" %s %.1f ms", phase[k], 1e3 * r2.phase_seconds[k]);
	printf("\nconvergence (max constraint error after each V-cycle):\n");
	printf("  hierarchy   ");
	for (int i = 0; i < r1.history_count; i++)
		printf(" %.2e", r1.history[i]);
	printf("\n  largest move");
	for (int i = 0; i < r1.history_count; i++)
		printf(" %.2e", r1.moved[i]);
	printf("   (r_M, hierarchy)\n  warm update  ");
	for (int i = 0; i < r2.history_count; i++)
		printf(" %.2e", r2.moved[i]);
	printf("   (largest move, r_M)");
	o.single_level = 1;
	o.tolerance = 1e-12;
	drape_solution *s3 = NULL;
	drape_solve_report r3;
	drape_solve(sv, cold, "bench", NULL, &o, &s3, &r3, &e);
	printf("\n  single level");
	for (int i = 0; i < r3.history_count; i++)
		printf(" %.2e", r3.history[i]);
	printf("\n");
	drape_solution_free(s1);
	drape_solution_free(s2);
	drape_solution_free(s3);
	drape_edit_list_free(l1);
	drape_edit_list_free(l2);
	drape_solver_free(sv);
	drape_bake_free(bake);
	return 0;
}
