/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "sample.h"

#include "error_internal.h"
#include "hash.h"
#include "memory_budget.h"
#include "point_hash.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Candidates per r_M^2 of area: dense enough that greedy elimination gets
 * close to a maximal Poisson-disk set. */

static double triangle_area(const mesh *m, size_t t, double n[3])
{
	double x[3];
	mesh_triangle_cross(m, t, x);
	double len = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
	if (n) {
		for (int k = 0; k < 3; k++)
			n[k] = len > 0 ? x[k] / len : 0;
	}
	return 0.5 * len;
}

double sample_surface_area(const mesh *m)
{
	double sum = 0;
	for (size_t t = 0; t < m->triangle_count; t++)
		sum += triangle_area(m, t, NULL);
	return sum;
}

void sample_candidates_free(sample_candidates *c)
{
	free(c->x);
	free(c->y);
	free(c->z);
	free(c->nx);
	free(c->ny);
	free(c->nz);
	free(c->object);
	free(c->order);
	memset(c, 0, sizeof *c);
}

drape_status sample_candidates_alloc(sample_candidates *c, size_t n,
                                     drape_error *err)
{
	size_t alloc = n ? n : 1;
	memset(c, 0, sizeof *c);
	c->count = n;
	c->x = malloc(alloc * sizeof *c->x);
	c->y = malloc(alloc * sizeof *c->y);
	c->z = malloc(alloc * sizeof *c->z);
	c->nx = malloc(alloc * sizeof *c->nx);
	c->ny = malloc(alloc * sizeof *c->ny);
	c->nz = malloc(alloc * sizeof *c->nz);
	c->object = malloc(alloc * sizeof *c->object);
	c->order = malloc(alloc * sizeof *c->order);
	if (!c->x || !c->y || !c->z || !c->nx || !c->ny || !c->nz ||
	    !c->object || !c->order) {
		sample_candidates_free(c);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
	}
	return DRAPE_OK;
}

/* LSD radix sort of (key, index) pairs by 32-bit key. */
int sample_radix_order(const uint32_t *key, size_t n, uint32_t *order)
{
	uint32_t *tmp = malloc((n ? n : 1) * sizeof *tmp);
	uint32_t *kbuf = malloc((n ? n : 1) * sizeof *kbuf);
	uint32_t *ktmp = malloc((n ? n : 1) * sizeof *ktmp);
	if (!tmp || !kbuf || !ktmp) {
		free(tmp);
		free(kbuf);
		free(ktmp);
		return -1;
	}
	for (size_t i = 0; i < n; i++) {
		order[i] = (uint32_t)i;
		kbuf[i] = key[i];
	}
	for (int shift = 0; shift < 32; shift += 8) {
		size_t count[257] = {0};
		for (size_t i = 0; i < n; i++)
			count[(kbuf[i] >> shift & 0xff) + 1]++;
		for (int b = 0; b < 256; b++)
			count[b + 1] += count[b];
		for (size_t i = 0; i < n; i++) {
			size_t d = count[kbuf[i] >> shift & 0xff]++;
			tmp[d] = order[i];
			ktmp[d] = kbuf[i];
		}
		memcpy(order, tmp, n * sizeof *order);
		memcpy(kbuf, ktmp, n * sizeof *kbuf);
	}
	free(tmp);
	free(kbuf);
	free(ktmp);
	return 0;
}

static drape_status make_candidates(const mesh *m, double density,
                                    uint64_t seed, int threads,
                                    sample_candidates *c, drape_error *err)
{
	size_t nt = m->triangle_count;
	size_t *first = malloc((nt + 1) * sizeof *first);
	if (!first)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
	/* stochastic rounding of each triangle's expected count */
	first[0] = 0;
	for (size_t t = 0; t < nt; t++) {
		double e = triangle_area(m, t, NULL) * density;
		double whole = floor(e);
		size_t n = (size_t)whole +
		           (hash_unit(seed ^ hash_mix64(2 * t)) < e - whole);
		first[t + 1] = first[t] + n;
		if (first[t + 1] > SAMPLE_MAX_CANDIDATES) {
			free(first);
			return err_fail(err, DRAPE_E_INPUT,
			                "too many deformation points for this "
			                "surface area: increase --r0 or lower "
			                "--points");
		}
	}
	size_t n = first[nt];
	char what[96];
	snprintf(what, sizeof what,
	         "sampling the points (%zu candidates for about %.3g points)",
	         n, (double)n * SAMPLE_DENSITY / SAMPLE_CANDIDATES_PER_AREA);
	drape_status st =
	    memory_budget_check((double)n * BUDGET_BYTES_PER_CANDIDATE, what,
	                        "lower --points or raise --r0", err);
	if (st) {
		free(first);
		return st;
	}
	st = sample_candidates_alloc(c, n, err);
	uint32_t *key = st ? NULL : malloc((n ? n : 1) * sizeof *key);
	if (st || !key) {
		free(first);
		sample_candidates_free(c);
		return st ? st
		          : err_fail(err, DRAPE_E_NOMEM,
		                     "out of memory sampling");
	}
	/* Counter-based randomness: the same points for any thread count. */
#pragma omp parallel for schedule(static) num_threads(threads)
	for (size_t t = 0; t < nt; t++) {
		const double *a = m->xyz + 3 * m->tri[3 * t];
		const double *b = m->xyz + 3 * m->tri[3 * t + 1];
		const double *cc = m->xyz + 3 * m->tri[3 * t + 2];
		double nrm[3];
		triangle_area(m, t, nrm);
		for (size_t i = first[t]; i < first[t + 1]; i++) {
			uint64_t h = hash_mix64(seed ^ hash_mix64(2 * i + 1));
			double r1 = sqrt(hash_unit(h)),
			       r2 = hash_unit(h ^ 0x5851f42d4c957f2dull);
			double wa = 1 - r1, wb = r1 * (1 - r2), wc = r1 * r2;
			c->x[i] = (float)(wa * a[0] + wb * b[0] + wc * cc[0]);
			c->y[i] = (float)(wa * a[1] + wb * b[1] + wc * cc[1]);
			c->z[i] = (float)(wa * a[2] + wb * b[2] + wc * cc[2]);
			c->nx[i] = (float)nrm[0];
			c->ny[i] = (float)nrm[1];
			c->nz[i] = (float)nrm[2];
			c->object[i] = (int32_t)m->object[t];
			key[i] = (uint32_t)(hash_mix64(h) >> 32);
		}
	}
	free(first);
	int failed = sample_radix_order(key, n, c->order);
	free(key);
	if (failed) {
		sample_candidates_free(c);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
	}
	return DRAPE_OK;
}

/*
 * Greedy selection: visits `order` (ids into x/y/z), accepting an id when
 * no accepted point is closer than r.  The ids in `keep` (n_keep of them)
 * are accepted first unconditionally.  Writes accepted ids to out, in
 * acceptance order, and returns their number.
 */
static drape_status greedy(const float *x, const float *y, const float *z,
                           size_t n, const uint32_t *keep, size_t n_keep,
                           const uint32_t *order, size_t n_order, double r,
                           uint32_t *out, size_t *n_out, drape_error *err)
{
	point_hash h;
	drape_status st = point_hash_init(&h, r, n, x, y, z, err);
	if (st)
		return st;
	size_t k = 0;
	int failed = 0;
	for (size_t i = 0; i < n_keep; i++) {
		failed |= point_hash_insert(&h, keep[i]);
		out[k++] = keep[i];
	}
	for (size_t i = 0; i < n_order && !failed; i++) {
		uint32_t id = order[i];
		double p[3] = {x[id], y[id], z[id]};
		if (point_hash_any_within(&h, p, r, UINT32_MAX))
			continue;
		failed |= point_hash_insert(&h, id);
		out[k++] = id;
	}
	point_hash_free(&h);
	if (failed)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
	*n_out = k;
	return DRAPE_OK;
}

/* Spreads the low 21 bits of v to every third bit. */
static uint64_t spread3(uint64_t v)
{
	v &= 0x1fffff;
	v = (v | v << 32) & 0x1f00000000ffffull;
	v = (v | v << 16) & 0x1f0000ff0000ffull;
	v = (v | v << 8) & 0x100f00f00f00f00full;
	v = (v | v << 4) & 0x10c30c30c30c30c3ull;
	v = (v | v << 2) & 0x1249249249249249ull;
	return v;
}

typedef struct keyed {
	uint64_t key;
	uint32_t id;
} keyed;

static int by_key(const void *a, const void *b)
{
	const keyed *p = a, *q = b;
	if (p->key != q->key)
		return p->key < q->key ? -1 : 1;
	return p->id < q->id ? -1 : p->id > q->id;
}

static drape_status morton_sort_levels(const double lo[3], const double hi[3],
                                       const float *x, const float *y,
                                       const float *z, uint32_t *ids,
                                       const size_t *level_end, int levels,
                                       drape_error *err)
{
	double ext = 0;
	for (int a = 0; a < 3; a++)
		ext = hi[a] - lo[a] > ext ? hi[a] - lo[a] : ext;
	double scale = ext > 0 ? 2097151.0 / ext : 0;
	size_t n = level_end[levels - 1];
	keyed *k = malloc((n ? n : 1) * sizeof *k);
	if (!k)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
	size_t start = 0;
	for (int j = 0; j < levels; j++) {
		size_t end = level_end[j];
		for (size_t i = start; i < end; i++) {
			uint32_t id = ids[i];
			uint64_t qx = (uint64_t)((x[id] - lo[0]) * scale),
			         qy = (uint64_t)((y[id] - lo[1]) * scale),
			         qz = (uint64_t)((z[id] - lo[2]) * scale);
			k[i].key =
			    spread3(qx) | spread3(qy) << 1 | spread3(qz) << 2;
			k[i].id = id;
		}
		qsort(k + start, end - start, sizeof *k, by_key);
		for (size_t i = start; i < end; i++)
			ids[i] = k[i].id;
		start = end;
	}
	free(k);
	return DRAPE_OK;
}

drape_status sample_hierarchy(const mesh *m, struct drape_bake *b, int threads,
                              const drape_progress *progress, drape_error *err)
{
	if (!(b->rM > 0))
		return err_fail(err, DRAPE_E_INVALID, "bad sampling settings");
	if (threads <= 0)
		threads = omp_get_max_threads();
	if (progress_report(progress, "sampling", 0, (uint64_t)b->levels + 1))
		return err_fail(err, DRAPE_E_CANCELLED, "cancelled");
	double lo[3] = {INFINITY, INFINITY, INFINITY},
	       hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (size_t v = 0; v < m->vertex_count; v++)
		for (int a = 0; a < 3; a++) {
			double t = m->xyz[3 * v + a];
			lo[a] = t < lo[a] ? t : lo[a];
			hi[a] = t > hi[a] ? t : hi[a];
		}
	sample_candidates c;
	double density = SAMPLE_CANDIDATES_PER_AREA / (b->rM * b->rM);
	drape_status st =
	    make_candidates(m, density, b->seed, threads, &c, err);
	if (st)
		return st;
	st = sample_hierarchy_of(&c, lo, hi, b, progress, err);
	sample_candidates_free(&c);
	return st;
}

drape_status sample_hierarchy_of(const sample_candidates *cand,
                                 const double lo[3], const double hi[3],
                                 struct drape_bake *b,
                                 const drape_progress *progress,
                                 drape_error *err)
{
	const int L = b->levels;
	if (L < 1 || L > DRAPE_MAX_LEVELS || !(b->rM > 0))
		return err_fail(err, DRAPE_E_INVALID, "bad sampling settings");
	const sample_candidates c = *cand;
	drape_status st = DRAPE_OK;

	/* G: the finest level, a Poisson-disk set of radius rM. */
	uint32_t *g = malloc((c.count ? c.count : 1) * sizeof *g);
	uint32_t *level_ids =
	    malloc((c.count ? c.count : 1) * sizeof *level_ids);
	uint32_t *prev = malloc((c.count ? c.count : 1) * sizeof *prev);
	int8_t *level_of = malloc(c.count ? c.count : 1);
	size_t ng = 0, nprev = 0;
	if (!g || !level_ids || !prev || !level_of) {
		st = err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
		goto done;
	}
	st = greedy(c.x, c.y, c.z, c.count, NULL, 0, c.order, c.count, b->rM, g,
	            &ng, err);
	if (st)
		goto done;
	if (!ng) {
		/* a bake without points cannot be edited: say why now, not at
		 * the first solve */
		double d = 0;
		for (int a = 0; a < 3; a++)
			d += (hi[a] - lo[a]) * (hi[a] - lo[a]);
		st = err_fail(err, DRAPE_E_INPUT,
		              "no deformation points: the point spacing (r0 "
		              "%g, finest %g) leaves none on surfaces %g "
		              "across; give a smaller --r0, or none",
		              b->r0, b->rM, sqrt(d));
		goto done;
	}
	if (progress_report(progress, "sampling", 1, (uint64_t)L + 1)) {
		st = err_fail(err, DRAPE_E_CANCELLED, "cancelled");
		goto done;
	}
	memset(level_of, -1, c.count);

	/* H_0 ... H_{L-2} chosen from G, each containing the coarser one. */
	for (int j = 0; j < L; j++) {
		size_t n;
		if (j == L - 1) {
			memcpy(level_ids, prev, nprev * sizeof *prev);
			n = nprev;
			for (size_t i = 0; i < ng; i++)
				if (level_of[g[i]] < 0)
					level_ids[n++] = g[i];
		} else {
			st =
			    greedy(c.x, c.y, c.z, c.count, prev, nprev, g, ng,
			           bake_level_radius(b, j), level_ids, &n, err);
			if (st)
				goto done;
		}
		for (size_t i = nprev; i < n; i++)
			level_of[level_ids[i]] = (int8_t)j;
		b->level_end[j] = n;
		memcpy(prev, level_ids, n * sizeof *prev);
		nprev = n;
		if (progress_report(progress, "sampling", (uint64_t)j + 2,
		                    (uint64_t)L + 1)) {
			st = err_fail(err, DRAPE_E_CANCELLED, "cancelled");
			goto done;
		}
	}

	/* prev now lists G level-major: coarsest points first.  Within each
	 * level, order the points along a Morton curve, so that neighbours in
	 * space are near in memory for the solver's and the map's loops. */
	st = morton_sort_levels(lo, hi, c.x, c.y, c.z, prev, b->level_end, L,
	                        err);
	if (st)
		goto done;
	st = bake_alloc_points(b, nprev, err);
	if (st)
		goto done;
	for (size_t i = 0; i < nprev; i++) {
		uint32_t id = prev[i];
		b->px[i] = c.x[id];
		b->py[i] = c.y[id];
		b->pz[i] = c.z[id];
		b->nx[i] = c.nx[id];
		b->ny[i] = c.ny[id];
		b->nz[i] = c.nz[id];
		b->object[i] = c.object[id];
	}
done:
	free(g);
	free(level_ids);
	free(prev);
	free(level_of);
	return st;
}

double sample_min_distance(const struct drape_bake *b, int level,
                           drape_error *err)
{
	if (level < 0 || level >= b->levels)
		return NAN;
	size_t n = b->level_end[level];
	double r = bake_level_radius(b, level);
	point_hash h;
	if (point_hash_init(&h, 2 * r, n, b->px, b->py, b->pz, err))
		return NAN;
	for (size_t i = 0; i < n; i++)
		if (point_hash_insert(&h, (uint32_t)i)) {
			point_hash_free(&h);
			err_fail(err, DRAPE_E_NOMEM,
			         "out of memory for a point hash");
			return NAN;
		}
	double best = INFINITY;
	for (size_t i = 0; i < n; i++) {
		double d2 = point_hash_nearest2(&h, (uint32_t)i);
		if (d2 < best)
			best = d2;
	}
	point_hash_free(&h);
	return sqrt(best);
}
