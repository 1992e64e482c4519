/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Bake a generated shape and solve an edit on it, for the solver and map
 * tests.  Include after harness.h and mesh_fixture.h. */
#ifndef DRAPE_SOLVE_FIXTURE_H
#define DRAPE_SOLVE_FIXTURE_H

#include "drape.h"

#include <stdio.h>
#include <string.h>

static inline drape_bake *bake_of(const char *shape, int n, int resolution,
                                  uint64_t points)
{
	const char *paths[1] = {fixture(shape, n, ".obj")};
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = resolution;
	o.points = points;
	drape_bake *b = NULL;
	drape_error e;
	if (drape_bake_meshes(paths, 1, &o, NULL, &b, &e))
		printf("# bake: %s\n", e.message);
	return b;
}

static inline drape_solution *solve(drape_bake *b, const char *text,
                                    drape_solve_report *rep, int threads,
                                    drape_error *e)
{
	drape_solver *sv = NULL;
	drape_edit_list *l = NULL;
	drape_solution *sol = NULL;
	drape_solve_options o;
	drape_solve_options_init(&o);
	o.threads = threads;
	if (drape_edits_parse(text, strlen(text), "test.drape", &l, e) ||
	    drape_solver_new(b, threads, &sv, e) ||
	    drape_solve(sv, drape_edit_list_get(l, 0), "test.drape", NULL, &o,
	                &sol, rep, e))
		printf("# %s:%d:%d: %s\n", e->file, e->line, e->column,
		       e->message);
	drape_edit_list_free(l);
	drape_solver_free(sv);
	return sol;
}

static inline void print_report(const drape_solve_report *r)
{
	printf("# constraint error %.3g, surface p99 %.3g max %.3g voxels, "
	       "strain mean %.3g max %.3g, foldovers %zu, %d V-cycles, "
	       "%.1f ms\n",
	       r->constraint_error_max, r->surface_p99, r->surface_max,
	       r->strain_mean, r->strain_max, r->foldovers, r->vcycles,
	       1e3 * r->seconds);
}

/* Bakes SHAPE, solves TEXT on it (all threads) and prints the report;
 * NULL on failure, with nothing left to free. */
static inline drape_solution *solve_scene(const char *shape, int n,
                                          int resolution, uint64_t points,
                                          const char *text, drape_bake **bake,
                                          drape_solve_report *r,
                                          drape_solution_points *p)
{
	drape_error e;
	*bake = bake_of(shape, n, resolution, points);
	if (!*bake)
		return NULL;
	drape_solution *s = solve(*bake, text, r, 0, &e);
	if (!s) {
		drape_bake_free(*bake);
		*bake = NULL;
		return NULL;
	}
	print_report(r);
	drape_solution_get_points(s, p);
	return s;
}

/* Whether two solutions hold the same bytes (both present). */
static inline int solutions_equal(const drape_solution *s1,
                                  const drape_solution *s2)
{
	if (!s1 || !s2)
		return 0;
	drape_solution_points a, c;
	drape_solution_get_points(s1, &a);
	drape_solution_get_points(s2, &c);
	return a.count == c.count && memcmp(a.x, c.x, 4 * a.count) == 0 &&
	       memcmp(a.y, c.y, 4 * a.count) == 0 &&
	       memcmp(a.z, c.z, 4 * a.count) == 0 &&
	       memcmp(a.q, c.q, 16 * a.count) == 0;
}

#endif
