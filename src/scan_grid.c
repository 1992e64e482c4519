/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The offset volume (paper 4.5) of a scan.  Per voxel of the narrow band:
 * the nearest sample, then exact surface points near it, found with the
 * surfaces' own rays: on each tangent plane seen nearby (refined as a
 * Newton step on the surface), on the line where two planes meet (an edge)
 * and at the point where three do (a corner).  The nearest of those is the
 * closest point.  A flat sheet needs no ray: its plane is the surface, and
 * past its cut (a plane clipped by the box) the surface continues in its
 * plane, as past a mesh's open edge.
 */
#include "scan.h"
#include "scan_bricks.h"

#include "error_internal.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#define MAX_SHEETS 4
/* Normals closer than this are one sheet (cos 20 degrees). */
#define SHEET_COS 0.94
/* Planes closer to parallel than this do not meet usefully (sin 10). */
#define MEET_SIN 0.17
#define NEWTON_RAYS 3

/* ---- one voxel ----------------------------------------------------------- */

/* The samples near one brick, copied in the order of its cells: a voxel's
 * searches read them contiguously there, not scattered over the scan. */
typedef struct near_samples {
	size_t cap, count;
	uint32_t *id, *object;
	double *x, *y, *z;
	float *nx, *ny, *nz;
	uint32_t *cell; /* while sorting: the cell of each, in gathered order */
	uint32_t *seen; /* one voxel's samples within its reach, seen order */
	double *seen_d; /* and their distances */
} near_samples;

typedef struct worker {
	near_samples near;
	size_t cells;
	uint32_t *cell_first; /* cells + 1: each cell's samples in `near` */
	uint32_t *cell_next;  /* cells + 1: filling */
	int32_t *edt;         /* dim * dim * 8 + dim * 64: near_cells' passes */
	/* per voxel of the brick: the squared distance in cells to the
	 * nearest cell with samples, or -1: none within reach */
	int32_t nearest_cell[GRID_BRICK_VOXELS];
	size_t cap_found;
	long *found; /* the bricks with samples within reach */
	drape_surface_hit *hits;
	int hit_cap;
} worker;

typedef struct grid_job {
	const struct drape_scan *sc;
	const scan_bricks *bk;
	double v, band, h;
	int margin, dim; /* local cells: the brick and margin voxels round */
	int reach;
	/* the cell offsets within margin, nearest first, and the least
	 * distance a sample in that cell can have from the query */
	size_t offsets;
	long *offset_cell; /* as a step in the local cells */
	double *offset_reach;
	size_t *first_at; /* [L]: the first offset of squared length >= L */
	size_t lengths;   /* entries of first_at */
} grid_job;

typedef struct sheet {
	uint32_t rep; /* its sample nearest the voxel */
	double dist;
	double n[3];
} sheet;

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void sample_pos(const near_samples *ns, uint32_t i, double p[3])
{
	p[0] = ns->x[i];
	p[1] = ns->y[i];
	p[2] = ns->z[i];
}

static void sample_normal(const near_samples *ns, uint32_t i, double n[3])
{
	n[0] = ns->nx[i];
	n[1] = ns->ny[i];
	n[2] = ns->nz[i];
}

/* q projected on the plane through s with unit normal n. */
static void on_plane(const double q[3], const double s[3], const double n[3],
                     double out[3])
{
	double d[3] = {q[0] - s[0], q[1] - s[1], q[2] - s[2]};
	double k = dot3(d, n);
	for (int a = 0; a < 3; a++)
		out[a] = q[a] - k * n[a];
}

static double dist3(const double a[3], const double b[3])
{
	double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
	return sqrt(dot3(d, d));
}

/* The surface where the ray from q towards target meets it nearest to
 * target, within tol: 1 with the point and its unit normal. */
static int probe(const grid_job *job, worker *w, int thread, uint32_t object,
                 const double q[3], const double target[3], double tol,
                 double p[3], double n[3])
{
	double dist = dist3(q, target);
	if (dist < 1e-9 * job->v)
		return 0;
	double d[3] = {(target[0] - q[0]) / dist, (target[1] - q[1]) / dist,
	               (target[2] - q[2]) / dist};
	const drape_surfaces *s = job->sc->surfaces;
	int count;
	for (;;) {
		count = s->intersect(s->user, thread, object, q, d, dist + tol,
		                     w->hits, w->hit_cap);
		if (count <= w->hit_cap)
			break;
		drape_surface_hit *grown =
		    realloc(w->hits, (size_t)count * sizeof *grown);
		if (!grown)
			return 0;
		w->hits = grown;
		w->hit_cap = count;
	}
	int best = -1;
	double best_gap = tol;
	for (int k = 0; k < count; k++) {
		double gap = fabs(w->hits[k].t - dist);
		if (gap <= best_gap) {
			best_gap = gap;
			best = k;
		}
	}
	if (best < 0)
		return 0;
	const drape_surface_hit *hit = &w->hits[best];
	double len = sqrt(dot3(hit->normal, hit->normal));
	if (!(len > 0))
		return 0;
	for (int a = 0; a < 3; a++) {
		p[a] = q[a] + hit->t * d[a];
		n[a] = hit->normal[a] / len;
	}
	return 1;
}

/* A hit is the foot when q lies on its normal line, to within this many
 * voxels off it; then the foot is that near the hit (closer still where
 * the surface curves towards q). */
#define FOOT_TOL 1e-3

/* The foot of q on the sheet through its sample: Newton steps from the
 * tangent plane, each a ray to the plane's foot, until a hit's normal
 * passes through q or two hits agree.  1 with the point. */
static int foot_on_sheet(const grid_job *job, worker *w, int thread,
                         uint32_t object, const double q[3], const double s[3],
                         const double n[3], double p[3])
{
	double target[3], hn[3], plane_n[3] = {n[0], n[1], n[2]};
	double at[3] = {s[0], s[1], s[2]};
	int found = 0;
	for (int k = 0; k < NEWTON_RAYS; k++) {
		on_plane(q, at, plane_n, target);
		/* q in the plane: on the surface where a ray across the
		 * plane meets it at q (past a disc's rim it does not) */
		if (dist3(q, target) < 1e-9 * job->v) {
			double o[3], hp[3];
			for (int a = 0; a < 3; a++)
				o[a] = q[a] + job->h * plane_n[a];
			if (!probe(job, w, thread, object, o, q, 1e-3 * job->v,
			           hp, hn))
				break;
			memcpy(p, hp, sizeof hp);
			return 1;
		}
		double hp[3];
		if (!probe(job, w, thread, object, q, target, 2 * job->h, hp,
		           hn))
			break;
		double r[3] = {q[0] - hp[0], q[1] - hp[1], q[2] - hp[2]};
		double along = dot3(r, hn), off2 = dot3(r, r) - along * along;
		int converged = off2 < FOOT_TOL * FOOT_TOL * job->v * job->v ||
		                (found && dist3(hp, p) < 1e-5 * job->v);
		memcpy(p, hp, sizeof hp);
		memcpy(at, hp, sizeof hp);
		memcpy(plane_n, hn, sizeof hn);
		found = 1;
		if (converged)
			break;
	}
	return found;
}

/* The point of the line where planes (s1, n1) and (s2, n2) meet that is
 * nearest q; 0 when they are near parallel. */
static int on_edge(const double q[3], const double s1[3], const double n1[3],
                   const double s2[3], const double n2[3], double out[3])
{
	double u[3] = {n1[1] * n2[2] - n1[2] * n2[1],
	               n1[2] * n2[0] - n1[0] * n2[2],
	               n1[0] * n2[1] - n1[1] * n2[0]};
	double uu = dot3(u, u);
	if (uu < MEET_SIN * MEET_SIN)
		return 0;
	/* a point x0 on both planes: x0 = a n1 + b n2 */
	double d1 = dot3(n1, s1), d2 = dot3(n2, s2), c = dot3(n1, n2);
	double det = 1 - c * c;
	double a = (d1 - c * d2) / det, b = (d2 - c * d1) / det;
	double x0[3], r[3];
	for (int k = 0; k < 3; k++) {
		x0[k] = a * n1[k] + b * n2[k];
		r[k] = q[k] - x0[k];
	}
	double t = dot3(r, u) / uu;
	for (int k = 0; k < 3; k++)
		out[k] = x0[k] + t * u[k];
	return 1;
}

/* A curved sheet's plane at its sample meets the other's along a line
 * tangent to the edge there, off it elsewhere: tangent planes taken at
 * the edge point found, a step into each sheet, move the line onto the
 * edge where q sees it (a cylinder's rim).  Updates e. */
static void edge_refine(const grid_job *job, worker *w, int thread,
                        uint32_t object, const double q[3], double si[3],
                        double ni[3], double sj[3], double nj[3], double e[3])
{
	for (int it = 0; it < 2; it++) {
		double u[3] = {ni[1] * nj[2] - ni[2] * nj[1],
		               ni[2] * nj[0] - ni[0] * nj[2],
		               ni[0] * nj[1] - ni[1] * nj[0]};
		double ul = sqrt(dot3(u, u));
		if (!(ul > 0))
			return;
		for (int a = 0; a < 3; a++)
			u[a] /= ul;
		double *s[2] = {si, sj}, *n[2] = {ni, nj};
		double moved = 0;
		for (int k = 0; k < 2; k++) {
			/* a step from e into sheet k, across the edge */
			double t[3];
			for (int a = 0; a < 3; a++)
				t[a] = s[k][a] - e[a];
			double along = dot3(t, u);
			for (int a = 0; a < 3; a++)
				t[a] -= along * u[a];
			double tl = sqrt(dot3(t, t));
			if (!(tl > 0))
				continue;
			double target[3], hp[3], hn[3];
			for (int a = 0; a < 3; a++)
				target[a] = e[a] + 0.25 * job->h * t[a] / tl;
			if (!probe(job, w, thread, object, q, target, job->h,
			           hp, hn) ||
			    fabs(dot3(hn, n[k])) < SHEET_COS)
				continue;
			moved += dist3(hp, s[k]);
			memcpy(s[k], hp, sizeof hp);
			memcpy(n[k], hn, sizeof hn);
		}
		double f[3];
		if (!on_edge(q, si, ni, sj, nj, f))
			return;
		memcpy(e, f, sizeof f);
		if (moved < 1e-6 * job->v)
			return;
	}
}

/* Where three planes meet; 0 when they do not in one point. */
static int on_corner(const double *s[3], const double *n[3], double out[3])
{
	const double *a = n[0], *b = n[1], *c = n[2];
	double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
	                b[0] * c[1] - b[1] * c[0]};
	double det = dot3(a, bc);
	if (fabs(det) < MEET_SIN * MEET_SIN * MEET_SIN)
		return 0;
	double ca[3] = {c[1] * a[2] - c[2] * a[1], c[2] * a[0] - c[0] * a[2],
	                c[0] * a[1] - c[1] * a[0]};
	double ab[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
	                a[0] * b[1] - a[1] * b[0]};
	double da = dot3(a, s[0]), db = dot3(b, s[1]), dc = dot3(c, s[2]);
	for (int k = 0; k < 3; k++)
		out[k] = (da * bc[k] + db * ca[k] + dc * ab[k]) / det;
	return 1;
}

typedef struct voxel_query {
	double q[3];
	long cell;    /* q's cell in the worker's local cells: every offset
	                 within the margin stays inside them */
	size_t start; /* the offsets before it reach empty cells only */
} voxel_query;

/* Near sample i, at distance d from the voxel: flat stays 1 while every
 * sample lies in the plane of (p0, n0) on its object; sheets gather by
 * normal, each keeping its nearest sample (the least id among equals). */
static void see_sheet(const near_samples *ns, uint32_t i, double d,
                      const double p0[3], const double n0[3], double v,
                      sheet *sheets, int *n_sheets, int *flat)
{
	double p[3], n[3];
	sample_pos(ns, i, p);
	sample_normal(ns, i, n);
	double off[3] = {p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]};
	uint32_t object = ns->object[i];
	if (object != ns->object[sheets[0].rep] ||
	    fabs(dot3(n, n0)) < 1 - 1e-9 || fabs(dot3(off, n0)) > 1e-6 * v)
		*flat = 0;
	int k = 0;
	while (k < *n_sheets && !(ns->object[sheets[k].rep] == object &&
	                          fabs(dot3(sheets[k].n, n)) > SHEET_COS))
		k++;
	if (k == *n_sheets) {
		if (*n_sheets == MAX_SHEETS)
			return;
		sheets[k].rep = i;
		sheets[k].dist = d;
		memcpy(sheets[k].n, n, sizeof n);
		(*n_sheets)++;
	} else if (d < sheets[k].dist ||
	           (d == sheets[k].dist && ns->id[i] < ns->id[sheets[k].rep])) {
		sheets[k].rep = i;
		sheets[k].dist = d;
	}
}

/* The closest surface point to the voxel, and its distance (INFINITY: no
 * sample within the band). */
static double closest_for_voxel(const grid_job *job, worker *w, int thread,
                                const voxel_query *vq, double out[3])
{
	const near_samples *ns = &w->near;
	const double *q = vq->q, h = job->h;
	const double limit = job->band + h;
	/* One walk out from q, nearest cells first, finds the nearest sample
	 * s0 and keeps every sample within d0 + h of q as it goes (d0 only
	 * falls, so none is missed); it ends past d0 + h, or past the limit
	 * with no sample within it. */
	uint32_t s0 = UINT32_MAX, s0_id = UINT32_MAX, seen = 0;
	double d0 = INFINITY;
	for (size_t k = vq->start; k < job->offsets; k++) {
		const double r = job->offset_reach[k];
		if (r > d0 + h || (r > limit && !(d0 <= limit)))
			break;
		long c = vq->cell + job->offset_cell[k];
		for (uint32_t i = w->cell_first[c]; i < w->cell_first[c + 1];
		     i++) {
			double p[3];
			sample_pos(ns, i, p);
			double d = dist3(p, q);
			if (d < d0 || (d == d0 && ns->id[i] < s0_id)) {
				d0 = d;
				s0 = i;
				s0_id = ns->id[i];
			}
			if (d <= d0 + h) {
				ns->seen[seen] = i;
				ns->seen_d[seen++] = d;
			}
		}
	}
	if (s0 == UINT32_MAX || d0 > limit)
		return INFINITY;

	/* the sheets seen within d0 + h, each by its nearest sample */
	sheet sheets[MAX_SHEETS];
	int n_sheets = 1, flat = 1;
	double p0[3], n0[3];
	sample_pos(ns, s0, p0);
	sample_normal(ns, s0, n0);
	sheets[0].rep = s0;
	sheets[0].dist = d0;
	memcpy(sheets[0].n, n0, sizeof n0);
	const double reach = d0 + h;
	for (uint32_t k = 0; k < seen; k++)
		if (!(ns->seen_d[k] > reach))
			see_sheet(ns, ns->seen[k], ns->seen_d[k], p0, n0,
			          job->v, sheets, &n_sheets, &flat);
	if (flat) {
		on_plane(q, p0, n0, out);
		return dist3(q, out);
	}

	/* candidates: exact surface points; the nearest wins */
	double best = INFINITY, cand[3], hn[3];
	const double edge_tol = 0.05 * job->v + 1e-6 * job->v;
	for (int k = 0; k < n_sheets; k++) {
		double s[3], n[3];
		sample_pos(ns, sheets[k].rep, s);
		sample_normal(ns, sheets[k].rep, n);
		if (foot_on_sheet(job, w, thread, ns->object[sheets[k].rep], q,
		                  s, n, cand) &&
		    dist3(q, cand) < best) {
			best = dist3(q, cand);
			memcpy(out, cand, sizeof cand);
		}
	}
	for (int i = 0; i < n_sheets; i++)
		for (int j = i + 1; j < n_sheets; j++) {
			uint32_t oi = ns->object[sheets[i].rep];
			if (oi != ns->object[sheets[j].rep])
				continue;
			double si[3], ni[3], sj[3], nj[3], e[3];
			sample_pos(ns, sheets[i].rep, si);
			sample_normal(ns, sheets[i].rep, ni);
			sample_pos(ns, sheets[j].rep, sj);
			sample_normal(ns, sheets[j].rep, nj);
			if (!on_edge(q, si, ni, sj, nj, e) ||
			    dist3(q, e) > d0 + edge_tol)
				continue;
			edge_refine(job, w, thread, oi, q, si, ni, sj, nj, e);
			if (dist3(q, e) > d0 + edge_tol)
				continue;
			if (probe(job, w, thread, oi, q, e, edge_tol, cand,
			          hn) &&
			    dist3(q, cand) < best) {
				best = dist3(q, cand);
				memcpy(out, cand, sizeof cand);
			}
			for (int k = j + 1; k < n_sheets; k++) {
				if (ns->object[sheets[k].rep] != oi)
					continue;
				double sk[3], nk[3], c[3];
				sample_pos(ns, sheets[k].rep, sk);
				sample_normal(ns, sheets[k].rep, nk);
				const double *ps[3] = {si, sj, sk},
				             *ns[3] = {ni, nj, nk};
				if (!on_corner(ps, ns, c) ||
				    dist3(q, c) > d0 + edge_tol)
					continue;
				if (probe(job, w, thread, oi, q, c, edge_tol,
				          cand, hn) &&
				    dist3(q, cand) < best) {
					best = dist3(q, cand);
					memcpy(out, cand, sizeof cand);
				}
			}
		}
	if (best < INFINITY)
		return best;
	/* no ray found a better point: past a cut, the surface continues in
	 * its plane; among several sheets, the nearest sample stands */
	if (n_sheets == 1)
		on_plane(q, p0, n0, out);
	else
		memcpy(out, p0, sizeof p0);
	return dist3(q, out);
}

/* ---- one brick ----------------------------------------------------------- */

/* Every array of the near samples, and its element's size. */
#define NEAR_ARRAYS 11
static void near_arrays(near_samples *ns, void **array[NEAR_ARRAYS],
                        size_t size[NEAR_ARRAYS])
{
	void **a[NEAR_ARRAYS] = {
	    (void **)&ns->id,   (void **)&ns->object, (void **)&ns->x,
	    (void **)&ns->y,    (void **)&ns->z,      (void **)&ns->nx,
	    (void **)&ns->ny,   (void **)&ns->nz,     (void **)&ns->cell,
	    (void **)&ns->seen, (void **)&ns->seen_d};
	const size_t s[NEAR_ARRAYS] = {
	    sizeof *ns->id,   sizeof *ns->object, sizeof *ns->x,
	    sizeof *ns->y,    sizeof *ns->z,      sizeof *ns->nx,
	    sizeof *ns->ny,   sizeof *ns->nz,     sizeof *ns->cell,
	    sizeof *ns->seen, sizeof *ns->seen_d};
	memcpy(array, a, sizeof a);
	memcpy(size, s, sizeof s);
}

static int near_reserve(near_samples *ns, size_t n)
{
	if (n <= ns->cap)
		return 0;
	void **array[NEAR_ARRAYS];
	size_t size[NEAR_ARRAYS];
	near_arrays(ns, array, size);
	for (int k = 0; k < NEAR_ARRAYS; k++) {
		void *grown = realloc(*array[k], n * size[k]);
		if (!grown)
			return -1;
		*array[k] = grown;
	}
	ns->cap = n;
	return 0;
}

static void near_free(near_samples *ns)
{
	void **array[NEAR_ARRAYS];
	size_t size[NEAR_ARRAYS];
	near_arrays(ns, array, size);
	for (int k = 0; k < NEAR_ARRAYS; k++)
		free(*array[k]);
}

static int worker_reserve(worker *w, size_t near, size_t cells, long dim)
{
	if (near_reserve(&w->near, near))
		return -1;
	if (cells > w->cells) {
		uint32_t *c = realloc(w->cell_first, (cells + 1) * sizeof *c);
		if (c)
			w->cell_first = c;
		uint32_t *d = realloc(w->cell_next, (cells + 1) * sizeof *d);
		if (d)
			w->cell_next = d;
		int32_t *e = realloc(
		    w->edt, (size_t)(dim * dim * 8 + dim * 64) * sizeof *e);
		if (e)
			w->edt = e;
		if (!c || !d || !e)
			return -1;
		w->cells = cells;
	}
	return 0;
}

/* The samples within reach of the brick at voxel origin o, in its local
 * cells (the brick and margin voxels round it), copied cell by cell. */
static int gather_near(const grid_job *job, worker *w, const int64_t b[3],
                       const int64_t o[3])
{
	const struct drape_scan *sc = job->sc;
	const scan_bricks *bk = job->bk;
	size_t n = 0, side = (size_t)(2 * job->reach + 1);
	if (side * side * side > w->cap_found) {
		long *grown =
		    realloc(w->found, side * side * side * sizeof *grown);
		if (!grown)
			return -1;
		w->found = grown;
		w->cap_found = side * side * side;
	}
	long *found = w->found;
	size_t nf = 0;
	for (int dx = -job->reach; dx <= job->reach; dx++)
		for (int dy = -job->reach; dy <= job->reach; dy++)
			for (int dz = -job->reach; dz <= job->reach; dz++) {
				long i = scan_bricks_find(
				    bk, scan_bricks_key(bk, b[0] + dx,
				                        b[1] + dy, b[2] + dz));
				if (i >= 0) {
					found[nf++] = i;
					n += bk->first[i + 1] - bk->first[i];
				}
			}
	const long dim = job->dim;
	size_t cells = (size_t)(dim * dim * dim);
	if (worker_reserve(w, n + 1, cells, dim))
		return -1;
	near_samples *ns = &w->near;
	memset(w->cell_first, 0, (cells + 1) * sizeof *w->cell_first);
	/* the brick's corner in the voxels bk->voxel counts from */
	int64_t corner[3];
	for (int a = 0; a < 3; a++)
		corner[a] = o[a] - 8 * bk->base[a] - job->margin;
	size_t kept = 0;
	for (size_t f = 0; f < nf; f++)
		for (size_t k = bk->first[found[f]];
		     k < bk->first[found[f] + 1]; k++) {
			int64_t l[3];
			int inside = 1;
			for (int a = 0; a < 3; a++) {
				l[a] = bk->voxel[3 * k + a] - corner[a];
				inside &= l[a] >= 0 && l[a] < dim;
			}
			if (!inside)
				continue;
			uint32_t cell =
			    (uint32_t)((l[0] * dim + l[1]) * dim + l[2]);
			ns->id[kept] = bk->sample[k];
			ns->cell[kept++] = cell;
			w->cell_first[cell + 1]++;
		}
	for (size_t c = 0; c < cells; c++)
		w->cell_first[c + 1] += w->cell_first[c];
	/* counting sort, keeping gathered order within a cell; the ids go
	 * to `seen` for the while, then every sample's data to its place */
	uint32_t *next = w->cell_next, *order = ns->seen;
	memcpy(next, w->cell_first, (cells + 1) * sizeof *next);
	for (size_t k = 0; k < kept; k++)
		order[next[ns->cell[k]]++] = ns->id[k];
	ns->count = kept;
	for (size_t k = 0; k < kept; k++) {
		uint32_t id = order[k];
		ns->id[k] = id;
		ns->object[k] = sc->grid.object[id];
		ns->x[k] = sc->grid.x[id];
		ns->y[k] = sc->grid.y[id];
		ns->z[k] = sc->grid.z[id];
		ns->nx[k] = sc->grid.nx[id];
		ns->ny[k] = sc->grid.ny[id];
		ns->nz[k] = sc->grid.nz[id];
	}
	return 0;
}

/* nearest_cell[voxel of the brick]: where a sample within the band (and
 * a ray spacing) of the voxel may exist, the squared distance to the
 * nearest occupied cell: near enough that the walk from the voxel would
 * reach it (its offset_reach within the limit).  Voxels without one are
 * outside the band: their walk would find nothing; the others' walk
 * starts at that distance, the cells nearer being empty.
 * The squared distance to the nearest occupied cell is a distance
 * transform, axis by axis, exact up to the reach that matters (`wide`
 * cells along an axis) and only where the next axis needs it. */
static void near_cells(const grid_job *job, worker *w)
{
	const long dim = job->dim, m = job->margin;
	const double limit = job->band + job->h;
	const long wide = (long)floor(limit / job->v + 0.8660254037844387);
	const int32_t far = INT32_MAX / 2;
	int32_t *along_z = w->edt, *along_y = w->edt + dim * dim * 8;
	for (long x = 0; x < dim; x++)
		for (long y = 0; y < dim; y++) {
			/* the nearest occupied cell along the line, before and
			 * after each of the brick's cells, in two sweeps */
			const uint32_t *first =
			    w->cell_first + (x * dim + y) * dim;
			int32_t *out = along_z + (x * dim + y) * 8;
			long last = -2 * dim;
			for (long z = 0; z < m + 8; z++) {
				if (first[z + 1] > first[z])
					last = z;
				if (z >= m)
					out[z - m] = (int32_t)(z - last);
			}
			last = 3 * dim;
			for (long z = dim - 1; z >= m; z--) {
				if (first[z + 1] > first[z])
					last = z;
				if (z < m + 8) {
					long gap = last - z < out[z - m]
					               ? last - z
					               : out[z - m];
					out[z - m] = gap <= wide
					                 ? (int32_t)(gap * gap)
					                 : far;
				}
			}
		}
	for (long x = 0; x < dim; x++)
		for (long y = m; y < m + 8; y++)
			for (long z = 0; z < 8; z++) {
				int32_t best = far;
				for (long j = -wide; j <= wide; j++)
					if (y + j >= 0 && y + j < dim) {
						int32_t d =
						    along_z[(x * dim + y + j) *
						                8 +
						            z] +
						    (int32_t)(j * j);
						if (d < best)
							best = d;
					}
				along_y[(x * 8 + y - m) * 8 + z] = best;
			}
	for (long x = 0; x < 8; x++)
		for (long yz = 0; yz < 64; yz++) {
			int32_t best = far;
			for (long j = -wide; j <= wide; j++)
				if (x + m + j >= 0 && x + m + j < dim) {
					int32_t d =
					    along_y[(x + m + j) * 64 + yz] +
					    (int32_t)(j * j);
					if (d < best)
						best = d;
				}
			w->nearest_cell[x * 64 + yz] =
			    best < far &&
			            (sqrt((double)best) - 0.8660254037844387) *
			                    job->v <=
			                limit
			        ? best
			        : -1;
		}
}

/* The voxels of a brick, in eight blocks of 4 x 4 x 4, each tested for
 * flatness on its own: near a face's edge, some of them still are. */
#define FLAT_BLOCK 4

/* 1 when every sample a voxel of the block at voxel b can see (within the
 * walk's limit and a ray spacing of it) lies in the plane of the first
 * such, with its normal, on its object (a floor, a wall's face away from
 * its edges): then each voxel's closest point is its foot on that plane,
 * through that sample (*plane, its index). */
static int block_is_flat(const grid_job *job, const near_samples *ns,
                         const int64_t b[3], uint32_t *plane)
{
	const double v = job->v, seen = job->band + 2 * job->h;
	double lo[3], hi[3];
	for (int a = 0; a < 3; a++) {
		lo[a] = (double)b[a] * v - seen;
		hi[a] = (double)(b[a] + FLAT_BLOCK - 1) * v + seen;
	}
	uint32_t first = UINT32_MAX;
	double n[3] = {0, 0, 0};
	for (uint32_t i = 0; i < ns->count; i++) {
		const double p[3] = {ns->x[i], ns->y[i], ns->z[i]};
		if (p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] ||
		    p[1] > hi[1] || p[2] < lo[2] || p[2] > hi[2])
			continue;
		if (first == UINT32_MAX) {
			first = i;
			sample_normal(ns, i, n);
			continue;
		}
		double off[3] = {p[0] - ns->x[first], p[1] - ns->y[first],
		                 p[2] - ns->z[first]};
		if (ns->object[i] != ns->object[first] ||
		    ns->nx[i] != ns->nx[first] || ns->ny[i] != ns->ny[first] ||
		    ns->nz[i] != ns->nz[first] || fabs(dot3(off, n)) > 1e-6 * v)
			return 0;
	}
	*plane = first;
	return first != UINT32_MAX;
}

/* A voxel's foot on a flat block's plane (through near sample `plane`),
 * and its distance: beyond the band, or within it when a sample is known
 * to lie within the walk's limit of the voxel: one in the cell of the
 * foot (no farther than a cell's diagonal from it).  Else INFINITY, for
 * the walk to decide. */
static double foot_on_flat(const grid_job *job, const worker *w, uint32_t plane,
                           const voxel_query *vq, const int64_t o[3],
                           double out[3])
{
	const near_samples *ns = &w->near;
	double p0[3], n0[3];
	sample_pos(ns, plane, p0);
	sample_normal(ns, plane, n0);
	on_plane(vq->q, p0, n0, out);
	double d = dist3(vq->q, out);
	const double limit = job->band + job->h;
	if (!(d < job->band))
		return d;
	if (d * d + 3 * job->v * job->v > limit * limit)
		return INFINITY;
	const long dim = job->dim;
	long l[3];
	for (int a = 0; a < 3; a++) {
		l[a] = (long)(llround(out[a] / job->v) - o[a] + job->margin);
		if (l[a] < 0 || l[a] >= dim)
			return INFINITY;
	}
	long c = (l[0] * dim + l[1]) * dim + l[2];
	return w->cell_first[c + 1] > w->cell_first[c] ? d : INFINITY;
}

static int fill_brick(const grid_job *job, worker *w, int thread, uint64_t key,
                      offset_grid *g, size_t index)
{
	const scan_bricks *bk = job->bk;
	int64_t b[3];
	scan_bricks_coords(bk, key, b);
	int64_t o[3] = {8 * b[0], 8 * b[1], 8 * b[2]};
	if (gather_near(job, w, b, o))
		return -1;
	for (int a = 0; a < 3; a++)
		g->origin[3 * index + a] = (int32_t)o[a];
	near_cells(job, w);
	uint32_t plane[8];
	int flat[8];
	for (int k = 0; k < 8; k++) {
		const int64_t b[3] = {o[0] + (k >> 2) * FLAT_BLOCK,
		                      o[1] + (k >> 1 & 1) * FLAT_BLOCK,
		                      o[2] + (k & 1) * FLAT_BLOCK};
		flat[k] = block_is_flat(job, &w->near, b, &plane[k]);
	}
	uint64_t *mask = g->mask + 8 * index;
	float value[3 * GRID_BRICK_VOXELS]; /* the active voxels' */
	memset(mask, 0, 8 * sizeof *mask);
	const long dim = job->dim, m = job->margin;
	for (int x = 0; x < 8; x++)
		for (int y = 0; y < 8; y++)
			for (int z = 0; z < 8; z++) {
				voxel_query vq;
				int64_t c[3] = {o[0] + x, o[1] + y, o[2] + z};
				for (int a = 0; a < 3; a++)
					vq.q[a] = (double)c[a] * job->v;
				vq.cell =
				    ((x + m) * dim + (y + m)) * dim + z + m;
				int32_t near =
				    w->nearest_cell[x * 64 + y * 8 + z];
				if (near < 0)
					continue;
				vq.start = (size_t)near < job->lengths
				               ? job->first_at[near]
				               : job->offsets;
				double p[3];
				const int k = (x / FLAT_BLOCK) << 2 |
				              (y / FLAT_BLOCK) << 1 |
				              z / FLAT_BLOCK;
				double d = flat[k]
				               ? foot_on_flat(job, w, plane[k],
				                              &vq, o, p)
				               : INFINITY;
				if (d == INFINITY)
					d = closest_for_voxel(job, w, thread,
					                      &vq, p);
				if (!(d < job->band))
					continue;
				unsigned off = (unsigned)(x * 64 + y * 8 + z);
				mask[off >> 6] |= (uint64_t)1 << (off & 63);
				for (int a = 0; a < 3; a++)
					value[3 * off + a] = (float)p[a];
			}
	return grid_stage_brick(g, index, value) ? -1 : 0;
}

typedef struct offset_len {
	int d[3];
	int len2;
} offset_len;

static int by_length(const void *a, const void *b)
{
	const offset_len *p = a, *q = b;
	if (p->len2 != q->len2)
		return p->len2 < q->len2 ? -1 : 1;
	return memcmp(p->d, q->d, sizeof p->d);
}

static int make_offsets(grid_job *job)
{
	int m = job->margin, side = 2 * m + 1;
	size_t n = (size_t)side * (size_t)side * (size_t)side;
	offset_len *all = malloc(n * sizeof *all);
	job->offset_cell = malloc(n * sizeof *job->offset_cell);
	job->offset_reach = malloc(n * sizeof *job->offset_reach);
	if (!all || !job->offset_cell || !job->offset_reach) {
		free(all);
		return -1;
	}
	size_t k = 0;
	for (int dx = -m; dx <= m; dx++)
		for (int dy = -m; dy <= m; dy++)
			for (int dz = -m; dz <= m; dz++)
				all[k++] = (offset_len){
				    {dx, dy, dz}, dx * dx + dy * dy + dz * dz};
	qsort(all, n, sizeof *all, by_length);
	for (k = 0; k < n; k++) {
		job->offset_cell[k] =
		    ((long)all[k].d[0] * job->dim + all[k].d[1]) * job->dim +
		    all[k].d[2];
		/* a sample lies within half a voxel of its cell's centre on
		 * every axis */
		job->offset_reach[k] =
		    (sqrt((double)all[k].len2) - 0.8660254037844387) * job->v;
	}
	job->offsets = n;
	job->lengths = (size_t)(3 * m * m + 1);
	job->first_at = malloc(job->lengths * sizeof *job->first_at);
	if (!job->first_at) {
		free(all);
		return -1;
	}
	k = n;
	for (size_t len = job->lengths; len-- > 0;) {
		while (k > 0 && (size_t)all[k - 1].len2 >= len)
			k--;
		job->first_at[len] = k;
	}
	free(all);
	return 0;
}

drape_status scan_build_grid(const struct drape_scan *sc, int threads,
                             offset_grid *g, drape_error *err)
{
	if (threads <= 0)
		threads = omp_get_max_threads();
	grid_job job;
	memset(&job, 0, sizeof job);
	job.sc = sc;
	job.v = sc->voxel;
	job.band = sc->opt.band * sc->voxel;
	job.h = sc->spacing;
	job.margin = (int)ceil(sc->opt.band + 2 * sc->spacing / sc->voxel) + 1;
	job.dim = 8 + 2 * job.margin;
	job.reach = (job.margin + 7) / 8;
	scan_bricks bk;
	memset(&bk, 0, sizeof bk);
	job.bk = &bk;
	if (make_offsets(&job)) {
		free(job.offset_reach);
		free(job.offset_cell);
		free(job.first_at);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	uint64_t *keys = NULL;
	size_t n_keys = 0;
	drape_status st = scan_bricks_sort(sc, job.reach, &bk, err);
	if (!st)
		st = scan_bricks_in_band(&bk, job.reach, &keys, &n_keys, err);
	if (!st)
		st = grid_alloc(g, n_keys, 1, err);
	worker *workers = st ? NULL : calloc((size_t)threads, sizeof *workers);
	if (!st && !workers)
		st = err_fail(err, DRAPE_E_NOMEM, "out of memory for the grid");
	if (!st) {
		g->voxel_size = sc->voxel;
		int failed = 0;
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)             \
    reduction(|                                                                \
              : failed)
		for (size_t i = 0; i < n_keys; i++) {
			int t = omp_get_thread_num();
			failed |=
			    fill_brick(&job, &workers[t], t, keys[i], g, i);
		}
		if (failed)
			st = err_fail(err, DRAPE_E_NOMEM,
			              "out of memory for the grid");
	}
	for (int t = 0; workers && t < threads; t++) {
		near_free(&workers[t].near);
		free(workers[t].cell_first);
		free(workers[t].cell_next);
		free(workers[t].edt);
		free(workers[t].found);
		free(workers[t].hits);
	}
	free(workers);
	free(keys);
	scan_bricks_free(&bk);
	free(job.offset_reach);
	free(job.first_at);
	free(job.offset_cell);
	if (!st) {
		grid_drop_empty_bricks(g);
		st = grid_index(g, err);
	}
	return st;
}
