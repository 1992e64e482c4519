/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The region's flow: how a block with a region deforms the cloth.
 *
 * A cloth of springs folds where a long drag must compress it, since a fold
 * keeps every spring's length and a compression does not; so inside a
 * region the points are not relaxed but carried.  The handles walk their
 * paths along the surface from source to target in small steps, and at
 * each step every point of the region moves by a smooth field that equals
 * each handle's step at the handle and vanishes, with its slope, on the
 * region's sphere.  A step whose field has a slope below FLOW_SLOPE between
 * neighbouring points (checked on the finest springs; the step is split
 * until it does) keeps their order, and so does a sequence of such steps:
 * the cloth cannot fold, and a point at a drag's source follows the handle
 * to its target.  See doc/solve.md for what this replaced and the figures.
 *
 * The field at p, with surface normal n_p:
 *
 *     u(p) = sum_j W_j(p) phi_j(p) T_j(n_p) v_j / sum_j W_j(p)
 *
 *   phi_j  handle j's bump (bump_from), 1 at the handle, 0 on the sphere
 *   W_j    (|p - a_j|^2 + eps^2)^-1, Shepard weights about handle j at a_j
 *          (the square of this pinches the cloth between a drag and a pin
 *          into a steep band, and a stretch there too steep to map)
 *   T_j    the smallest rotation from the handle's normal to n_p, so that
 *          a handle climbing a wall pulls the floor behind it to the wall
 *   v_j    solved so that u(a_i) = delta_i, the step of every handle
 *
 * Every loop over points is independent per point and in a fixed order,
 * and the one reduction is a maximum: the same bytes for any thread count.
 */
#include "solve_internal.h"

#include "error_internal.h"
#include "grid.h"
#include "knn.h"
#include "vec3.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

/* Handles the dense system takes; more go to the cloth. */
#define FLOW_MAX_HANDLES 64
/* Largest change of one step's field per unit of distance between two
 * neighbouring points: below 1 a step cannot swap them. */
#define FLOW_SLOPE 0.5
/* The nearest springs of each point on which a step's slope is checked
 * (a smooth field's slope shows on the nearest as on all). */
#define FLOW_SLOPE_SPRINGS 6
/* Most pieces one step is split into. */
#define FLOW_MAX_SPLIT 32
/* Paths whose bump falls below this (they pass the region's sphere) go to
 * the cloth: the field there would need to be steep. */
#define FLOW_MIN_BUMP 0.02
/* Handles move at most FLOW_STEPS steps, of at least FLOW_STEP_VOXELS. */
#define FLOW_STEPS 4
#define FLOW_STEP_VOXELS 1.0
/* The longest hop along the surface, in voxels: one hop and its
 * projection are exact on a plane and within a small fraction of a voxel
 * on a curve of a few voxels' radius. */
#define FLOW_HOP_VOXELS 1.0
/* Hops where the surface is flat are up to this many times longer (one
 * hop and its projection are exact on a plane); a hop whose normal turns
 * more than acos(FLOW_TURN) (6 degrees), or that the surface blocks, is
 * taken again, short. */
#define FLOW_LONG_HOPS 32.0
#define FLOW_TURN 0.9945
/* Steps at most that put the handles' sources onto their targets. */
#define FLOW_SETTLE_STEPS 8
/* The nearest points over all objects looked at where two objects meet
 * (the springs keep to one object). */
#define FLOW_LINKS 8
#define NONE UINT32_MAX

typedef struct path {
	size_t count, cap;
	double *p; /* 3 per vertex */
	double *s; /* arc length at each vertex */
} path;

typedef struct flow {
	solve_state *s;
	size_t m; /* handles: the constraints */
	path *paths;
	double center[3], inv_r2, radius2, eps2;
	double min_pair2; /* pairs closer than this skip the slope check */
	/* a step that 32 pieces do not make gentle (the surface folds the
	 * field: two sheets crossing, a wedge the handle cannot pull the
	 * cloth through): the cloth solves instead */
	int stuck;
	/* this step's handles: place, normal, step, solved coefficient */
	double *a, *an, *delta, *v;
	/* where the flow has carried each handle's source, its nearest bake
	 * point */
	double *hp, *hn;
	uint32_t *hnear;
	double *mat; /* 3m x 3m, row-major */
	/* the points that move: inside the region */
	size_t count;
	uint32_t *id;
	uint32_t *slot; /* per bake point: its index in id, or NONE */
	uint32_t *near; /* per moving point: the bake point nearest it */
	/* per bake point: another object's points lie within the normal's
	 * bell (where a ball stands on a floor); NULL for one object */
	uint8_t *mixed;
	float *nrm; /* 3 per moving point: its normal (locate) */
	float *u;   /* 3 per moving point */
} flow;

static double bump(const flow *f, const double p[3])
{
	double d[3] = {p[0] - f->center[0], p[1] - f->center[1],
	               p[2] - f->center[2]};
	double t = 1 - vec3_dot(d, d) * f->inv_r2;
	return t > 0 ? t * t : 0;
}

/*
 * Handle a's bump at p: (1 - t^2)^2, t the distance from a to p over the
 * distance from a to the region's sphere in p's direction.  It is 1 at the
 * handle, so no point outruns it; 0 with its slope on the sphere, so the
 * region's edge is seamless; and it falls over the whole way to the edge
 * in every direction, so the compression ahead of a handle and the
 * stretch behind it spread over all of the room there is.
 */
static double bump_from(const flow *f, const double a[3], const double p[3])
{
	double d[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
	double r2 = vec3_dot(d, d);
	if (!(r2 > 0))
		return 1;
	double r = sqrt(r2), ac[3] = {a[0] - f->center[0], a[1] - f->center[1],
	                              a[2] - f->center[2]};
	double b = vec3_dot(d, ac) / r, c = vec3_dot(ac, ac) - f->radius2;
	if (!(c < 0))
		return 0;
	double t = r / (-b + sqrt(b * b - c));
	if (!(t < 1))
		return 0;
	double u = 1 - t * t;
	return u * u;
}

/* v carried by the smallest rotation that takes unit a to unit b; 0 where
 * the normals face apart (the other side of a thin wall: no pull). */
static int transport(const double a[3], const double b[3], const double v[3],
                     double out[3])
{
	double c = vec3_dot(a, b);
	if (!(c > -0.3))
		return 0;
	double k[3], kv[3];
	vec3_cross(a, b, k);
	vec3_cross(k, v, kv);
	double kd = vec3_dot(k, v) / (1 + c);
	for (int e = 0; e < 3; e++)
		out[e] = c * v[e] + kv[e] + kd * k[e];
	return 1;
}

/* p onto the surface (two lookups where the grid sees a crease); 0 past
 * the band, where p is left as it is. */
static int onto_surface(const offset_grid *g, double p[3])
{
	float q[3] = {(float)p[0], (float)p[1], (float)p[2]}, c[3];
	if (!grid_project(g, q, c))
		return 0;
	for (int a = 0; a < 3; a++)
		p[a] = c[a];
	return 1;
}

/* Adds bake point j's normal to n, weighted by the bell (1 - r^2 / (3 h)^2)^3
 * at squared distance d2 (inv = 1 / (3 h)^2): a Gaussian of width h, cut
 * off. */
static void add_bell(const struct drape_bake *b, uint32_t j, double d2,
                     double inv, double n[3])
{
	double t = 1 - d2 * inv;
	if (t > 0) {
		double w = t * t * t;
		n[0] += w * b->nx[j];
		n[1] += w * b->ny[j];
		n[2] += w * b->nz[j];
	}
}

/* n normalised; where the bell held nothing, bake point at's own normal. */
static void finish_normal(const struct drape_bake *b, uint32_t at, double n[3])
{
	if (vec3_normalize(n))
		return;
	n[0] = b->nx[at];
	n[1] = b->ny[at];
	n[2] = b->nz[at];
	if (!vec3_normalize(n))
		n[0] = n[1] = 0, n[2] = 1;
}

/* The normal's bell over the nearest points of every object, where two
 * meet: so it turns from the floor's to the ball's over the bell's width,
 * as across one object's crease. */
static void mixed_normal(const flow *f, const double p[3], double inv,
                         double n[3])
{
	const solve_state *s = f->s;
	const struct drape_bake *b = s->bake;
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	uint32_t ids[SOLVER_K];
	double d2[SOLVER_K];
	size_t got =
	    knn_query(&fine->index, p, SOLVER_K, UINT32_MAX, -1, ids, d2);
	n[0] = n[1] = n[2] = 0;
	for (size_t k = 0; k < got; k++)
		add_bell(b, ids[k], d2[k], inv, n);
	if (got)
		finish_normal(b, ids[0], n);
}

/*
 * Where p is: the bake point nearest it, found by walking the finest
 * springs from *id (a point moves about a spacing per hop, so a step or
 * two finds it), and the surface normal there: the bake's normals of that
 * point and its springs, weighted by a bell three voxels (or three point
 * spacings, where the points are sparser) wide about p.  Smooth, so the
 * field is; and across a sharp crease it turns over the width where the
 * offset grid rounds the crease off, as the surface that the projection
 * sees does (a normal that flips from floor to wall at once sends the
 * points at the crease every which way).  One scan of the springs finds
 * both.
 */
static void locate_from(const flow *f, uint32_t *id, const double p[3],
                        double n[3], int searched)
{
	const solve_state *s = f->s;
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	const struct drape_bake *b = s->bake;
	double h = b->grid.voxel_size > b->rM ? b->grid.voxel_size : b->rM,
	       inv = 1 / (9 * h * h);
	uint32_t at = *id;
	double d0[3] = {b->px[at] - p[0], b->py[at] - p[1], b->pz[at] - p[2]};
	double best = vec3_dot(d0, d0), d2[SOLVER_K];
	const uint32_t *nb = fine->nbr + (size_t)at * SOLVER_K;
	for (int walk = 0; walk < 64; walk++) {
		/* the distances first, in a loop the compiler can vectorise;
		 * the last round's are the bell's */
		for (int k = 0; k < SOLVER_K; k++) {
			uint32_t j = nb[k];
			double dx = b->px[j] - p[0], dy = b->py[j] - p[1],
			       dz = b->pz[j] - p[2];
			d2[k] = dx * dx + dy * dy + dz * dz;
		}
		uint32_t next = at;
		for (int k = 0; k < SOLVER_K; k++)
			if (d2[k] < best || (d2[k] == best && nb[k] < next)) {
				best = d2[k];
				next = nb[k];
			}
		if (next == at)
			break;
		at = next;
		nb = fine->nbr + (size_t)at * SOLVER_K;
	}
	/* the springs stay on one object: a point carried across to another
	 * (from a floor onto a ball standing on it) is found among all */
	if (best > 4 * b->rM * b->rM && !searched) {
		uint32_t other = at;
		double d2o = best;
		knn_query(&fine->index, p, 1, UINT32_MAX, -1, &other, &d2o);
		if (d2o < best) {
			*id = other;
			locate_from(f, id, p, n, 1);
			return;
		}
	}
	*id = at;
	if (f->mixed && f->mixed[at]) {
		mixed_normal(f, p, inv, n);
		return;
	}
	n[0] = n[1] = n[2] = 0;
	add_bell(b, at, best, inv, n);
	for (int k = 0; k < SOLVER_K; k++)
		if (nb[k] != at)
			add_bell(b, nb[k], d2[k], inv, n);
	finish_normal(b, at, n);
}

static void locate(const flow *f, uint32_t *id, const double p[3], double n[3])
{
	locate_from(f, id, p, n, 0);
}

/* Where a hop along dir from p lands on the surface; 1 if the surface let
 * it go at least half the way.  A hop out of the band (past an open edge,
 * or through a thin wall) is blocked: the flow keeps its points on the
 * surface, so cloth pushed over an open edge gathers at the edge. */
static int hop_to(const offset_grid *g, const double p[3], const double dir[3],
                  double len, double out[3])
{
	for (int a = 0; a < 3; a++)
		out[a] = p[a] + len * dir[a];
	if (!onto_surface(g, out)) {
		memcpy(out, p, 3 * sizeof *out);
		return 0;
	}
	double d[3] = {out[0] - p[0], out[1] - p[1], out[2] - p[2]};
	return vec3_dot(d, d) >= 0.25 * len * len;
}

/*
 * Moves p (nearest bake point *near, normal n) along the surface by u:
 * hops put back onto the surface and turned into the new tangent plane, so
 * the move follows a sphere's curve or a cove's.  Hops are long where the
 * surface is flat and a voxel where it turns (a hop whose normal turns by
 * more than FLOW_TURN is taken again, short).  A hop the surface blocks
 * has met a crease: at a concave one (floor into wall) the surface goes on
 * along the normal, at a convex one (over a box's edge) against it, and
 * the hop turns there.  *near and n follow p.
 */
static void surface_move(const flow *f, double p[3], uint32_t *near,
                         double n[3], const double u[3])
{
	const solve_state *s = f->s;
	const offset_grid *g = &s->bake->grid;
	double hop = FLOW_HOP_VOXELS * g->voxel_size, dir[3], raw[3];
	double un = vec3_dot(u, n), ul = sqrt(vec3_dot(u, u));
	for (int a = 0; a < 3; a++) {
		dir[a] = u[a] - un * n[a];
		raw[a] = ul > 0 ? u[a] / ul : 0;
	}
	double dl = sqrt(vec3_dot(dir, dir));
	if (!(ul > 0))
		return;
	/* along the normal: at a concave crease, where the sheet ahead
	 * rises from the one the point is on, the move starts out of it */
	if (!(dl > 0.05 * ul))
		memcpy(dir, raw, sizeof dir);
	else
		for (int a = 0; a < 3; a++)
			dir[a] /= dl;
	/* the whole length: a step that reaches over a crease points out
	 * of the tangent plane it starts in, and goes that far round it */
	double left = ul, reach = FLOW_LONG_HOPS * hop;
	for (int it = 0; left > 0 && it < 256; it++) {
		double len = left < reach ? left : reach, to[3], from[3], m[3];
		uint32_t at = *near;
		memcpy(from, p, sizeof from);
		int blocked = !hop_to(g, p, dir, len, to);
		if (!blocked) {
			locate(f, &at, to, m);
			if (len > hop && vec3_dot(m, n) < FLOW_TURN) {
				reach = hop; /* the surface turns: short hops */
				continue;
			}
		} else if (len > hop) {
			reach = hop;
			continue;
		} else {
			/* blocked: on from where it stopped, the way the move
			 * points in space, or along or against the normal, a
			 * longer hop each time (inside a crease's corner the
			 * grid rounds the surface off over a voxel or two) */
			double neg[3] = {-n[0], -n[1], -n[2]};
			const double *way[3] = {raw, n, neg};
			int found = 0;
			memcpy(from, to, sizeof from);
			for (double l = len; !found && l <= 4 * hop; l *= 2)
				for (int w = 0; w < 3 && !found; w++)
					if (hop_to(g, from, way[w], l, to)) {
						found = 1;
						len = l;
					}
			if (!found)
				memcpy(to, from, sizeof to);
			locate(f, &at, to, m);
			if (!found) {
				memcpy(p, to, sizeof to);
				*near = at;
				memcpy(n, m, sizeof m);
				return;
			}
		}
		double d[3] = {to[0] - from[0], to[1] - from[1],
		               to[2] - from[2]};
		/* past the turn, where the surface is flat again, the hops
		 * grow back */
		if (!blocked && reach < FLOW_LONG_HOPS * hop &&
		    vec3_dot(m, n) >= FLOW_TURN)
			reach *= 2;
		memcpy(p, to, sizeof to);
		memcpy(n, m, sizeof m);
		*near = at;
		left -= len;
		/* on in the direction travelled, in the new tangent plane */
		double dn = vec3_dot(d, n), t[3];
		for (int a = 0; a < 3; a++)
			t[a] = d[a] - dn * n[a];
		double tl = sqrt(vec3_dot(t, t));
		if (tl > 0.1 * len)
			for (int a = 0; a < 3; a++)
				dir[a] = t[a] / tl;
	}
}

static int path_push(path *pa, const double p[3])
{
	if (pa->count == pa->cap) {
		size_t cap = pa->cap ? 2 * pa->cap : 64;
		double *np = realloc(pa->p, 3 * cap * sizeof *np);
		if (np)
			pa->p = np;
		double *ns = realloc(pa->s, cap * sizeof *ns);
		if (ns)
			pa->s = ns;
		if (!np || !ns)
			return 0;
		pa->cap = cap;
	}
	size_t k = pa->count++;
	memcpy(pa->p + 3 * k, p, 3 * sizeof *p);
	double d = 0;
	if (k) {
		double e[3] = {p[0] - pa->p[3 * k - 3], p[1] - pa->p[3 * k - 2],
		               p[2] - pa->p[3 * k - 1]};
		d = pa->s[k - 1] + sqrt(vec3_dot(e, e));
	}
	pa->s[k] = d;
	return 1;
}

/* The finest point nearest p (a knn query). */
static uint32_t nearest_point(const solve_state *s, const double p[3])
{
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	uint32_t id = 0;
	knn_query(&fine->index, p, 1, UINT32_MAX, -1, &id, NULL);
	return id;
}

/*
 * The handle's path: from the source, steps of a voxel along the surface
 * towards the target (the direction to it, in the tangent plane), each put
 * back onto the surface.  So a drag from a floor to a wall runs along the
 * floor, over the crease and up the wall.  *fail when the walk stalls (the
 * target is not reached by going towards it); 0 when out of memory.
 */
static int walk(const flow *f, const solve_constraint *c, path *pa, int *fail)
{
	const solve_state *s = f->s;
	const offset_grid *g = &s->bake->grid;
	double h = g->voxel_size, p[3], n[3];
	memcpy(p, c->from, sizeof p);
	uint32_t id = nearest_point(s, p);
	locate(f, &id, p, n);
	if (!path_push(pa, p))
		return 0;
	double e0[3] = {c->to[0] - p[0], c->to[1] - p[1], c->to[2] - p[2]};
	double best = sqrt(vec3_dot(e0, e0));
	size_t since_best = 0, steps = (size_t)(16 * best / h) + 256;
	for (size_t it = 0; it < steps; it++) {
		double d[3] = {c->to[0] - p[0], c->to[1] - p[1],
		               c->to[2] - p[2]};
		double dist = sqrt(vec3_dot(d, d));
		if (dist <= h)
			return path_push(pa, c->to);
		double dn = vec3_dot(d, n), t[3];
		for (int a = 0; a < 3; a++)
			t[a] = d[a] - dn * n[a];
		double len = sqrt(vec3_dot(t, t));
		if (len > 1e-3 * dist) {
			for (int a = 0; a < 3; a++)
				t[a] *= h / len;
			surface_move(f, p, &id, n, t);
		} else {
			/* facing the target head on, over a crease: straight
			 * at it, and the surface takes the hop */
			for (int a = 0; a < 3; a++)
				t[a] = d[a] / dist;
			hop_to(g, p, t, h, p);
			locate(f, &id, p, n);
		}
		if (!path_push(pa, p))
			return 0;
		if (dist < best - 0.1 * h) {
			best = dist;
			since_best = 0;
		} else if (++since_best > 64) {
			break;
		}
	}
	*fail = 1;
	return 1;
}

/* Handle place at arc fraction tau of its path. */
static void path_at(const path *pa, double tau, double p[3])
{
	double want = tau * pa->s[pa->count - 1];
	size_t lo = 0, hi = pa->count - 1;
	while (hi - lo > 1) {
		size_t mid = (lo + hi) / 2;
		if (pa->s[mid] <= want)
			lo = mid;
		else
			hi = mid;
	}
	double len = pa->s[hi] - pa->s[lo];
	double t = len > 0 ? (want - pa->s[lo]) / len : 0;
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	for (int a = 0; a < 3; a++)
		p[a] = (1 - t) * pa->p[3 * lo + a] + t * pa->p[3 * hi + a];
}

/* The field at p (normal np) from this step's coefficients. */
static void field(const flow *f, const double p[3], const double np[3],
                  double u[3])
{
	u[0] = u[1] = u[2] = 0;
	if (!(bump(f, p) > 0))
		return;
	double acc[3] = {0, 0, 0}, sum = 0;
	for (size_t j = 0; j < f->m; j++) {
		const double *a = f->a + 3 * j;
		double d[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]}, tv[3];
		double r = vec3_dot(d, d) + f->eps2;
		double w = 1 / r, phi = bump_from(f, a, p);
		if (!transport(f->an + 3 * j, np, f->v + 3 * j, tv))
			continue;
		for (int e = 0; e < 3; e++)
			acc[e] += w * phi * tv[e];
		sum += w;
	}
	if (sum > 0)
		for (int e = 0; e < 3; e++)
			u[e] = acc[e] / sum;
}

/* Gaussian elimination with partial pivoting on the 3m system mat v =
 * delta; 0 if it is singular. */
static int solve_dense(flow *f)
{
	size_t n = 3 * f->m;
	double *a = f->mat, *b = f->v;
	memcpy(b, f->delta, n * sizeof *b);
	for (size_t k = 0; k < n; k++) {
		size_t piv = k;
		for (size_t i = k + 1; i < n; i++)
			if (fabs(a[i * n + k]) > fabs(a[piv * n + k]))
				piv = i;
		if (!(fabs(a[piv * n + k]) > 1e-300))
			return 0;
		if (piv != k) {
			for (size_t j = 0; j < n; j++) {
				double t = a[k * n + j];
				a[k * n + j] = a[piv * n + j];
				a[piv * n + j] = t;
			}
			double t = b[k];
			b[k] = b[piv];
			b[piv] = t;
		}
		for (size_t i = k + 1; i < n; i++) {
			double r = a[i * n + k] / a[k * n + k];
			if (r == 0)
				continue;
			for (size_t j = k; j < n; j++)
				a[i * n + j] -= r * a[k * n + j];
			b[i] -= r * b[k];
		}
	}
	for (size_t k = n; k-- > 0;) {
		double t = b[k];
		for (size_t j = k + 1; j < n; j++)
			t -= a[k * n + j] * b[j];
		b[k] = t / a[k * n + k];
	}
	return 1;
}

/* The coefficients that make u(a_i) = delta_i for every handle. */
static int coefficients(flow *f)
{
	size_t n = 3 * f->m;
	memset(f->mat, 0, n * n * sizeof *f->mat);
	for (size_t i = 0; i < f->m; i++) {
		const double *ai = f->a + 3 * i, *ni = f->an + 3 * i;
		double sum = 0;
		for (size_t j = 0; j < f->m; j++) {
			const double *aj = f->a + 3 * j;
			double d[3] = {ai[0] - aj[0], ai[1] - aj[1],
			               ai[2] - aj[2]};
			double r = vec3_dot(d, d) + f->eps2, w = 1 / r,
			       phi = bump_from(f, aj, ai);
			double col[3][3];
			int ok = 1;
			for (int b = 0; b < 3 && ok; b++) {
				double e[3] = {b == 0, b == 1, b == 2};
				ok = transport(f->an + 3 * j, ni, e, col[b]);
			}
			if (!ok)
				continue;
			sum += w;
			for (int r3 = 0; r3 < 3; r3++)
				for (int b = 0; b < 3; b++)
					f->mat[(3 * i + (size_t)r3) * n +
					       3 * j + (size_t)b] =
					    phi * w * col[b][r3];
		}
		/* the handle's own weight is in the sum: it is not 0 */
		for (size_t k = 3 * i * n; k < 3 * (i + 1) * n; k++)
			f->mat[k] /= sum;
	}
	return solve_dense(f);
}

/* u at every moving point; when check, returns the steepest slope of u
 * along the finest springs (points outside the region have u = 0). */
static double step_field(flow *f, int check)
{
	solve_state *s = f->s;
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	double worst = 0;
#pragma omp parallel for schedule(static) num_threads(s->threads)
	for (size_t k = 0; k < f->count; k++) {
		uint32_t i = f->id[k];
		double p[3] = {s->x[i], s->y[i], s->z[i]},
		       n[3] = {f->nrm[3 * k], f->nrm[3 * k + 1],
		               f->nrm[3 * k + 2]},
		       u[3];
		field(f, p, n, u);
		for (int a = 0; a < 3; a++)
			f->u[3 * k + a] = (float)u[a];
	}
	if (!check)
		return 0;
#pragma omp parallel for schedule(static) num_threads(s->threads)              \
    reduction(max                                                              \
              : worst)
	for (size_t k = 0; k < f->count; k++) {
		uint32_t i = f->id[k];
		const uint32_t *nb = fine->nbr + (size_t)i * SOLVER_K;
		double ni[3] = {f->nrm[3 * k], f->nrm[3 * k + 1],
		                f->nrm[3 * k + 2]};
		for (int e = 0; e < FLOW_SLOPE_SPRINGS; e++) {
			uint32_t j = nb[e];
			if (j == i)
				continue;
			uint32_t sj = f->slot[j];
			double uj[3] = {0, 0, 0}, tj[3] = {0, 0, 0};
			if (sj != NONE) {
				double nj[3];
				for (int a = 0; a < 3; a++) {
					uj[a] = f->u[3 * (size_t)sj + a];
					nj[a] = f->nrm[3 * (size_t)sj + a];
				}
				/* in i's tangent plane: across a crease the
				 * same move along the surface points another
				 * way in space, and a move of tens of voxels
				 * turned by a degree between close neighbours
				 * would read as steep */
				if (!transport(nj, ni, uj, tj))
					memcpy(tj, uj, sizeof tj);
			}
			double du[3] = {f->u[3 * k] - tj[0],
			                f->u[3 * k + 1] - tj[1],
			                f->u[3 * k + 2] - tj[2]},
			       dp[3] = {s->x[i] - s->x[j], s->y[i] - s->y[j],
			                s->z[i] - s->z[j]};
			/* points that the grid put on one spot (inside a
			 * crease's corner) say nothing of the field */
			double d2 = vec3_dot(dp, dp);
			if (!(d2 > f->min_pair2))
				continue;
			double slope = sqrt(vec3_dot(du, du) / d2);
			worst = slope > worst ? slope : worst;
		}
	}
	return worst;
}

static void apply_step(flow *f)
{
	solve_state *s = f->s;
#pragma omp parallel for schedule(static) num_threads(s->threads)
	for (size_t k = 0; k < f->count; k++) {
		uint32_t i = f->id[k];
		double p[3] = {s->x[i], s->y[i], s->z[i]},
		       u[3] = {f->u[3 * k], f->u[3 * k + 1], f->u[3 * k + 2]},
		       n[3] = {f->nrm[3 * k], f->nrm[3 * k + 1],
		               f->nrm[3 * k + 2]};
		surface_move(f, p, &f->near[k], n, u);
		s->x[i] = (float)p[0];
		s->y[i] = (float)p[1];
		s->z[i] = (float)p[2];
		for (int a = 0; a < 3; a++)
			f->nrm[3 * k + a] = (float)n[a];
	}
	s->updates += f->count;
}

/* The handles where the flow has carried them, stepping to fraction t of
 * their paths: each step aims at the path, so the small error of one step
 * (a chord around a curve) is taken back by the next, not summed. */
static void place_handles(flow *f, double t)
{
	for (size_t j = 0; j < f->m; j++) {
		double p1[3];
		memcpy(f->a + 3 * j, f->hp + 3 * j, 3 * sizeof *f->a);
		memcpy(f->an + 3 * j, f->hn + 3 * j, 3 * sizeof *f->an);
		path_at(&f->paths[j], t, p1);
		for (int e = 0; e < 3; e++)
			f->delta[3 * j + e] = p1[e] - f->a[3 * j + e];
	}
}

/* The handles' own points move as the cloth's do: by their steps. */
static void move_handles(flow *f)
{
	for (size_t j = 0; j < f->m; j++)
		surface_move(f, f->hp + 3 * j, &f->hnear[j], f->hn + 3 * j,
		             f->delta + 3 * j);
}

/* The handles whose places made the step's system singular: the closest
 * two, named where the later of them is written. */
static drape_status handles_meet(const flow *f, drape_error *err)
{
	size_t bi = 0, bj = 1;
	double best = -1;
	for (size_t i = 0; i < f->m; i++)
		for (size_t j = i + 1; j < f->m; j++) {
			const double *a = f->a + 3 * i, *b = f->a + 3 * j;
			double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
			double dd = vec3_dot(d, d);
			if (best < 0 || dd < best) {
				best = dd;
				bi = i;
				bj = j;
			}
		}
	const solve_constraint *c = f->s->constraints;
	if (f->m < 2)
		return err_fail_at(err, DRAPE_E_INPUT, f->s->edit_name,
		                   c[0].pos.line, c[0].pos.column,
		                   "the region's flow cannot carry this drag");
	const solve_constraint *p = c + bi, *q = c + bj;
	if (p->pos.line > q->pos.line ||
	    (p->pos.line == q->pos.line && p->pos.column > q->pos.column)) {
		const solve_constraint *t = p;
		p = q;
		q = t;
	}
	return err_fail_at(err, DRAPE_E_INPUT, f->s->edit_name, q->pos.line,
	                   q->pos.column,
	                   "the region's flow: this handle meets the one at "
	                   "line %d on their way (their paths cross); drag "
	                   "them apart or in two edits",
	                   p->pos.line);
}

/* One step of the handles from fraction t0 to t1, split until each piece's
 * field is gentle enough. */
static drape_status flow_step(flow *f, double t0, double t1, drape_error *err)
{
	int split = 1;
	for (;;) {
		int ok = 1;
		for (int k = 0; k < split && ok; k++) {
			place_handles(f, t0 + (t1 - t0) * (k + 1) / split);
			if (!coefficients(f))
				return handles_meet(f, err);
			double slope = step_field(f, k == 0);
			if (slope > FLOW_SLOPE && k == 0) {
				if (split == FLOW_MAX_SPLIT) {
					f->stuck = 1;
					return DRAPE_OK;
				}
				int more = (int)ceil(split * slope /
				                     FLOW_SLOPE * 1.25);
				split = more < FLOW_MAX_SPLIT ? more
				                              : FLOW_MAX_SPLIT;
				ok = 0;
				break;
			}
			apply_step(f);
			move_handles(f);
			f->s->flow_steps++;
		}
		if (ok)
			return DRAPE_OK;
	}
}

/*
 * How wide the inverse map's weight must be for this cloth.  The flow
 * stretches the cloth behind a long drag, and a query farther than the
 * weight's reach (3 sigma) from every deformed point would fall back to
 * the identity inside the edit: a tear, the signal's own unedited value
 * showing through.  The widest hole is found at the midpoints of the
 * finest springs: the distance from each to the nearest deformed point
 * among both ends' springs (the nearest few of each: a hole shows on
 * those as on all 18, at a ninth of the cost).  sigma is half the widest hole,
 * so that every query has points within two thirds of the reach (they weigh a
 * tenth of a point at the query or more); r_M unless the cloth is stretched to
 * about three times its spacing, and at most 4 r_M.  A wider sigma costs
 * every query (the points in reach grow as its square) and blurs the map
 * where the deformation changes fast.
 */
static double reach_needed(const solve_state *s)
{
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	const float *x = s->x, *y = s->y, *z = s->z;
	double rm = s->bake->rM, widest = 0;
#pragma omp parallel for schedule(static) num_threads(s->threads)              \
    reduction(max                                                              \
              : widest)
	for (size_t i = 0; i < s->n; i++) {
		if (s->outside[i])
			continue;
		const uint32_t *ni = fine->nbr + i * SOLVER_K;
		for (int k = 0; k < FLOW_SLOPE_SPRINGS; k++) {
			uint32_t j = ni[k];
			if (j == i)
				continue;
			double m[3] = {0.5 * (x[i] + x[j]), 0.5 * (y[i] + y[j]),
			               0.5 * (z[i] + z[j])};
			double e[3] = {x[i] - m[0], y[i] - m[1], z[i] - m[2]};
			double hole = vec3_dot(e, e);
			const uint32_t *nj = fine->nbr + (size_t)j * SOLVER_K;
			for (int l = 0; l < 2 * FLOW_SLOPE_SPRINGS; l++) {
				uint32_t o = l < FLOW_SLOPE_SPRINGS
				                 ? ni[l]
				                 : nj[l - FLOW_SLOPE_SPRINGS];
				double d[3] = {x[o] - m[0], y[o] - m[1],
				               z[o] - m[2]};
				double d2 = vec3_dot(d, d);
				hole = d2 < hole ? d2 : hole;
			}
			widest = hole > widest ? hole : widest;
		}
	}
	double sigma = sqrt(widest) / 2;
	return sigma < rm ? rm : sigma > 4 * rm ? 4 * rm : sigma;
}

/* The farthest any handle's source is from its target. */
static double handle_error(const flow *f)
{
	double worst = 0;
	for (size_t j = 0; j < f->m; j++) {
		const double *t = f->s->constraints[j].to, *p = f->hp + 3 * j;
		double d[3] = {t[0] - p[0], t[1] - p[1], t[2] - p[2]};
		double e = sqrt(vec3_dot(d, d));
		worst = e > worst ? e : worst;
	}
	return worst;
}

static void flow_free(flow *f)
{
	if (f->paths)
		for (size_t j = 0; j < f->m; j++) {
			free(f->paths[j].p);
			free(f->paths[j].s);
		}
	free(f->paths);
	free(f->a);
	free(f->an);
	free(f->delta);
	free(f->hp);
	free(f->hn);
	free(f->hnear);
	free(f->v);
	free(f->mat);
	free(f->id);
	free(f->slot);
	free(f->near);
	free(f->nrm);
	free(f->u);
	free(f->mixed);
}

int solve_flow_applies(const solve_state *s)
{
	const drape_region *r = drape_edit_region(s->edit);
	if (!r || r->geodesic || s->c == 0 || s->c > FLOW_MAX_HANDLES)
		return 0;
	flow f = {.s = (solve_state *)s};
	memcpy(f.center, r->center, sizeof f.center);
	f.inv_r2 = 1 / (r->radius * r->radius);
	for (size_t c = 0; c < s->c; c++)
		if (bump(&f, s->constraints[c].from) < FLOW_MIN_BUMP ||
		    bump(&f, s->constraints[c].to) < FLOW_MIN_BUMP)
			return 0;
	return 1;
}

/* Which of the region's bake points have another object's points within
 * the normal's bell; nothing to do for one object.  1 when out of
 * memory. */
static int find_mixed(flow *f)
{
	const solve_state *s = f->s;
	const struct drape_bake *b = s->bake;
	const solver_level *fine = &s->solver->level[s->solver->levels - 1];
	int several = 0;
	for (size_t k = 1; k < f->count && !several; k++)
		several = b->object[f->id[k]] != b->object[f->id[0]];
	if (!several)
		return 0;
	f->mixed = calloc(s->n, 1);
	if (!f->mixed)
		return 1;
	double h = b->grid.voxel_size > b->rM ? b->grid.voxel_size : b->rM,
	       reach2 = 9 * h * h;
#pragma omp parallel for schedule(static) num_threads(s->threads)
	for (size_t k = 0; k < f->count; k++) {
		uint32_t i = f->id[k], ids[FLOW_LINKS];
		double p[3] = {b->px[i], b->py[i], b->pz[i]}, d2[FLOW_LINKS];
		size_t got =
		    knn_query(&fine->index, p, FLOW_LINKS, i, -1, ids, d2);
		for (size_t e = 0; e < got; e++)
			if (b->object[ids[e]] != b->object[i] && d2[e] < reach2)
				f->mixed[i] = 1;
	}
	return 0;
}

static drape_status flow_alloc(flow *f, drape_error *err)
{
	solve_state *s = f->s;
	size_t m = f->m;
	f->paths = calloc(m, sizeof *f->paths);
	f->a = malloc(3 * m * sizeof *f->a);
	f->an = malloc(3 * m * sizeof *f->an);
	f->delta = malloc(3 * m * sizeof *f->delta);
	f->v = malloc(3 * m * sizeof *f->v);
	f->hp = malloc(3 * m * sizeof *f->hp);
	f->hn = malloc(3 * m * sizeof *f->hn);
	f->hnear = malloc(m * sizeof *f->hnear);
	f->mat = malloc(9 * m * m * sizeof *f->mat);
	f->slot = malloc(s->n * sizeof *f->slot);
	f->id = malloc(s->n * sizeof *f->id);
	if (!f->paths || !f->a || !f->an || !f->delta || !f->v || !f->mat ||
	    !f->hp || !f->hn || !f->hnear || !f->slot || !f->id)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the region's flow");
	for (size_t i = 0; i < s->n; i++) {
		f->slot[i] = NONE;
		if (!s->outside[i]) {
			f->slot[i] = (uint32_t)f->count;
			f->id[f->count++] = (uint32_t)i;
		}
	}
	if (find_mixed(f))
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the region's flow");
	for (size_t j = 0; j < m; j++) {
		memcpy(f->hp + 3 * j, s->constraints[j].from,
		       3 * sizeof *f->hp);
		f->hnear[j] = nearest_point(s, f->hp + 3 * j);
		locate(f, &f->hnear[j], f->hp + 3 * j, f->hn + 3 * j);
	}
	f->near = malloc((f->count + 1) * sizeof *f->near);
	f->u = malloc(3 * (f->count + 1) * sizeof *f->u);
	f->nrm = malloc(3 * (f->count + 1) * sizeof *f->nrm);
	if (!f->near || !f->u || !f->nrm)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the region's flow");
	for (size_t k = 0; k < f->count; k++) {
		double p[3] = {s->x[f->id[k]], s->y[f->id[k]], s->z[f->id[k]]},
		       n[3];
		f->near[k] = f->id[k];
		locate(f, &f->near[k], p, n);
		for (int a = 0; a < 3; a++)
			f->nrm[3 * k + a] = (float)n[a];
	}
	return DRAPE_OK;
}

drape_status solve_flow(solve_state *s, int *carried, drape_error *err)
{
	const drape_region *r = drape_edit_region(s->edit);
	flow f = {.s = s, .m = s->c};
	*carried = 0;
	memcpy(f.center, r->center, sizeof f.center);
	f.inv_r2 = 1 / (r->radius * r->radius);
	f.radius2 = r->radius * r->radius;
	f.eps2 = s->bake->rM * s->bake->rM;
	f.min_pair2 = 0.01 * f.eps2;
	drape_status st = flow_alloc(&f, err);
	double longest = 0;
	int fail = 0;
	for (size_t j = 0; !st && j < f.m; j++) {
		path *pa = &f.paths[j];
		if (!walk(&f, &s->constraints[j], pa, &fail))
			st = err_fail(err, DRAPE_E_NOMEM,
			              "out of memory for the region's flow");
		for (size_t k = 0; !st && !fail && k < pa->count; k++)
			fail = bump(&f, pa->p + 3 * k) < FLOW_MIN_BUMP;
		if (!st && !fail && pa->s[pa->count - 1] > longest)
			longest = pa->s[pa->count - 1];
	}
	if (st || fail) {
		flow_free(&f);
		return st;
	}
	/* a step's slope, not the point spacing, sets how finely the flow
	 * is taken: the steps split until each is gentle enough */
	double steps =
	    ceil(longest / (FLOW_STEP_VOXELS * s->bake->grid.voxel_size));
	size_t n_steps = steps < 1            ? 1
	                 : steps > FLOW_STEPS ? FLOW_STEPS
	                                      : (size_t)steps;
	for (size_t k = 0; !st && !f.stuck && k < n_steps; k++)
		st = flow_step(&f, (double)k / (double)n_steps,
		               (double)(k + 1) / (double)n_steps, err);
	/* the last step's own error (its chord, where the surface curves or
	 * turns at a crease): steps that stay at the paths' ends until every
	 * handle's source is within a fiftieth of a voxel of its target */
	for (int k = 0; !st && !f.stuck && k < FLOW_SETTLE_STEPS &&
	                handle_error(&f) > 0.02 * s->bake->grid.voxel_size;
	     k++)
		st = flow_step(&f, 1, 1, err);
	/* a handle that did not arrive (held back where it cannot pull the
	 * cloth along): the cloth solves instead, from rest */
	int arrived = !f.stuck && handle_error(&f) <= s->bake->grid.voxel_size;
	if (!st && !arrived) {
		s->flow_steps = 0;
		flow_free(&f);
		return DRAPE_OK;
	}
	if (!st) {
		s->map_sigma = reach_needed(s);
		s->flow_image = f.hp; /* the report's: where each source went */
		f.hp = NULL;
	}
	flow_free(&f);
	*carried = !st;
	return st;
}
