/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Fidelity of the solver on generated scenes with analytic answers. */
#include "harness.h"
#include "mesh_fixture.h"

#include "drape.h"

#include <string.h>

static drape_bake *bake_of(const char *shape, int n, int resolution,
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

static drape_solution *solve(drape_bake *b, const char *text,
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

static void print_report(const drape_solve_report *r)
{
	printf("# constraint error %.3g, surface p99 %.3g max %.3g voxels, "
	       "strain mean %.3g max %.3g, foldovers %zu, %d V-cycles, "
	       "%.1f ms\n",
	       r->constraint_error_max, r->surface_p99, r->surface_max,
	       r->strain_mean, r->strain_max, r->foldovers, r->vcycles,
	       1e3 * r->seconds);
}

TEST(plane_drag_is_a_rigid_translation)
{
	drape_bake *b = bake_of("plane", 4, 128, 8000);
	CHECK(b != NULL);
	if (!b)
		return;
	drape_solve_report r;
	drape_error e;
	drape_solution *s = solve(
	    b, "drape { texture drag <0.5, 0.5, 0>, <0.6, 0.52, 0> }", &r, 0, &e);
	CHECK(s != NULL);
	if (!s) {
		drape_bake_free(b);
		return;
	}
	print_report(&r);
	drape_solution_points p;
	drape_solution_get_points(s, &p);
	double worst = 0;
	for (size_t i = 0; i < p.count; i++) {
		double dx = p.x[i] - p.rest_x[i] - 0.1,
		       dy = p.y[i] - p.rest_y[i] - 0.02, dz = p.z[i] - p.rest_z[i];
		double d = sqrt(dx * dx + dy * dy + dz * dz);
		worst = d > worst ? d : worst;
	}
	printf("# worst deviation from the translation: %.3g\n", worst);
	CHECK(worst <= 1e-4 * sqrt(2.0));
	CHECK(r.foldovers == 0);
	drape_solution_free(s);
	drape_bake_free(b);
}

int main(void)
{
	RUN(plane_drag_is_a_rigid_translation);
	fixture_cleanup();
	return harness_done();
}
