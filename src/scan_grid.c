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

static int64_t floor_div8(int64_t v)
{
	return v >= 0 ? v / 8 : -((-v + 7) / 8);
}

/* ---- 64-bit keys in order ------------------------------------------------ */

static int radix_order64(const uint64_t *key, size_t n, uint32_t *order)
{
	uint32_t *tmp = malloc((n ? n : 1) * sizeof *tmp);
	if (!tmp)
		return -1;
	for (size_t i = 0; i < n; i++)
		order[i] = (uint32_t)i;
	for (int shift = 0; shift < 64; shift += 8) {
		size_t count[257] = {0};
		for (size_t i = 0; i < n; i++)
			count[(key[order[i]] >> shift & 0xff) + 1]++;
		if (count[1] == n)
			continue; /* this byte is 0 everywhere */
		for (int b = 0; b < 256; b++)
			count[b + 1] += count[b];
		for (size_t i = 0; i < n; i++)
			tmp[count[key[order[i]] >> shift & 0xff]++] = order[i];
		memcpy(order, tmp, n * sizeof *order);
	}
	free(tmp);
	return 0;
}

/* ---- samples by brick ---------------------------------------------------- */

typedef struct bricks {
	int64_t base[3]; /* brick coordinates of key 0 */
	size_t count;    /* bricks holding samples */
	uint64_t *key;   /* sorted */
	size_t *first;   /* count + 1: their samples in `sample` */
	uint32_t *sample;
} bricks;

#define KEY_BITS 21
#define KEY_MASK ((1u << KEY_BITS) - 1)

static uint64_t brick_key(const bricks *bk, int64_t bx, int64_t by, int64_t bz)
{
	return (uint64_t)(bx - bk->base[0]) << (2 * KEY_BITS) |
	       (uint64_t)(by - bk->base[1]) << KEY_BITS |
	       (uint64_t)(bz - bk->base[2]);
}

static void voxel_of(double v, double x, double y, double z, int64_t c[3])
{
	c[0] = (int64_t)llround(x / v);
	c[1] = (int64_t)llround(y / v);
	c[2] = (int64_t)llround(z / v);
}

static long brick_find(const bricks *bk, uint64_t key)
{
	size_t lo = 0, hi = bk->count;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (bk->key[mid] < key)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < bk->count && bk->key[lo] == key ? (long)lo : -1;
}

static void bricks_free(bricks *bk)
{
	free(bk->key);
	free(bk->first);
	free(bk->sample);
	memset(bk, 0, sizeof *bk);
}

static drape_status sort_into_bricks(const struct drape_scan *sc, int reach,
                                     bricks *bk, drape_error *err)
{
	const double v = sc->voxel;
	int64_t c[3];
	for (int a = 0; a < 3; a++)
		bk->base[a] = INT64_MAX;
	for (size_t i = 0; i < sc->grid.count; i++) {
		voxel_of(v, sc->grid.x[i], sc->grid.y[i], sc->grid.z[i], c);
		for (int a = 0; a < 3; a++)
			if (floor_div8(c[a]) - reach < bk->base[a])
				bk->base[a] = floor_div8(c[a]) - reach;
	}
	size_t n = sc->grid.count;
	uint64_t *keys = calloc(n ? n : 1, sizeof *keys);
	uint32_t *order = malloc((n ? n : 1) * sizeof *order);
	bk->sample = order;
	if (!keys || !order) {
		free(keys);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	for (size_t i = 0; i < n; i++) {
		voxel_of(v, sc->grid.x[i], sc->grid.y[i], sc->grid.z[i], c);
		int64_t b[3] = {floor_div8(c[0]), floor_div8(c[1]),
		                floor_div8(c[2])};
		for (int a = 0; a < 3; a++)
			if (b[a] - bk->base[a] + reach >= (int64_t)KEY_MASK) {
				free(keys);
				return err_fail(
				    err, DRAPE_E_INPUT,
				    "the scene is too large for its "
				    "voxel: lower --resolution");
			}
		keys[i] = brick_key(bk, b[0], b[1], b[2]);
	}
	if (radix_order64(keys, n, order)) {
		free(keys);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t runs = 0;
	for (size_t i = 0; i < n; i++)
		runs += i == 0 || keys[order[i]] != keys[order[i - 1]];
	bk->key = malloc((runs ? runs : 1) * sizeof *bk->key);
	bk->first = malloc((runs + 1) * sizeof *bk->first);
	if (!bk->key || !bk->first) {
		free(keys);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t r = 0;
	for (size_t i = 0; i < n; i++)
		if (i == 0 || keys[order[i]] != keys[order[i - 1]]) {
			bk->key[r] = keys[order[i]];
			bk->first[r++] = i;
		}
	bk->first[r] = n;
	bk->count = runs;
	free(keys);
	return DRAPE_OK;
}

/* The bricks within reach of a brick with samples, in key order. */
static drape_status band_bricks(const bricks *bk, int reach, uint64_t **out,
                                size_t *count, drape_error *err)
{
	size_t side = (size_t)(2 * reach + 1);
	size_t n = bk->count * side * side * side;
	uint64_t *keys = malloc((n ? n : 1) * sizeof *keys);
	uint32_t *order = malloc((n ? n : 1) * sizeof *order);
	if (!keys || !order || n >= UINT32_MAX) {
		free(keys);
		free(order);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t k = 0;
	for (size_t i = 0; i < bk->count; i++) {
		int64_t bx = (int64_t)(bk->key[i] >> (2 * KEY_BITS)),
		        by = (int64_t)(bk->key[i] >> KEY_BITS & KEY_MASK),
		        bz = (int64_t)(bk->key[i] & KEY_MASK);
		for (int dx = -reach; dx <= reach; dx++)
			for (int dy = -reach; dy <= reach; dy++)
				for (int dz = -reach; dz <= reach; dz++)
					keys[k++] = (uint64_t)(bx + dx)
					                << (2 * KEY_BITS) |
					            (uint64_t)(by + dy)
					                << KEY_BITS |
					            (uint64_t)(bz + dz);
	}
	if (radix_order64(keys, n, order)) {
		free(keys);
		free(order);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	size_t u = 0;
	for (size_t i = 0; i < n; i++)
		if (i == 0 || keys[order[i]] != keys[order[i - 1]])
			order[u++] = order[i];
	uint64_t *unique = malloc((u ? u : 1) * sizeof *unique);
	if (!unique) {
		free(keys);
		free(order);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	}
	for (size_t i = 0; i < u; i++)
		unique[i] = keys[order[i]];
	free(keys);
	free(order);
	*out = unique;
	*count = u;
	return DRAPE_OK;
}

/* ---- one voxel ----------------------------------------------------------- */

typedef struct worker {
	/* the samples near the brick, in cells of one voxel */
	size_t cap_near;
	uint32_t *near;
	size_t cells;
	uint32_t *cell_first; /* cells + 1 */
	uint32_t *cell_next;  /* cells + 1: filling */
	uint32_t *cell_item;
	size_t cap_found;
	long *found;             /* the bricks with samples within reach */
	uint8_t *in_band, *pass; /* cells + 1: a sample within reach */
	drape_surface_hit *hits;
	int hit_cap;
} worker;

typedef struct grid_job {
	const struct drape_scan *sc;
	const bricks *bk;
	double v, band, h;
	int margin, dim; /* local cells: the brick and margin voxels round */
	int reach;
	/* the cell offsets within margin, nearest first, and the least
	 * distance a sample in that cell can have from the query */
	size_t offsets;
	int *offset;
	long *offset_cell; /* the same, as a step in the local cells */
	double *offset_reach;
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

static void sample_pos(const struct drape_scan *sc, uint32_t i, double p[3])
{
	p[0] = sc->grid.x[i];
	p[1] = sc->grid.y[i];
	p[2] = sc->grid.z[i];
}

static void sample_normal(const struct drape_scan *sc, uint32_t i, double n[3])
{
	n[0] = sc->grid.nx[i];
	n[1] = sc->grid.ny[i];
	n[2] = sc->grid.nz[i];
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

/* The foot of q on the sheet through its sample: Newton steps from the
 * tangent plane, each a ray to the plane's foot.  1 with the point. */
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
		int converged = found && dist3(hp, p) < 1e-5 * job->v;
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
	long cell; /* q's cell in the worker's local cells: every offset
	              within the margin stays inside them */
} voxel_query;

/* Sample id, if within reach of q: flat stays 1 while every sample lies
 * in the plane of (p0, n0) on its object; sheets gather by normal. */
static void see_sheet(const struct drape_scan *sc, uint32_t id,
                      const double q[3], const double p0[3], const double n0[3],
                      double reach, double v, sheet *sheets, int *n_sheets,
                      int *flat)
{
	double p[3], n[3];
	sample_pos(sc, id, p);
	double d = dist3(p, q);
	if (d > reach)
		return;
	sample_normal(sc, id, n);
	double off[3] = {p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]};
	uint32_t s0_object = sc->grid.object[sheets[0].rep];
	if (sc->grid.object[id] != s0_object || fabs(dot3(n, n0)) < 1 - 1e-9 ||
	    fabs(dot3(off, n0)) > 1e-6 * v)
		*flat = 0;
	int k = 0;
	while (k < *n_sheets &&
	       !(sc->grid.object[sheets[k].rep] == sc->grid.object[id] &&
	         fabs(dot3(sheets[k].n, n)) > SHEET_COS))
		k++;
	if (k == *n_sheets) {
		if (*n_sheets == MAX_SHEETS)
			return;
		sheets[k].rep = id;
		sheets[k].dist = d;
		memcpy(sheets[k].n, n, sizeof n);
		(*n_sheets)++;
	} else if (d < sheets[k].dist ||
	           (d == sheets[k].dist && id < sheets[k].rep)) {
		sheets[k].rep = id;
		sheets[k].dist = d;
	}
}

/* The closest surface point to the voxel, and its distance (INFINITY: no
 * sample within the band). */
static double closest_for_voxel(const grid_job *job, worker *w, int thread,
                                const voxel_query *vq, double out[3])
{
	const struct drape_scan *sc = job->sc;
	const double *q = vq->q;
	uint32_t s0 = UINT32_MAX;
	double d0 = INFINITY;
	const double limit = job->band + job->h;
	for (size_t k = 0; k < job->offsets; k++) {
		if (job->offset_reach[k] > d0 || job->offset_reach[k] > limit)
			break;
		long c = vq->cell + job->offset_cell[k];
		for (uint32_t i = w->cell_first[c]; i < w->cell_first[c + 1];
		     i++) {
			uint32_t id = w->cell_item[i];
			double p[3];
			sample_pos(sc, id, p);
			double d = dist3(p, q);
			if (d < d0 || (d == d0 && id < s0)) {
				d0 = d;
				s0 = id;
			}
		}
	}
	if (s0 == UINT32_MAX || d0 > limit)
		return INFINITY;

	/* the sheets seen within d0 + 2h, each by its nearest sample */
	sheet sheets[MAX_SHEETS];
	int n_sheets = 1, flat = 1;
	double p0[3], n0[3];
	sample_pos(sc, s0, p0);
	sample_normal(sc, s0, n0);
	sheets[0].rep = s0;
	sheets[0].dist = d0;
	memcpy(sheets[0].n, n0, sizeof n0);
	const double reach = d0 + job->h;
	for (size_t k = 0; k < job->offsets && job->offset_reach[k] <= reach;
	     k++) {
		long c = vq->cell + job->offset_cell[k];
		for (uint32_t i = w->cell_first[c]; i < w->cell_first[c + 1];
		     i++)
			see_sheet(sc, w->cell_item[i], q, p0, n0, reach, job->v,
			          sheets, &n_sheets, &flat);
	}
	if (flat) {
		on_plane(q, p0, n0, out);
		return dist3(q, out);
	}

	/* candidates: exact surface points; the nearest wins */
	double best = INFINITY, cand[3], hn[3];
	const double edge_tol = 0.05 * job->v + 1e-6 * job->v;
	for (int k = 0; k < n_sheets; k++) {
		double s[3], n[3];
		sample_pos(sc, sheets[k].rep, s);
		sample_normal(sc, sheets[k].rep, n);
		if (foot_on_sheet(job, w, thread,
		                  sc->grid.object[sheets[k].rep], q, s, n,
		                  cand) &&
		    dist3(q, cand) < best) {
			best = dist3(q, cand);
			memcpy(out, cand, sizeof cand);
		}
	}
	for (int i = 0; i < n_sheets; i++)
		for (int j = i + 1; j < n_sheets; j++) {
			uint32_t oi = sc->grid.object[sheets[i].rep];
			if (oi != sc->grid.object[sheets[j].rep])
				continue;
			double si[3], ni[3], sj[3], nj[3], e[3];
			sample_pos(sc, sheets[i].rep, si);
			sample_normal(sc, sheets[i].rep, ni);
			sample_pos(sc, sheets[j].rep, sj);
			sample_normal(sc, sheets[j].rep, nj);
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
				if (sc->grid.object[sheets[k].rep] != oi)
					continue;
				double sk[3], nk[3], c[3];
				sample_pos(sc, sheets[k].rep, sk);
				sample_normal(sc, sheets[k].rep, nk);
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

static int worker_reserve(worker *w, size_t near, size_t cells)
{
	if (near > w->cap_near) {
		uint32_t *a = realloc(w->near, near * sizeof *a);
		uint32_t *b = realloc(w->cell_item, near * sizeof *b);
		if (a)
			w->near = a;
		if (b)
			w->cell_item = b;
		if (!a || !b)
			return -1;
		w->cap_near = near;
	}
	if (cells > w->cells) {
		uint32_t *c = realloc(w->cell_first, (cells + 1) * sizeof *c);
		if (c)
			w->cell_first = c;
		uint32_t *d = realloc(w->cell_next, (cells + 1) * sizeof *d);
		if (d)
			w->cell_next = d;
		uint8_t *e = realloc(w->in_band, cells + 1);
		if (e)
			w->in_band = e;
		uint8_t *f = realloc(w->pass, cells + 1);
		if (f)
			w->pass = f;
		if (!c || !d || !e || !f)
			return -1;
		w->cells = cells;
	}
	return 0;
}

/* The samples within reach of the brick at voxel origin o, in cells. */
static int gather_near(const grid_job *job, worker *w, const int64_t b[3],
                       const int64_t o[3])
{
	const struct drape_scan *sc = job->sc;
	const bricks *bk = job->bk;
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
				long i = brick_find(bk, brick_key(bk, b[0] + dx,
				                                  b[1] + dy,
				                                  b[2] + dz));
				if (i >= 0) {
					found[nf++] = i;
					n += bk->first[i + 1] - bk->first[i];
				}
			}
	size_t dim = (size_t)job->dim, cells = dim * dim * dim;
	if (worker_reserve(w, n + 1, cells))
		return -1;
	memset(w->cell_first, 0, (cells + 1) * sizeof *w->cell_first);
	size_t kept = 0;
	for (size_t f = 0; f < nf; f++)
		for (size_t k = bk->first[found[f]];
		     k < bk->first[found[f] + 1]; k++) {
			uint32_t id = bk->sample[k];
			int64_t c[3];
			voxel_of(job->v, sc->grid.x[id], sc->grid.y[id],
			         sc->grid.z[id], c);
			int64_t l[3];
			int inside = 1;
			for (int a = 0; a < 3; a++) {
				l[a] = c[a] - o[a] + job->margin;
				inside &= l[a] >= 0 && l[a] < job->dim;
			}
			if (!inside)
				continue;
			size_t cell =
			    ((size_t)l[0] * dim + (size_t)l[1]) * dim +
			    (size_t)l[2];
			w->near[kept++] = id;
			w->cell_first[cell + 1]++;
		}
	for (size_t c = 0; c < cells; c++)
		w->cell_first[c + 1] += w->cell_first[c];
	/* counting sort, keeping sample order within a cell */
	uint32_t *fill = w->cell_item, *next = w->cell_next;
	memcpy(next, w->cell_first, (cells + 1) * sizeof *next);
	for (size_t k = 0; k < kept; k++) {
		uint32_t id = w->near[k];
		int64_t c[3];
		voxel_of(job->v, sc->grid.x[id], sc->grid.y[id], sc->grid.z[id],
		         c);
		size_t cell = ((size_t)(c[0] - o[0] + job->margin) * dim +
		               (size_t)(c[1] - o[1] + job->margin)) *
		                  dim +
		              (size_t)(c[2] - o[2] + job->margin);
		fill[next[cell]++] = id;
	}
	return 0;
}

/* in_band[c]: a sample within the band (and a ray spacing) of cell c may
 * exist: an occupied cell within that many cells on every axis (a max
 * filter, axis by axis).  Voxels without one are outside the band. */
static void near_cells(const grid_job *job, worker *w)
{
	const long dim = job->dim, cells = dim * dim * dim;
	const long r = (long)ceil((job->band + job->h) / job->v + 0.87);
	uint8_t *a = w->in_band, *b = w->pass;
	for (long c = 0; c < cells; c++)
		a[c] = w->cell_first[c + 1] > w->cell_first[c];
	const long stride[3] = {dim * dim, dim, 1};
	for (int axis = 0; axis < 3; axis++) {
		/* every line along the axis: a window of 2r + 1 cells */
		const long st = stride[axis], s1 = stride[(axis + 1) % 3],
		           s2 = stride[(axis + 2) % 3];
		for (long i = 0; i < dim; i++)
			for (long j = 0; j < dim; j++) {
				const long base = i * s1 + j * s2;
				long count = 0;
				for (long k = 0; k < r && k < dim; k++)
					count += a[base + k * st];
				for (long k = 0; k < dim; k++) {
					if (k + r < dim)
						count += a[base + (k + r) * st];
					if (k - r - 1 >= 0)
						count -=
						    a[base + (k - r - 1) * st];
					b[base + k * st] = count > 0;
				}
			}
		uint8_t *t = a;
		a = b;
		b = t;
	}
	/* three passes: the result is in the second buffer */
	if (a != w->in_band)
		memcpy(w->in_band, a, (size_t)cells);
}

static int fill_brick(const grid_job *job, worker *w, int thread, uint64_t key,
                      offset_grid *g, size_t index)
{
	const bricks *bk = job->bk;
	int64_t b[3] = {(int64_t)(key >> (2 * KEY_BITS)) + bk->base[0],
	                (int64_t)(key >> KEY_BITS & KEY_MASK) + bk->base[1],
	                (int64_t)(key & KEY_MASK) + bk->base[2]};
	int64_t o[3] = {8 * b[0], 8 * b[1], 8 * b[2]};
	if (gather_near(job, w, b, o))
		return -1;
	for (int a = 0; a < 3; a++)
		g->origin[3 * index + a] = (int32_t)o[a];
	near_cells(job, w);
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
				if (!w->in_band[vq.cell])
					continue;
				double p[3];
				double d =
				    closest_for_voxel(job, w, thread, &vq, p);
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
	job->offset = malloc(3 * n * sizeof *job->offset);
	job->offset_cell = malloc(n * sizeof *job->offset_cell);
	job->offset_reach = malloc(n * sizeof *job->offset_reach);
	if (!all || !job->offset || !job->offset_cell || !job->offset_reach) {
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
		memcpy(job->offset + 3 * k, all[k].d, sizeof all[k].d);
		job->offset_cell[k] =
		    ((long)all[k].d[0] * job->dim + all[k].d[1]) * job->dim +
		    all[k].d[2];
		/* a sample lies within half a voxel of its cell's centre on
		 * every axis */
		job->offset_reach[k] =
		    (sqrt((double)all[k].len2) - 0.8660254037844387) * job->v;
	}
	job->offsets = n;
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
	bricks bk;
	memset(&bk, 0, sizeof bk);
	job.bk = &bk;
	if (make_offsets(&job))
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the grid");
	uint64_t *keys = NULL;
	size_t n_keys = 0;
	drape_status st = sort_into_bricks(sc, job.reach, &bk, err);
	if (!st)
		st = band_bricks(&bk, job.reach, &keys, &n_keys, err);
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
		free(workers[t].near);
		free(workers[t].cell_first);
		free(workers[t].cell_next);
		free(workers[t].found);
		free(workers[t].in_band);
		free(workers[t].pass);
		free(workers[t].cell_item);
		free(workers[t].hits);
	}
	free(workers);
	free(keys);
	bricks_free(&bk);
	free(job.offset);
	free(job.offset_reach);
	free(job.offset_cell);
	if (!st) {
		grid_drop_empty_bricks(g);
		st = grid_index(g, err);
	}
	return st;
}
