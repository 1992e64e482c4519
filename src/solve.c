/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The hierarchical on-surface relaxation (paper 4.2-4.4).  Every update of
 * the finer levels is Jacobi style: a pass reads the positions of the
 * previous pass and writes a second buffer, and each point's sums run in a
 * fixed order, so the result is bitwise the same for any number of threads.
 */
#include "solve_internal.h"

#include "error_internal.h"
#include "grid.h"
#include "rotation.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Relaxation passes per level on a V-cycle's way up.  None on the way
 * down: the coarsest level is solved outright (as-rigid-as-possible) and
 * every finer level is rebuilt from it by the transfer (Eq. 6), which
 * replaces whatever a pass down there had done. */
#define UP_PASSES 2
#define ROTATION_STEPS 16
#define FINAL_ROTATION_STEPS 24
/* A V-cycle in which at most this fraction of the free points moved more
 * than the tolerance ends the solve. */
#define SETTLED_FRACTION 0.01
#define COARSE_TOLERANCE 1e-4 /* r_M */
/* local/global steps of the coarsest level's solve, per V-cycle */
#define COARSE_ITERATIONS 12

void drape_solve_options_init(drape_solve_options *o)
{
	memset(o, 0, sizeof *o);
}

/* The distance step's pull on point i: the mean over its springs of the
 * correction that would restore each spring's rest length. */
static inline void spring_pull(const solver_level *l, const float *x,
                               const float *y, const float *z, size_t i,
                               float a[3])
{
	const uint32_t *nb = l->nbr + i * SOLVER_K;
	const float *rest = l->rest + i * SOLVER_K;
	float px = x[i], py = y[i], pz = z[i];
	float ax = 0, ay = 0, az = 0;
	for (int k = 0; k < SOLVER_K; k++) {
		uint32_t m = nb[k];
		float dx = x[m] - px, dy = y[m] - py, dz = z[m] - pz;
		float len = sqrtf(dx * dx + dy * dy + dz * dz);
		float f = (len - rest[k]) / fmaxf(len, 1e-30f);
		ax += f * dx;
		ay += f * dy;
		az += f * dz;
	}
	a[0] = ax * l->inv_count[i];
	a[1] = ay * l->inv_count[i];
	a[2] = az * l->inv_count[i];
}

/* One Jacobi pass over points [a, b) of level j: distance step, then the
 * surface step. */
static void relax(solve_state *s, int j, size_t a, size_t b)
{
	const solver_level *l = &s->solver->level[j];
	const offset_grid *g = &s->bake->grid;
	const float wd = s->w_distance, ws = s->w_surface;
	const float *x = s->x, *y = s->y, *z = s->z;
	float *nx = s->nx, *ny = s->ny, *nz = s->nz;
	const uint8_t *fixed = s->fixed;
#pragma omp parallel for schedule(static) num_threads(s->threads)
	for (size_t i = a; i < b; i++) {
		if (fixed[i]) {
			nx[i] = x[i];
			ny[i] = y[i];
			nz[i] = z[i];
			continue;
		}
		float f[3];
		spring_pull(l, x, y, z, i, f);
		float p[3] = {x[i], y[i], z[i]};
		float q[3] = {p[0] + wd * f[0], p[1] + wd * f[1],
		              p[2] + wd * f[2]};
		grid_surface_step(g, p, q, ws);
		nx[i] = q[0];
		ny[i] = q[1];
		nz[i] = q[2];
	}
	memcpy(s->x + a, nx + a, (b - a) * sizeof *nx);
	memcpy(s->y + a, ny + a, (b - a) * sizeof *ny);
	memcpy(s->z + a, nz + a, (b - a) * sizeof *nz);
	s->updates += b - a;
}

/* The rotation of point i from its springs of level j (shape matching). */
static void rotation_of(solve_state *s, const solver_level *l, size_t i,
                        int steps)
{
	const float *x = s->x, *y = s->y, *z = s->z;
	const float *rx = s->rx, *ry = s->ry, *rz = s->rz;
	float *q = s->q + 4 * i;
	if (s->outside[i]) {
		q[0] = q[1] = q[2] = 0;
		q[3] = 1;
		return;
	}
	float m[9] = {0};
	const uint32_t *nb = l->nbr + i * SOLVER_K;
	for (int k = 0; k < SOLVER_K; k++) {
		uint32_t n = nb[k];
		float d[3] = {x[n] - x[i], y[n] - y[i], z[n] - z[i]};
		float r[3] = {rx[n] - rx[i], ry[n] - ry[i], rz[n] - rz[i]};
		for (int u = 0; u < 3; u++)
			for (int v = 0; v < 3; v++)
				m[3 * u + v] += d[u] * r[v];
	}
	quat_extract_rotation(m, q, steps);
}

void solve_rotations(solve_state *s, int j, size_t a, size_t b, int steps)
{
	const solver_level *l = &s->solver->level[j];
#pragma omp parallel for schedule(static) num_threads(s->threads)
	for (size_t i = a; i < b; i++)
		rotation_of(s, l, i, steps);
}

/* The constraint step: each held point goes where the constraint's rigid
 * motion takes it, y_c + R_c (x_i - x_c), onto the surface; a point that
 * several constraints hold takes their average. */
static void apply_constraints(solve_state *s)
{
	size_t per = (size_t)s->solver->levels * SOLVE_BOUND;
	for (size_t k = 0; k < s->c * per; k++) {
		double *t = s->target + 4 * (size_t)s->bound[k];
		t[0] = t[1] = t[2] = t[3] = 0;
	}
	for (size_t c = 0; c < s->c; c++) {
		const solve_constraint *sc = &s->constraints[c];
		for (size_t k = 0; k < per; k++) {
			uint32_t i = s->bound[c * per + k];
			double *t = s->target + 4 * (size_t)i;
			if (s->outside[i] || t[3] < 0)
				continue;
			float d[3] = {(float)(s->rx[i] - sc->from[0]),
			              (float)(s->ry[i] - sc->from[1]),
			              (float)(s->rz[i] - sc->from[2])},
			      r[3];
			quat_rotate(sc->q, d, r);
			t[0] += sc->to[0] + r[0];
			t[1] += sc->to[1] + r[1];
			t[2] += sc->to[2] + r[2];
			t[3] += 1;
		}
		/* a point held twice by one constraint counts once */
		for (size_t k = 0; k < per; k++) {
			double *t =
			    s->target + 4 * (size_t)s->bound[c * per + k];
			if (t[3] > 0)
				t[3] = -t[3];
		}
		for (size_t k = 0; k < per; k++) {
			double *t =
			    s->target + 4 * (size_t)s->bound[c * per + k];
			if (t[3] < 0)
				t[3] = -t[3];
		}
	}
	const offset_grid *g = &s->bake->grid;
	for (size_t k = 0; k < s->c * per; k++) {
		uint32_t i = s->bound[k];
		double *t = s->target + 4 * (size_t)i;
		if (s->outside[i] || !(t[3] > 0))
			continue;
		float p[3] = {(float)(t[0] / t[3]), (float)(t[1] / t[3]),
		              (float)(t[2] / t[3])},
		      q[3];
		t[3] = 0; /* each point once */
		int is_rest =
		    p[0] == s->rx[i] && p[1] == s->ry[i] && p[2] == s->rz[i];
		if (!is_rest && !grid_closest(g, p, q)) {
			/* past the band: slide from the point's rest place */
			float from[3] = {s->rx[i], s->ry[i], s->rz[i]};
			grid_surface_step(g, from, p, 1.0f);
		} else if (!is_rest) {
			memcpy(p, q, sizeof p);
		}
		s->x[i] = p[0];
		s->y[i] = p[1];
		s->z[i] = p[2];
		s->fixed[i] = 1;
	}
}

/* Eq. 6: the new points of level j follow their coarse parents, whose
 * rotation turns the rest offsets; then onto the surface. */
static void transfer(solve_state *s, int j)
{
	const solver_level *l = &s->solver->level[j];
	const offset_grid *g = &s->bake->grid;
	size_t first = l->first_new;
#pragma omp parallel for schedule(static) num_threads(s->threads)
	for (size_t i = first; i < l->count; i++) {
		if (s->fixed[i])
			continue;
		size_t t = i - first;
		float p[3] = {0, 0, 0};
		for (int k = 0; k < SOLVER_PARENTS; k++) {
			size_t o = t * SOLVER_PARENTS + (size_t)k;
			uint32_t m = l->parent[o];
			float w = l->weight[o], d[3];
			quat_rotate(s->q + 4 * (size_t)m, l->diff + 3 * o, d);
			p[0] += w * (s->x[m] + d[0]);
			p[1] += w * (s->y[m] + d[1]);
			p[2] += w * (s->z[m] + d[2]);
		}
		/* onto the surface; where the blend lands past the band, slide
		 * there from the nearest parent, which is on the surface */
		uint32_t m0 = l->parent[t * SOLVER_PARENTS];
		float from[3] = {s->x[m0], s->y[m0], s->z[m0]};
		grid_surface_step(g, from, p, 1.0f);
		s->x[i] = p[0];
		s->y[i] = p[1];
		s->z[i] = p[2];
	}
}

/*
 * A cold start for the rotations: each point takes the blend of the
 * rotations R_c of the constraints whose rigid motion y_c + R_c (x - x_c)
 * carries it onto the surface, weighted by inverse squared distance
 * (Shepard), signs aligned; identity where none does.  So a drag on a
 * sphere turns all of it at once (every point stays on the sphere), while
 * a drag from a floor up a wall turns only the strip that climbs: the
 * points that stay on the floor, or were on the wall already, would be
 * carried off the surface by R_c and keep the identity.  The coarsest
 * level's global step then starts from the right rotation field, which
 * the local steps alone spread out only a little per iteration.
 */
static void initial_rotations(solve_state *s)
{
	const offset_grid *g = &s->bake->grid;
	double eps = s->bake->rM * s->bake->rM;
	float near2 = (float)(2 * g->voxel_size * 2 * g->voxel_size);
	for (size_t i = 0; i < s->n; i++) {
		if (s->outside[i])
			continue;
		double acc[4] = {0, 0, 0, 0};
		for (size_t c = 0; c < s->c; c++) {
			const solve_constraint *sc = &s->constraints[c];
			float d[3] = {(float)(s->rx[i] - sc->from[0]),
			              (float)(s->ry[i] - sc->from[1]),
			              (float)(s->rz[i] - sc->from[2])},
			      r[3], on[3];
			quat_rotate(sc->q, d, r);
			float p[3] = {(float)sc->to[0] + r[0],
			              (float)sc->to[1] + r[1],
			              (float)sc->to[2] + r[2]};
			if (!grid_closest(g, p, on))
				continue;
			float ex = on[0] - p[0], ey = on[1] - p[1],
			      ez = on[2] - p[2];
			if (ex * ex + ey * ey + ez * ez > near2)
				continue;
			double w =
			    1.0 / ((double)d[0] * d[0] + (double)d[1] * d[1] +
			           (double)d[2] * d[2] + eps);
			/* q and -q are the same rotation: keep w positive */
			double sign = sc->q[3] < 0 ? -1 : 1;
			for (int a = 0; a < 4; a++)
				acc[a] += sign * w * sc->q[a];
		}
		double len = sqrt(acc[0] * acc[0] + acc[1] * acc[1] +
		                  acc[2] * acc[2] + acc[3] * acc[3]);
		if (!(len > 0))
			continue;
		for (int a = 0; a < 4; a++)
			s->q[4 * i + a] = (float)(acc[a] / len);
	}
}

static double seconds_now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Adds the time since *t to phase k and restarts *t. */
static void lap(solve_state *s, int k, double *t)
{
	double now = seconds_now();
	s->phase[k] += now - *t;
	*t = now;
}

static void vcycle(solve_state *s, int single_level)
{
	int top = s->solver->levels - 1;
	if (single_level) {
		for (int it = 0; it < UP_PASSES; it++)
			relax(s, top, 0, s->solver->level[top].count);
		return;
	}
	double t = seconds_now();
	coarse_solve(s, &s->coarse, s->coarse_tolerance, s->coarse_iterations);
	lap(s, DRAPE_PHASE_COARSE, &t);
	for (int j = 1; j <= top; j++) {
		const solver_level *coarse = &s->solver->level[j - 1];
		solve_rotations(s, j - 1, 0, coarse->count, ROTATION_STEPS);
		lap(s, DRAPE_PHASE_ROTATIONS, &t);
		transfer(s, j);
		lap(s, DRAPE_PHASE_TRANSFER, &t);
		for (int it = 0; it < UP_PASSES; it++)
			relax(s, j, s->solver->level[j].first_new,
			      s->solver->level[j].count);
		lap(s, DRAPE_PHASE_RELAX, &t);
	}
}

/*
 * After a V-cycle, each drag's rotation R_c is refitted to the cloth
 * around it (shape matching over its finest neighbours): the first R_c,
 * from surface normals, is only as good as those normals, while a rigid
 * solution (a drag on a sphere) fixes the rotation exactly.
 */
static void refit_drag_rotations(solve_state *s)
{
	for (size_t c = 0; c < s->c; c++) {
		solve_constraint *sc = &s->constraints[c];
		if (sc->is_pin)
			continue;
		float m[9] = {0};
		for (int k = 0; k < SOLVER_K; k++) {
			uint32_t n = s->constraint_nbr[c * SOLVER_K + k];
			float d[3] = {(float)(s->x[n] - sc->to[0]),
			              (float)(s->y[n] - sc->to[1]),
			              (float)(s->z[n] - sc->to[2])};
			float r[3] = {(float)(s->rx[n] - sc->from[0]),
			              (float)(s->ry[n] - sc->from[1]),
			              (float)(s->rz[n] - sc->from[2])};
			for (int u = 0; u < 3; u++)
				for (int v = 0; v < 3; v++)
					m[3 * u + v] += d[u] * r[v];
		}
		quat_extract_rotation(m, sc->q, 16);
	}
}

static double max_constraint_error(const solve_state *s)
{
	double worst = 0;
	for (size_t c = 0; c < s->c; c++) {
		double e = solve_constraint_error(s, c);
		worst = e > worst ? e : worst;
	}
	return worst;
}

void solve_state_free(solve_state *s)
{
	free(s->constraints);
	free(s->flow_image);
	free(s->constraint_nbr);
	free(s->bound);
	free(s->target);
	free(s->outside);
	free(s->fixed);
	coarse_free(&s->coarse);
	free(s->nx);
	free(s->ny);
	free(s->nz);
	/* rx.., x.., q belong to the solution being built */
}

/* Rest, start positions and rotations of all points into the solution. */
static void init_points(solve_state *s, drape_solution *sol,
                        const drape_solution *warm)
{
	const struct drape_bake *b = s->bake;
	s->rx = sol->rx;
	s->ry = sol->ry;
	s->rz = sol->rz;
	s->x = sol->x;
	s->y = sol->y;
	s->z = sol->z;
	s->q = sol->q;
	memcpy(s->rx, b->px, s->n * sizeof(float));
	memcpy(s->ry, b->py, s->n * sizeof(float));
	memcpy(s->rz, b->pz, s->n * sizeof(float));
	int lv = 0;
	for (size_t i = 0; i < s->n; i++) {
		while (i >= b->level_end[lv])
			lv++;
		sol->level[i] = lv;
	}
	for (size_t c = 0; c < s->c; c++) {
		const solve_constraint *sc = &s->constraints[c];
		size_t i = s->n + c;
		s->rx[i] = (float)sc->from[0];
		s->ry[i] = (float)sc->from[1];
		s->rz[i] = (float)sc->from[2];
		s->x[i] = (float)sc->to[0];
		s->y[i] = (float)sc->to[1];
		s->z[i] = (float)sc->to[2];
		memcpy(s->q + 4 * i, sc->q, 4 * sizeof(float));
		sol->level[i] = -1;
	}
	const float *sx = warm ? warm->x : s->rx, *sy = warm ? warm->y : s->ry,
	            *sz = warm ? warm->z : s->rz;
	memcpy(s->x, sx, s->n * sizeof(float));
	memcpy(s->y, sy, s->n * sizeof(float));
	memcpy(s->z, sz, s->n * sizeof(float));
	if (warm) {
		memcpy(s->q, warm->q, 4 * s->n * sizeof(float));
	} else {
		for (size_t i = 0; i < s->n; i++) {
			s->q[4 * i] = s->q[4 * i + 1] = s->q[4 * i + 2] = 0;
			s->q[4 * i + 3] = 1;
		}
	}
}

/* Point i back at rest, unturned. */
static void reset_to_rest(solve_state *s, size_t i)
{
	s->x[i] = s->rx[i];
	s->y[i] = s->ry[i];
	s->z[i] = s->rz[i];
	s->q[4 * i] = s->q[4 * i + 1] = s->q[4 * i + 2] = 0;
	s->q[4 * i + 3] = 1;
}

static void init_state(solve_state *s, drape_solver *solver,
                       const drape_edit *edit, const char *edit_name,
                       const drape_solve_options *opt)
{
	const struct drape_bake *b = solver->bake;
	memset(s, 0, sizeof *s);
	s->solver = solver;
	s->bake = b;
	s->edit = edit;
	s->edit_name = edit_name ? edit_name : "";
	s->threads = opt->threads > 0 ? opt->threads : omp_get_max_threads();
	double wd, wsurf;
	drape_edit_weights(edit, &wd, &wsurf);
	s->w_distance = (float)wd;
	s->w_surface = (float)wsurf;
	s->n = b->point_count;
	/* the coarsest level is cheap: solve it tightly, so that its error
	 * does not limit the finer levels' */
	s->coarse_tolerance = (float)(COARSE_TOLERANCE * b->rM);
	s->coarse_iterations = opt->coarse_iterations > 0
	                           ? opt->coarse_iterations
	                           : COARSE_ITERATIONS;
}

/* The solution and the per-point work arrays, once the constraints are
 * known; prev holds the positions before a V-cycle. */
static drape_status alloc_work(solve_state *s, drape_solution **sol,
                               float **prev, drape_error *err)
{
	const struct drape_bake *b = s->bake;
	s->total = s->n + s->c;
	*sol = solution_alloc(s->total);
	s->fixed = calloc(s->total, 1);
	s->outside = calloc(s->total, 1);
	s->nx = malloc(s->total * sizeof(float));
	s->ny = malloc(s->total * sizeof(float));
	s->nz = malloc(s->total * sizeof(float));
	*prev = malloc(3 * s->n * sizeof **prev);
	if (!*sol || !s->fixed || !s->outside || !s->nx || !s->ny || !s->nz ||
	    !*prev)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	(*sol)->n = s->n;
	(*sol)->components = drape_edit_components(s->edit);
	(*sol)->r_M = b->rM;
	(*sol)->bake_seed = b->seed;
	(*sol)->bake_identity = b->identity;
	(*sol)->bake_points = b->point_count;
	return DRAPE_OK;
}

/* An edit whose drags all end where they start (a key-framed drag at its
 * first frame, pins alone) moves nothing, bitwise: relaxing would move
 * points by the offset grid's interpolation error. */
static int drags_all_still(const solve_state *s)
{
	for (size_t c = 0; c < s->c; c++)
		if (memcmp(s->constraints[c].from, s->constraints[c].to,
		           sizeof s->constraints[c].from))
			return 0;
	return 1;
}

/* How many points moved more than tol in the last V-cycle, and the
 * largest move (squared). */
static size_t points_moving(const solve_state *s, const float *prev, float tol2,
                            float *moved)
{
	size_t moving = 0;
	*moved = 0;
	for (size_t i = 0; i < s->n; i++) {
		float dx = s->x[i] - prev[i], dy = s->y[i] - prev[s->n + i],
		      dz = s->z[i] - prev[2 * s->n + i];
		float d = dx * dx + dy * dy + dz * dz;
		*moved = d > *moved ? d : *moved;
		moving += d > tol2;
	}
	return moving;
}

/* V-cycles until the edit's count or until the points settle: converged
 * once all but a few points have come to rest (at a crease a handful of
 * points can keep hopping between the two sheets, see doc/solve.md, and
 * waiting for them would run every V-cycle).  Returns the count run. */
static int run_vcycles(solve_state *s, const drape_solve_options *opt,
                       int vcycles, double tol, float *prev,
                       drape_solve_report *rep)
{
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	int ran = 0;
	while (ran < vcycles) {
		memcpy(prev, s->x, s->n * sizeof *prev);
		memcpy(prev + s->n, s->y, s->n * sizeof *prev);
		memcpy(prev + 2 * s->n, s->z, s->n * sizeof *prev);
		vcycle(s, opt->single_level);
		ran++;
		refit_drag_rotations(s);
		apply_constraints(s);
		if (rep && ran <= DRAPE_MAX_HISTORY) {
			for (size_t k = 0; k < s->c * SOLVER_K; k++)
				rotation_of(s, fine, s->constraint_nbr[k],
				            ROTATION_STEPS);
			rep->history[rep->history_count++] =
			    max_constraint_error(s);
		}
		float moved;
		size_t moving =
		    points_moving(s, prev, (float)(tol * tol), &moved);
		if (rep && ran <= DRAPE_MAX_HISTORY)
			rep->moved[ran - 1] = sqrtf(moved) / s->bake->rM;
		if ((double)moving <= SETTLED_FRACTION * (double)s->free_count)
			break;
	}
	return ran;
}

static void finish_report(solve_state *s, drape_solve_report *rep, int ran,
                          double t0)
{
	solve_report_fill(s, rep);
	rep->vcycles = ran;
	rep->flow_steps = s->flow_steps;
	rep->seconds = seconds_now() - t0;
	double known = 0;
	for (int k = 0; k < DRAPE_PHASE_OTHER; k++)
		known += s->phase[k];
	s->phase[DRAPE_PHASE_OTHER] = rep->seconds - known;
	memcpy(rep->phase_seconds, s->phase, sizeof s->phase);
}

/* Constraints, binding, the start (warm or at rest, pinned outside the
 * region), and whether the edit moves anything at all. */
static drape_status set_up(solve_state *s, const drape_solution *warm,
                           drape_solution **sol, float **prev, int *still,
                           drape_error *err)
{
	drape_status st = solve_setup_constraints(s, err);
	if (!st)
		st = solve_setup_binding(s, err);
	if (!st)
		st = alloc_work(s, sol, prev, err);
	if (st)
		return st;
	init_points(s, *sol, warm);
	st = solve_setup_region(s, err);
	if (st)
		return st;
	/* outside the region nothing moves, whatever the warm start says */
	for (size_t i = 0; i < s->n; i++) {
		s->fixed[i] = s->outside[i];
		if (s->outside[i])
			reset_to_rest(s, i);
	}
	*still = drags_all_still(s);
	if (*still)
		for (size_t i = 0; i < s->total; i++)
			reset_to_rest(s, i);
	return DRAPE_OK;
}

drape_status drape_solve(drape_solver *solver, const drape_edit *edit,
                         const char *edit_name, const drape_solution *warm,
                         const drape_solve_options *opt, drape_solution **out,
                         drape_solve_report *report, drape_error *err)
{
	drape_error_clear(err);
	if (!solver || !edit || !out)
		return err_fail(err, DRAPE_E_INVALID, "no solver or edit");
	*out = NULL;
	double t0 = seconds_now();
	drape_solve_options defaults;
	if (!opt) {
		drape_solve_options_init(&defaults);
		opt = &defaults;
	}
	const struct drape_bake *b = solver->bake;
	if (warm && !solution_of_bake(warm, b))
		return err_fail(err, DRAPE_E_INVALID,
		                "the warm start comes from another bake");
	solve_state s;
	init_state(&s, solver, edit, edit_name, opt);
	double tol = (opt->tolerance > 0 ? opt->tolerance : 0.1) * b->rM;
	drape_solution *sol = NULL;
	float *prev = NULL;
	int still = 0, ran = 0;
	drape_status st = set_up(&s, warm, &sol, &prev, &still, err);
	if (st)
		goto done;
	s.phase[DRAPE_PHASE_SETUP] = seconds_now() - t0;
	int vcycles =
	    opt->vcycles > 0 ? opt->vcycles : drape_edit_vcycles(edit);
	drape_solve_report rep;
	memset(&rep, 0, sizeof rep);
	int carried = 0;
	if (!still && s.c > 0 && s.free_count > 0 && solve_flow_applies(&s)) {
		/* the flow starts from rest, whatever the warm start says */
		for (size_t i = 0; i < s.n; i++)
			reset_to_rest(&s, i);
		double t = seconds_now();
		st = solve_flow(&s, &carried, err);
		if (st)
			goto done;
		/* a flow that gave up leaves the cloth to solve from rest */
		for (size_t i = 0; !carried && i < s.n; i++)
			reset_to_rest(&s, i);
		lap(&s, DRAPE_PHASE_RELAX, &t);
	}
	if (!still && !carried && s.c > 0 && s.free_count > 0) {
		apply_constraints(&s);
		if (!warm)
			initial_rotations(&s);
		st = coarse_setup(&s, &s.coarse, err);
		if (st)
			goto done;
		ran = run_vcycles(&s, opt, vcycles, tol, prev,
		                  report ? &rep : NULL);
	}
	if (!still)
		solve_rotations(&s, solver->levels - 1, 0, s.n,
		                FINAL_ROTATION_STEPS);
	if (sol)
		sol->map_sigma = s.map_sigma;
	if (report) {
		finish_report(&s, &rep, ran, t0);
		*report = rep;
	}
done:
	free(prev);
	solve_state_free(&s);
	if (st) {
		drape_solution_free(sol);
		return st;
	}
	*out = sol;
	return DRAPE_OK;
}
