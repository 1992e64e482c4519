/* SPDX-License-Identifier: GPL-3.0-or-later */
/* State of one solve, shared by its steps (setup, relaxation, report). */
#ifndef DRAPE_SOLVE_INTERNAL_H
#define DRAPE_SOLVE_INTERNAL_H

#include "grid.h"
#include "solver_internal.h"

/* Points of each level a constraint holds: more than one, so that the
 * cloth cannot spin about a single held point. */
#define SOLVE_BOUND 3

/* A constraint after sampling sketches and snapping to the surface. */
typedef struct solve_constraint {
	double from[3], to[3];
	int is_pin;
	int sketch; /* index of the sketch it came from, or -1 */
	drape_source_pos pos;
	int32_t object;
	float q[4]; /* rotation R_c that carries the cloth from x_c to y_c */
} solve_constraint;

/* The coarsest level's as-rigid-as-possible system (solve_coarse.c). */
typedef struct coarse_system {
	size_t n;
	uint32_t *row, *col; /* symmetric spring graph, CSR */
	uint8_t *active;     /* solved: free and linked to a held point */
	double *work;        /* 7 x 3n scratch */
} coarse_system;

typedef struct solve_state {
	const drape_solver *solver;
	const struct drape_bake *bake;
	const drape_edit *edit;
	const char *edit_name;
	int threads;
	float w_distance, w_surface;
	size_t n, c, total; /* bake points, constraint points, both */
	solve_constraint *constraints;
	uint32_t
	    *constraint_nbr; /* SOLVER_K finest neighbours per constraint */
	/* Each constraint holds the SOLVE_BOUND nearest points of every level
	 * (paper: a hard constraint), so it acts on all levels:
	 * bound[(c * levels + j) * SOLVE_BOUND + k]. */
	uint32_t *bound;
	double *target;   /* 4 per point: accumulated target, weight */
	uint8_t *outside; /* per point: outside the region */
	uint8_t *fixed;   /* per point: does not move (outside or bound) */
	size_t free_count;
	float *rx, *ry, *rz; /* rest positions, all points */
	float *x, *y, *z;    /* current */
	float *nx, *ny, *nz; /* Jacobi write buffer */
	float *q;            /* rotation per point */
	uint64_t updates;
	double map_sigma;   /* for the solution (solve_flow.c); 0: r_M */
	int flow_steps;     /* steps of the region's flow taken */
	double *flow_image; /* 3 per constraint: where the flow carried its
	                       source; NULL where the cloth solved */
	double phase[DRAPE_SOLVE_PHASES]; /* seconds per phase, see drape.h */
	float coarse_tolerance;
	int coarse_iterations;
	coarse_system coarse;
} solve_state;

drape_status solve_setup_constraints(solve_state *s, drape_error *err);
drape_status solve_setup_region(solve_state *s, drape_error *err);
drape_status solve_setup_binding(solve_state *s, drape_error *err);
void solve_state_free(solve_state *s);

/* Rotations of points [a, b) from the springs of level j. */
void solve_rotations(solve_state *s, int level, size_t a, size_t b,
                     int iterations);
/* Forward-map estimate at constraint c: where the cloth carried x_c. */
void solve_constraint_image(const solve_state *s, size_t c, double out[3]);
/* |image - target| of constraint c. */
double solve_constraint_error(const solve_state *s, size_t c);
void solve_report_fill(solve_state *s, drape_solve_report *r);

/* The region's flow (solve_flow.c): whether it can carry this edit (a
 * Euclidean region holding every handle, at most 64 of them), and the
 * deformation it makes from rest.  *carried is 0 when a handle's path
 * along the surface could not be walked: then the cloth solves. */
int solve_flow_applies(const solve_state *s);
drape_status solve_flow(solve_state *s, int *carried, drape_error *err);

drape_status coarse_setup(solve_state *s, coarse_system *c, drape_error *err);
/* At most `iterations` local/global steps. */
int coarse_solve(solve_state *s, coarse_system *c, float tol, int iterations);
void coarse_free(coarse_system *c);

#endif
