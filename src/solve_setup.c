/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Turning an edit into solver input: constraints sampled and snapped onto
 * the surface, checked for contradictions, springs to every level, and
 * the region's free points. */
#include "solve_internal.h"

#include "edit_internal.h"

#include "error_internal.h"
#include "grid.h"
#include "rotation.h"
#include "vec3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* How far (in voxels) a constraint may lie from the surface. */
#define SNAP_LIMIT_VOXELS 3.0
/* Constraints closer than this (times r_M) act on the same point. */
#define SAME_POINT 0.25

static double dist3(const double *a, const double *b)
{
	double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
	return sqrt(dx * dx + dy * dy + dz * dz);
}

/* ---- sketches: two cubic B-splines sampled by arc length ----------------- */

/* Clamped uniform B-spline of degree min(3, n-1) at t in [0, 1]. */
static void bspline(const double *cp, size_t n, double t, double out[3])
{
	int p = n > 3 ? 3 : (int)n - 1;
	size_t m = n + (size_t)p + 1;            /* knots */
	double knot[EDIT_MAX_SKETCH_POINTS + 8]; /* edits limit the count */
	size_t inner = n - (size_t)p;            /* spans */
	for (size_t i = 0; i < m; i++) {
		if (i <= (size_t)p)
			knot[i] = 0;
		else if (i >= n)
			knot[i] = 1;
		else
			knot[i] = (double)(i - (size_t)p) / (double)inner;
	}
	size_t span = (size_t)p;
	while (span < n - 1 && t >= knot[span + 1])
		span++;
	double d[4][3];
	for (int k = 0; k <= p; k++)
		memcpy(d[k], cp + 3 * (span - (size_t)p + (size_t)k),
		       sizeof d[k]);
	/* de Boor */
	for (int r = 1; r <= p; r++)
		for (int k = p; k >= r; k--) {
			size_t i = span - (size_t)p + (size_t)k;
			double den =
			    knot[i + (size_t)p + 1 - (size_t)r] - knot[i];
			double a = den > 0 ? (t - knot[i]) / den : 0;
			for (int c = 0; c < 3; c++)
				d[k][c] = (1 - a) * d[k - 1][c] + a * d[k][c];
		}
	memcpy(out, d[p], 3 * sizeof *out);
}

enum { CURVE_STEPS = 512 };

/* Points at equal arc-length fractions k/(samples-1) along the curve. */
static void sample_by_arc_length(const double *cp, size_t n, int samples,
                                 double *out)
{
	double pts[CURVE_STEPS + 1][3], len[CURVE_STEPS + 1];
	len[0] = 0;
	for (int i = 0; i <= CURVE_STEPS; i++) {
		bspline(cp, n, (double)i / CURVE_STEPS, pts[i]);
		if (i)
			len[i] = len[i - 1] + dist3(pts[i], pts[i - 1]);
	}
	int seg = 0;
	for (int k = 0; k < samples; k++) {
		double want = len[CURVE_STEPS] * k / (samples - 1);
		while (seg < CURVE_STEPS - 1 && len[seg + 1] < want)
			seg++;
		double l0 = len[seg], l1 = len[seg + 1];
		double a = l1 > l0 ? (want - l0) / (l1 - l0) : 0;
		a = a < 0 ? 0 : a > 1 ? 1 : a;
		for (int c = 0; c < 3; c++)
			out[3 * k + c] =
			    (1 - a) * pts[seg][c] + a * pts[seg + 1][c];
	}
}

/* ---- snapping -------------------------------------------------------------
 */

static int snap(const offset_grid *g, const double in[3], double out[3])
{
	float p[3] = {(float)in[0], (float)in[1], (float)in[2]}, q[3];
	if (!grid_project(g, p, q))
		return 0;
	double limit = SNAP_LIMIT_VOXELS * g->voxel_size;
	double dq[3] = {q[0], q[1], q[2]};
	if (dist3(in, dq) > limit)
		return 0;
	memcpy(out, dq, sizeof dq);
	return 1;
}

static drape_status snap_error(const solve_state *s, const solve_constraint *c,
                               const char *what, const double *p,
                               drape_error *err)
{
	const struct drape_bake *b = s->bake;
	int outside = 0;
	for (int a = 0; a < 3; a++)
		outside |= p[a] < b->bounds_min[a] - b->grid.voxel_size ||
		           p[a] > b->bounds_max[a] + b->grid.voxel_size;
	return err_fail_at(
	    err, DRAPE_E_INPUT, s->edit_name, c->pos.line, c->pos.column,
	    "the %s <%g, %g, %g> is farther than %g voxels from any surface "
	    "of the bake%s",
	    what, p[0], p[1], p[2], SNAP_LIMIT_VOXELS,
	    outside ? ", outside what it holds (a scene bake cuts planes at "
	              "its box: give a larger one, --box)"
	            : "");
}

/* Constraints sorted by their exact source, target and kind, so that
 * duplicates sit side by side: O(n log n) for any number of drags. */
static int by_constraint(const void *pa, const void *pb)
{
	const solve_constraint *a = pa, *b = pb;
	for (int k = 0; k < 3; k++) {
		if (a->from[k] != b->from[k])
			return a->from[k] < b->from[k] ? -1 : 1;
		if (a->to[k] != b->to[k])
			return a->to[k] < b->to[k] ? -1 : 1;
	}
	if (a->is_pin != b->is_pin)
		return a->is_pin - b->is_pin;
	/* the first written first: the one kept names the lines */
	if (a->pos.line != b->pos.line)
		return a->pos.line < b->pos.line ? -1 : 1;
	return (a->pos.column > b->pos.column) -
	       (a->pos.column < b->pos.column);
}

static void merge_duplicates(solve_state *s)
{
	if (s->c < 2)
		return;
	qsort(s->constraints, s->c, sizeof *s->constraints, by_constraint);
	size_t kept = 1;
	for (size_t i = 1; i < s->c; i++) {
		const solve_constraint *p = &s->constraints[kept - 1],
		                       *q = &s->constraints[i];
		if (!memcmp(p->from, q->from, sizeof p->from) &&
		    !memcmp(p->to, q->to, sizeof p->to) &&
		    p->is_pin == q->is_pin)
			continue;
		s->constraints[kept++] = *q;
	}
	s->c = kept;
}

/* A constraint's source cell of side `same`, for the contradiction test. */
typedef struct source_cell {
	int64_t c[3];
	size_t i;
} source_cell;

static int by_cell(const void *pa, const void *pb)
{
	const source_cell *a = pa, *b = pb;
	for (int k = 0; k < 3; k++)
		if (a->c[k] != b->c[k])
			return a->c[k] < b->c[k] ? -1 : 1;
	return (a->i > b->i) - (a->i < b->i);
}

/* The first entry of cell c in the sorted cells, or n. */
static size_t first_in_cell(const source_cell *cells, size_t n,
                            const int64_t c[3])
{
	size_t lo = 0, hi = n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		source_cell probe = {{c[0], c[1], c[2]}, 0};
		if (by_cell(&cells[mid], &probe) < 0)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

static drape_status contradiction(const solve_state *s,
                                  const solve_constraint *p,
                                  const solve_constraint *q, drape_error *err)
{
	if (p->pos.line > q->pos.line ||
	    (p->pos.line == q->pos.line && p->pos.column > q->pos.column)) {
		const solve_constraint *t = p;
		p = q;
		q = t;
	}
	if (p->is_pin || q->is_pin) {
		const solve_constraint *pin = p->is_pin ? p : q,
		                       *other = p->is_pin ? q : p;
		return err_fail_at(err, DRAPE_E_INPUT, s->edit_name,
		                   other->pos.line, other->pos.column,
		                   "this drag moves a point that the pin at "
		                   "line %d holds in place",
		                   pin->pos.line);
	}
	return err_fail_at(err, DRAPE_E_INPUT, s->edit_name, q->pos.line,
	                   q->pos.column,
	                   "the same point is dragged to two places (also at "
	                   "line %d)",
	                   p->pos.line);
}

/* Contradictions: one point, two destinations.  Sources in cells of the
 * test's distance: only constraints in neighbouring cells are compared,
 * so the test is O(n log n) rather than over every pair. */
static drape_status find_contradiction(const solve_state *s, drape_error *err)
{
	double same = SAME_POINT * s->bake->rM;
	size_t n = s->c;
	if (n < 2)
		return DRAPE_OK;
	source_cell *cells = malloc(n * sizeof *cells);
	if (!cells)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	for (size_t i = 0; i < n; i++) {
		for (int k = 0; k < 3; k++)
			cells[i].c[k] =
			    (int64_t)floor(s->constraints[i].from[k] / same);
		cells[i].i = i;
	}
	qsort(cells, n, sizeof *cells, by_cell);
	drape_status st = DRAPE_OK;
	for (size_t a = 0; a < n && !st; a++) {
		const solve_constraint *p = &s->constraints[cells[a].i];
		for (int d = 0; d < 27 && !st; d++) {
			int64_t c[3] = {cells[a].c[0] + d % 3 - 1,
			                cells[a].c[1] + (d / 3) % 3 - 1,
			                cells[a].c[2] + d / 9 - 1};
			for (size_t b = first_in_cell(cells, n, c);
			     b < n && cells[b].c[0] == c[0] &&
			     cells[b].c[1] == c[1] && cells[b].c[2] == c[2];
			     b++) {
				if (cells[b].i <= cells[a].i)
					continue;
				const solve_constraint *q =
				    &s->constraints[cells[b].i];
				if (p->sketch >= 0 && p->sketch == q->sketch)
					continue;
				if (dist3(p->from, q->from) >= same ||
				    dist3(p->to, q->to) < same)
					continue;
				st = contradiction(s, p, q, err);
				break;
			}
		}
	}
	free(cells);
	return st;
}

drape_status solve_setup_constraints(solve_state *s, drape_error *err)
{
	const drape_edit *e = s->edit;
	size_t nc = drape_edit_constraint_count(e);
	for (size_t i = 0; i < drape_edit_sketch_count(e); i++)
		nc += (size_t)drape_edit_sketch(e, i)->samples;
	s->constraints = calloc(nc ? nc : 1, sizeof *s->constraints);
	if (!s->constraints)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	size_t k = 0;
	for (size_t i = 0; i < drape_edit_constraint_count(e); i++, k++) {
		const drape_constraint *c = drape_edit_constraint(e, i);
		solve_constraint *o = &s->constraints[k];
		memcpy(o->from, c->from, sizeof o->from);
		memcpy(o->to, c->to, sizeof o->to);
		o->is_pin = c->kind == DRAPE_PIN;
		o->sketch = -1;
		o->pos = c->pos;
	}
	for (size_t i = 0; i < drape_edit_sketch_count(e); i++) {
		const drape_sketch *sk = drape_edit_sketch(e, i);
		double *a = malloc(6 * (size_t)sk->samples * sizeof *a);
		if (!a)
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		double *b = a + 3 * sk->samples;
		sample_by_arc_length(sk->from, sk->from_count, sk->samples, a);
		sample_by_arc_length(sk->to, sk->to_count, sk->samples, b);
		for (int t = 0; t < sk->samples; t++, k++) {
			solve_constraint *o = &s->constraints[k];
			memcpy(o->from, a + 3 * t, sizeof o->from);
			memcpy(o->to, b + 3 * t, sizeof o->to);
			o->sketch = (int)i;
			o->pos = sk->pos;
		}
		free(a);
	}
	s->c = k;

	const offset_grid *g = &s->bake->grid;
	for (size_t i = 0; i < s->c; i++) {
		solve_constraint *c = &s->constraints[i];
		const char *kind = c->is_pin        ? "pin"
		                   : c->sketch >= 0 ? "sketch's source curve"
		                                    : "drag's source";
		double snapped[3];
		if (!snap(g, c->from, snapped))
			return snap_error(s, c, kind, c->from, err);
		memcpy(c->from, snapped, sizeof snapped);
		if (c->is_pin) {
			memcpy(c->to, snapped, sizeof snapped);
		} else {
			if (!snap(g, c->to, snapped))
				return snap_error(s, c,
				                  c->sketch >= 0
				                      ? "sketch's target curve"
				                      : "drag's target",
				                  c->to, err);
			memcpy(c->to, snapped, sizeof snapped);
		}
		/* the constraint belongs to the object of its nearest point */
		uint32_t id;
		const solver_level *fine =
		    &s->solver->level[s->solver->levels - 1];
		if (knn_query(&fine->index, c->from, 1, UINT32_MAX, -1, &id,
		              NULL))
			c->object = s->bake->object[id];
	}

	/* identical constraints (a drag written twice, a sketch sample on a
	 * drag) are one: the solve would average them to the same target */
	merge_duplicates(s);
	return find_contradiction(s, err);
}

/* ---- binding constraints to the points of every level ------------------ */

/* Points whose normals are averaged for a constraint's surface normal:
 * enough to span several triangles of a tessellated curved surface (the
 * face normal alone is off by half the facet angle), few enough to stay
 * on one side of a nearby edge. */
#define NORMAL_POINTS 48

/* The eigenvector of the symmetric 3x3 matrix c (row-major) with the
 * smallest eigenvalue, by the closed-form eigenvalues and a cross
 * product of two rows of c - l I.  Returns 0 when degenerate. */
static int smallest_eigenvector(const double c[9], double v[3])
{
	double p1 = c[1] * c[1] + c[2] * c[2] + c[5] * c[5];
	double q = (c[0] + c[4] + c[8]) / 3;
	double p2 = (c[0] - q) * (c[0] - q) + (c[4] - q) * (c[4] - q) +
	            (c[8] - q) * (c[8] - q) + 2 * p1;
	double p = sqrt(p2 / 6);
	if (!(p > 0))
		return 0;
	double b[9];
	for (int k = 0; k < 9; k++)
		b[k] = (c[k] - (k % 4 == 0 ? q : 0)) / p;
	double r = 0.5 * (b[0] * (b[4] * b[8] - b[5] * b[7]) -
	                  b[1] * (b[3] * b[8] - b[5] * b[6]) +
	                  b[2] * (b[3] * b[7] - b[4] * b[6]));
	r = r < -1 ? -1 : r > 1 ? 1 : r;
	double phi = acos(r) / 3;
	double l = q + 2 * p * cos(phi + 2 * M_PI / 3); /* the smallest */
	double m[9];
	for (int k = 0; k < 9; k++)
		m[k] = c[k] - (k % 4 == 0 ? l : 0);
	/* the null vector: the largest cross product of two rows */
	double best = 0;
	for (int i = 0; i < 3; i++) {
		const double *a = m + 3 * i, *d = m + 3 * ((i + 1) % 3);
		double x[3] = {a[1] * d[2] - a[2] * d[1],
		               a[2] * d[0] - a[0] * d[2],
		               a[0] * d[1] - a[1] * d[0]};
		double n2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
		if (n2 > best) {
			best = n2;
			for (int k = 0; k < 3; k++)
				v[k] = x[k];
		}
	}
	if (!(best > 0))
		return 0;
	for (int k = 0; k < 3; k++)
		v[k] /= sqrt(best);
	return 1;
}

/*
 * Surface normal near p: the normal of the plane fitted to the nearest
 * finest points (smooth across the facets of a tessellated curved
 * surface, where a face normal is off by half the facet angle),
 * oriented like their face normals; their average where the fit is
 * degenerate.
 */
static void normal_near(const solve_state *s, const double p[3], double n[3])
{
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	const struct drape_bake *b = s->bake;
	uint32_t ids[NORMAL_POINTS];
	double d2[NORMAL_POINTS];
	size_t got =
	    knn_query(&fine->index, p, NORMAL_POINTS, UINT32_MAX, -1, ids, d2);
	double face[3] = {0, 0, 0}, mean[3] = {0, 0, 0}, cov[9] = {0};
	for (size_t k = 0; k < got; k++) {
		double m[3] = {b->nx[ids[k]], b->ny[ids[k]], b->nz[ids[k]]};
		double sign =
		    k && m[0] * face[0] + m[1] * face[1] + m[2] * face[2] < 0
		        ? -1
		        : 1;
		for (int a = 0; a < 3; a++)
			face[a] += sign * m[a];
		mean[0] += b->px[ids[k]];
		mean[1] += b->py[ids[k]];
		mean[2] += b->pz[ids[k]];
	}
	for (int a = 0; a < 3; a++)
		mean[a] /= got ? (double)got : 1;
	for (size_t k = 0; k < got; k++) {
		double d[3] = {b->px[ids[k]] - mean[0], b->py[ids[k]] - mean[1],
		               b->pz[ids[k]] - mean[2]};
		for (int u = 0; u < 3; u++)
			for (int v = 0; v < 3; v++)
				cov[3 * u + v] += d[u] * d[v];
	}
	double fit[3];
	if (got >= 3 && smallest_eigenvector(cov, fit)) {
		double sign =
		    fit[0] * face[0] + fit[1] * face[1] + fit[2] * face[2] < 0
		        ? -1
		        : 1;
		for (int a = 0; a < 3; a++)
			n[a] = sign * fit[a];
		return;
	}
	double len =
	    sqrt(face[0] * face[0] + face[1] * face[1] + face[2] * face[2]);
	for (int a = 0; a < 3; a++)
		n[a] = len > 0 ? face[a] / len : (a == 2);
}

/* v minus its component along unit n, normalised; 0 if too short. */
static int tangent(const double v[3], const double n[3], double t[3])
{
	double d = vec3_dot(v, n);
	for (int a = 0; a < 3; a++)
		t[a] = v[a] - d * n[a];
	double len = sqrt(vec3_dot(t, t));
	if (!(len > 1e-9 * sqrt(vec3_dot(v, v))) || !(len > 0))
		return 0;
	for (int a = 0; a < 3; a++)
		t[a] /= len;
	return 1;
}

/*
 * R_c carries the cloth's frame at x_c to y_c without twist: the
 * departure direction (towards y_c, in the tangent plane at x_c) goes
 * to the arrival direction (in the tangent plane at y_c), and the
 * normal to the normal.  It is the parallel transport along the drag
 * for a plane, a sphere's great circle, or over a box edge; a single
 * drag then moves the cloth rigidly instead of leaving it free to spin
 * about the held point.
 */
static void drag_rotation(const solve_state *s, solve_constraint *c)
{
	c->q[0] = c->q[1] = c->q[2] = 0;
	c->q[3] = 1;
	if (c->is_pin)
		return;
	double v[3] = {c->to[0] - c->from[0], c->to[1] - c->from[1],
	               c->to[2] - c->from[2]};
	double nx[3], ny[3], a[3], b[3];
	normal_near(s, c->from, nx);
	normal_near(s, c->to, ny);
	if (!tangent(v, nx, a) || !tangent(v, ny, b))
		return;
	/* sign of the arrival normal: the one the departure normal
	 * turns into when a turns into b by the shortest rotation */
	double axis[3], tn[3];
	vec3_cross(a, b, axis);
	double sn = sqrt(vec3_dot(axis, axis)), cs = vec3_dot(a, b);
	if (sn > 1e-12) {
		for (int k = 0; k < 3; k++)
			axis[k] /= sn;
		double kxn[3];
		vec3_cross(axis, nx, kxn);
		double kd = vec3_dot(axis, nx);
		for (int k = 0; k < 3; k++)
			tn[k] =
			    nx[k] * cs + kxn[k] * sn + axis[k] * kd * (1 - cs);
	} else {
		memcpy(tn, nx, sizeof tn);
	}
	if (vec3_dot(tn, ny) < 0)
		for (int k = 0; k < 3; k++)
			ny[k] = -ny[k];
	/* frames (a, n, a x n) -> (b, n', b x n'), n' = ny made normal
	 * to b */
	double nyo[3];
	if (!tangent(ny, b, nyo))
		return;
	double fx[3][3], fy[3][3];
	memcpy(fx[0], a, sizeof a);
	memcpy(fx[1], nx, sizeof nx);
	vec3_cross(a, nx, fx[2]);
	memcpy(fy[0], b, sizeof b);
	memcpy(fy[1], nyo, sizeof nyo);
	vec3_cross(b, nyo, fy[2]);
	float r[9];
	for (int u = 0; u < 3; u++)
		for (int w = 0; w < 3; w++)
			r[3 * u + w] =
			    (float)(fy[0][u] * fx[0][w] + fy[1][u] * fx[1][w] +
			            fy[2][u] * fx[2][w]);
	quat_extract_rotation(r, c->q, 64);
}

drape_status solve_setup_binding(solve_state *s, drape_error *err)
{
	int levels = s->solver->levels;
	size_t c_alloc = s->c ? s->c : 1;
	s->constraint_nbr =
	    malloc(c_alloc * SOLVER_K * sizeof *s->constraint_nbr);
	s->bound =
	    malloc(c_alloc * (size_t)levels * SOLVE_BOUND * sizeof *s->bound);
	s->target = calloc(4 * s->n, sizeof *s->target);
	if (!s->constraint_nbr || !s->bound || !s->target)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	for (size_t c = 0; c < s->c; c++) {
		solve_constraint *sc = &s->constraints[c];
		drag_rotation(s, sc);
		for (int j = 0; j < levels; j++) {
			const solver_level *l = &s->solver->level[j];
			uint32_t ids[SOLVER_K];
			size_t k = j == levels - 1 ? SOLVER_K : SOLVE_BOUND;
			size_t got =
			    knn_query(&l->index, sc->from, k, UINT32_MAX,
			              sc->object, ids, NULL);
			if (!got)
				got = knn_query(&l->index, sc->from, k,
				                UINT32_MAX, -1, ids, NULL);
			uint32_t *bound =
			    s->bound +
			    (c * (size_t)levels + (size_t)j) * SOLVE_BOUND;
			for (size_t q = 0; q < SOLVE_BOUND; q++)
				bound[q] = ids[q < got ? q : 0];
			if (j == levels - 1)
				for (size_t q = 0; q < SOLVER_K; q++)
					s->constraint_nbr[c * SOLVER_K + q] =
					    ids[q < got ? q : 0];
		}
	}
	return DRAPE_OK;
}

/* ---- the region of influence
 * -------------------------------------------- */

typedef struct heap_item {
	double d;
	uint32_t id;
} heap_item;

static void heap_push(heap_item *h, size_t *n, heap_item it)
{
	size_t i = (*n)++;
	while (i > 0) {
		size_t p = (i - 1) / 2;
		if (h[p].d < it.d || (h[p].d == it.d && h[p].id <= it.id))
			break;
		h[i] = h[p];
		i = p;
	}
	h[i] = it;
}

static heap_item heap_pop(heap_item *h, size_t *n)
{
	heap_item top = h[0], last = h[--(*n)];
	size_t i = 0;
	for (;;) {
		size_t l = 2 * i + 1, r = l + 1, m = i;
		heap_item best = last;
		if (l < *n && (h[l].d < best.d ||
		               (h[l].d == best.d && h[l].id < best.id))) {
			m = l;
			best = h[l];
		}
		if (r < *n && (h[r].d < best.d ||
		               (h[r].d == best.d && h[r].id < best.id)))
			m = r;
		if (m == i)
			break;
		h[i] = h[m];
		i = m;
	}
	if (*n)
		h[i] = last;
	return top;
}

/* Geodesic distance along the finest springs from the region's centre.
 */
static drape_status geodesic_inside(solve_state *s, const drape_region *r,
                                    drape_error *err)
{
	const solver_level *l = &s->solver->level[s->solver->levels - 1];
	size_t n = s->n;
	double *dist = malloc(n * sizeof *dist);
	heap_item *h = malloc((n * SOLVER_K + 1) * sizeof *h);
	if (!dist || !h) {
		free(dist);
		free(h);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	for (size_t i = 0; i < n; i++)
		dist[i] = INFINITY;
	uint32_t start;
	double d2;
	size_t hn = 0;
	if (knn_query(&l->index, r->center, 1, UINT32_MAX, -1, &start, &d2)) {
		dist[start] = sqrt(d2);
		heap_push(h, &hn, (heap_item){dist[start], start});
	}
	while (hn) {
		heap_item it = heap_pop(h, &hn);
		if (it.d > dist[it.id] || it.d >= r->radius)
			continue;
		for (int k = 0; k < SOLVER_K; k++) {
			uint32_t m = l->nbr[(size_t)it.id * SOLVER_K + k];
			double nd =
			    it.d + l->rest[(size_t)it.id * SOLVER_K + k];
			if (m != it.id && nd < dist[m]) {
				dist[m] = nd;
				heap_push(h, &hn, (heap_item){nd, m});
			}
		}
	}
	for (size_t i = 0; i < n; i++)
		s->outside[i] = !(dist[i] < r->radius);
	free(dist);
	free(h);
	return DRAPE_OK;
}

drape_status solve_setup_region(solve_state *s, drape_error *err)
{
	const drape_region *r = drape_edit_region(s->edit);
	if (!r) {
		s->free_count = s->n;
		return DRAPE_OK;
	}
	if (r->geodesic) {
		drape_status st = geodesic_inside(s, r, err);
		if (st)
			return st;
	} else {
		for (size_t i = 0; i < s->n; i++) {
			double p[3] = {s->rx[i], s->ry[i], s->rz[i]};
			s->outside[i] = !(dist3(p, r->center) < r->radius);
		}
	}
	s->free_count = 0;
	for (size_t i = 0; i < s->n; i++)
		s->free_count += !s->outside[i];
	if (s->free_count == 0)
		return err_fail_at(err, DRAPE_E_INPUT, s->edit_name,
		                   r->pos.line, r->pos.column,
		                   "the region contains no deformation point "
		                   "(radius %g; the finest spacing is %g)",
		                   r->radius, s->bake->rM);
	for (size_t c = 0; c < s->c; c++) {
		const solve_constraint *sc = &s->constraints[c];
		if (sc->is_pin)
			continue;
		uint32_t id;
		const solver_level *fine =
		    &s->solver->level[s->solver->levels - 1];
		if (knn_query(&fine->index, sc->from, 1, UINT32_MAX, -1, &id,
		              NULL) &&
		    s->outside[id])
			return err_fail_at(
			    err, DRAPE_E_INPUT, s->edit_name, sc->pos.line,
			    sc->pos.column,
			    "this drag starts outside the region "
			    "given at line %d, where nothing may "
			    "move",
			    r->pos.line);
	}
	return DRAPE_OK;
}
