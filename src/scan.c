/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Tri-dexel sampling of surfaces known only through rays (drape_scan). */
#include "scan.h"

#include "bake_internal.h"
#include "error_internal.h"
#include "hash.h"
#include "memory_budget.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Rays per voxel along each axis of a ray lattice. */
#define RAYS_PER_VOXEL 2.0
/* A backdrop's box is this many times the others' size away from them on
 * every side. */
#define BACKDROP_RATIO 4.0
/* The rows of rays between progress reports. */
#define ROWS_PER_STEP 256
#define HITS_START 64

/* ---- the box ------------------------------------------------------------- */

static double longest_side(const double lo[3], const double hi[3])
{
	double e = 0;
	for (int a = 0; a < 3; a++)
		e = hi[a] - lo[a] > e ? hi[a] - lo[a] : e;
	return e;
}

static drape_status check_surfaces(const drape_surfaces *s, drape_error *err)
{
	if (!s || !s->intersect || (s->object_count && !s->objects))
		return err_fail(err, DRAPE_E_INVALID, "no surfaces to scan");
	if (s->object_count == 0)
		return err_fail(err, DRAPE_E_INPUT, "the scene has no objects");
	if (s->object_count >= UINT32_MAX / 2)
		return err_fail(err, DRAPE_E_INPUT, "too many objects");
	return DRAPE_OK;
}

/* Bounds that can size the box: finite, not empty. */
static int has_bounds(const drape_surface_object *o)
{
	for (int a = 0; a < 3; a++)
		if (!isfinite(o->bounds_min[a]) ||
		    !isfinite(o->bounds_max[a]) ||
		    o->bounds_max[a] < o->bounds_min[a])
			return 0;
	return 1;
}

/* The bounds of the finite objects (and of infinite ones' finite parts)
 * other than skip (SIZE_MAX: none); backdrops left out. */
static int others_bounds(const drape_surfaces *s, const uint8_t *clipped,
                         size_t skip, double lo[3], double hi[3])
{
	int any = 0;
	for (int a = 0; a < 3; a++) {
		lo[a] = INFINITY;
		hi[a] = -INFINITY;
	}
	for (size_t i = 0; i < s->object_count; i++) {
		if (i == skip || clipped[i] == 2 || !has_bounds(&s->objects[i]))
			continue;
		any = 1;
		for (int a = 0; a < 3; a++) {
			lo[a] = fmin(lo[a], s->objects[i].bounds_min[a]);
			hi[a] = fmax(hi[a], s->objects[i].bounds_max[a]);
		}
	}
	return any;
}

/* Infinite objects and backdrops (a box holding all the others, farther
 * from them on every side than BACKDROP_RATIO times their size: a sky
 * sphere) are clipped to the box;
 * the box is the others' bounds grown by the margin, unless given. */
static drape_status choose_box(const drape_surfaces *s, const double *given,
                               uint8_t *clipped, double box[6],
                               drape_error *err)
{
	uint8_t *seen = calloc(s->object_count + 1, 1);
	if (!seen)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	for (size_t i = 0; i < s->object_count; i++)
		clipped[i] =
		    s->objects[i].infinite || !has_bounds(&s->objects[i]);
	/* the smallest first: each object far from all the smaller ones kept
	 * so far on every side is a backdrop (a room's floor touches its
	 * furniture, a sky sphere, or two, touch nothing) */
	double core_lo[3], core_hi[3];
	int core = 0;
	for (;;) {
		size_t next = SIZE_MAX;
		double size = INFINITY;
		for (size_t i = 0; i < s->object_count; i++) {
			double l = longest_side(s->objects[i].bounds_min,
			                        s->objects[i].bounds_max);
			if (clipped[i] || seen[i] ||
			    !has_bounds(&s->objects[i]))
				continue;
			if (l < size) {
				size = l;
				next = i;
			}
		}
		if (next == SIZE_MAX)
			break;
		seen[next] = 1;
		const drape_surface_object *o = &s->objects[next];
		double gap = core ? INFINITY : -INFINITY;
		for (int a = 0; core && a < 3; a++) {
			gap = fmin(gap, core_lo[a] - o->bounds_min[a]);
			gap = fmin(gap, o->bounds_max[a] - core_hi[a]);
		}
		if (core &&
		    gap > BACKDROP_RATIO * longest_side(core_lo, core_hi)) {
			clipped[next] = 2;
			continue;
		}
		for (int a = 0; a < 3; a++) {
			core_lo[a] = core ? fmin(core_lo[a], o->bounds_min[a])
			                  : o->bounds_min[a];
			core_hi[a] = core ? fmax(core_hi[a], o->bounds_max[a])
			                  : o->bounds_max[a];
		}
		core = 1;
	}
	free(seen);
	if (given) {
		for (int a = 0; a < 3; a++)
			if (!isfinite(given[a]) || !isfinite(given[a + 3]) ||
			    !(given[a + 3] > given[a]))
				return err_fail(
				    err, DRAPE_E_INVALID,
				    "the box must have x0 < x1, y0 < "
				    "y1 and z0 < z1");
		memcpy(box, given, 6 * sizeof *box);
		return DRAPE_OK;
	}
	double lo[3], hi[3];
	if (!others_bounds(s, clipped, SIZE_MAX, lo, hi))
		return err_fail(
		    err, DRAPE_E_INPUT,
		    "the scene has no finite object to size the bake "
		    "by: give the box (--box x0,y0,z0,x1,y1,z1)");
	double margin = DRAPE_SCAN_MARGIN * longest_side(lo, hi);
	if (!(margin > 0))
		return err_fail(
		    err, DRAPE_E_INPUT,
		    "the finite objects have no extent: give the box "
		    "(--box x0,y0,z0,x1,y1,z1)");
	for (int a = 0; a < 3; a++) {
		box[a] = lo[a] - margin;
		box[a + 3] = hi[a] + margin;
	}
	return DRAPE_OK;
}

drape_status drape_surfaces_box(const drape_surfaces *s, double box[6],
                                drape_error *err)
{
	drape_error_clear(err);
	drape_status st = check_surfaces(s, err);
	if (st)
		return st;
	uint8_t *clipped = calloc(s->object_count, 1);
	if (!clipped)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	st = choose_box(s, NULL, clipped, box, err);
	free(clipped);
	return st;
}

/* ---- rays along the axes ------------------------------------------------- */

typedef struct row {
	size_t object;
	int axis;
	int64_t i, j0, j1; /* lattice cells: i along axis+1, j along axis+2 */
} row;

typedef struct row_samples {
	size_t count, capacity;
	double *xyz;
	float *normal;
	float *area;
	thin_walls walls; /* what the row's rays crossed */
} row_samples;

static int row_push(row_samples *r, const double p[3], const double n[3],
                    float area)
{
	if (r->count == r->capacity) {
		size_t cap = r->capacity ? 2 * r->capacity : 64;
		double *xyz = realloc(r->xyz, 3 * cap * sizeof *xyz);
		if (xyz)
			r->xyz = xyz;
		float *nn = realloc(r->normal, 3 * cap * sizeof *nn);
		if (nn)
			r->normal = nn;
		float *ar = realloc(r->area, cap * sizeof *ar);
		if (ar)
			r->area = ar;
		if (!xyz || !nn || !ar)
			return -1;
		r->capacity = cap;
	}
	memcpy(r->xyz + 3 * r->count, p, 3 * sizeof *p);
	for (int k = 0; k < 3; k++)
		r->normal[3 * r->count + k] = (float)n[k];
	r->area[r->count++] = area;
	return 0;
}

/* The axis a hit is sampled from: the largest normal component, the
 * lowest axis on a tie, so that every patch is kept exactly once. */
static int dominant_axis(const double n[3])
{
	double ax = fabs(n[0]), ay = fabs(n[1]), az = fabs(n[2]);
	if (ax >= ay && ax >= az)
		return 0;
	return ay >= az ? 1 : 2;
}

typedef struct scan_worker {
	drape_surface_hit *hits;
	thin_hit *along; /* the same hits, as thin_walls_of_ray reads them */
	int capacity, along_capacity;
} scan_worker;

/* All hits of one object along one ray, growing the worker's room. */
static int ray_hits(const drape_surfaces *s, scan_worker *w, int thread,
                    size_t object, const double o[3], const double d[3],
                    double t_max)
{
	for (;;) {
		int n = s->intersect(s->user, thread, object, o, d, t_max,
		                     w->hits, w->capacity);
		if (n <= w->capacity)
			return n;
		drape_surface_hit *grown =
		    realloc(w->hits, (size_t)n * sizeof *grown);
		if (!grown)
			return -2;
		w->hits = grown;
		w->capacity = n;
	}
}

/*
 * Whether a hit is hidden inside other objects on both sides of its
 * surface, half a voxel off: the part of a floor inside a ball sunk into
 * it, not the floor under a box standing on it (their faces touch, and a
 * hole cut there would be an open edge that the edits feel).
 */
static int hidden_at(const struct drape_scan *sc, int thread, size_t object,
                     const double p[3], const double n[3])
{
	const drape_surfaces *s = sc->surfaces;
	if (!s->hidden)
		return 0;
	for (int side = -1; side <= 1; side += 2) {
		double q[3];
		for (int a = 0; a < 3; a++)
			q[a] = p[a] + side * 0.5 * sc->voxel * n[a];
		if (!s->hidden(s->user, thread, object, q))
			return 0;
	}
	return 1;
}

/* One row of parallel rays; 0, -1 (the surfaces failed), -2 (memory). */
static int scan_row(const struct drape_scan *sc, const row *r, scan_worker *w,
                    int thread, row_samples *out)
{
	const int a = r->axis, b = (a + 1) % 3, c = (a + 2) % 3;
	const double h = sc->spacing, *box = sc->box;
	const double lead = sc->voxel;
	const double t_max = box[a + 3] - box[a] + 2 * lead;
	const uint64_t seed = sc->opt.seed;
	for (int64_t j = r->j0; j < r->j1; j++) {
		/* jittered in its cell: no lattice pattern in the points */
		uint64_t key = hash_mix64(
		    seed ^ hash_mix64(((uint64_t)r->object << 40) ^
		                      ((uint64_t)a << 62) ^
		                      ((uint64_t)r->i << 20) ^ (uint64_t)j));
		double o[3], d[3] = {0, 0, 0};
		o[a] = box[a] - lead;
		o[b] = box[b] + ((double)r->i + hash_unit(key)) * h;
		o[c] = box[c] + ((double)j + hash_unit(key ^ 0x9e37ull)) * h;
		d[a] = 1;
		if (o[b] > box[b + 3] || o[c] > box[c + 3])
			continue;
		int n =
		    ray_hits(sc->surfaces, w, thread, r->object, o, d, t_max);
		if (n < 0)
			return n == -1 ? -1 : -2;
		if (n > w->along_capacity) {
			thin_hit *grown =
			    realloc(w->along, (size_t)n * sizeof *grown);
			if (!grown)
				return -2;
			w->along = grown;
			w->along_capacity = n;
		}
		for (int k = 0; k < n; k++) {
			const drape_surface_hit *hit = &w->hits[k];
			double len = sqrt(hit->normal[0] * hit->normal[0] +
			                  hit->normal[1] * hit->normal[1] +
			                  hit->normal[2] * hit->normal[2]);
			double p[3] = {o[0], o[1], o[2]};
			p[a] += hit->t;
			thin_hit *along = &w->along[k];
			along->t = hit->t;
			along->axial = 0;
			along->area = 0;
			if (!(len > 0) || !isfinite(len) || !isfinite(p[a]) ||
			    p[a] < box[a] || p[a] > box[a + 3])
				continue;
			double nn[3] = {hit->normal[0] / len,
			                hit->normal[1] / len,
			                hit->normal[2] / len};
			along->axial = (float)nn[a];
			if (dominant_axis(nn) != a)
				continue;
			if (hidden_at(sc, thread, r->object, p, nn))
				continue;
			float area = (float)(h * h / fabs(nn[a]));
			if (row_push(out, p, nn, area))
				return -2;
			along->area = area;
		}
		thin_walls_of_ray(w->along, (size_t)n, 2 * sc->voxel,
		                  &out->walls);
	}
	return 0;
}

/* The rows of every object's rays, object by object, axis by axis. */
static row *plan_rows(const struct drape_scan *sc, size_t *count)
{
	const drape_surfaces *s = sc->surfaces;
	const double h = sc->spacing;
	size_t n = 0, cap = 0;
	row *rows = NULL;
	for (size_t obj = 0; obj < s->object_count; obj++) {
		double lo[3], hi[3];
		for (int a = 0; a < 3; a++) {
			lo[a] = sc->box[a];
			hi[a] = sc->box[a + 3];
			if (!sc->clipped[obj]) {
				lo[a] =
				    fmax(lo[a], s->objects[obj].bounds_min[a]);
				hi[a] =
				    fmin(hi[a], s->objects[obj].bounds_max[a]);
			}
		}
		if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2])
			continue;
		for (int a = 0; a < 3; a++) {
			int b = (a + 1) % 3, c = (a + 2) % 3;
			int64_t i0 = (int64_t)floor((lo[b] - sc->box[b]) / h),
			        i1 = (int64_t)ceil((hi[b] - sc->box[b]) / h),
			        j0 = (int64_t)floor((lo[c] - sc->box[c]) / h),
			        j1 = (int64_t)ceil((hi[c] - sc->box[c]) / h);
			for (int64_t i = i0 < 0 ? 0 : i0; i < i1; i++) {
				if (n == cap) {
					cap = cap ? 2 * cap : 1024;
					row *grown =
					    realloc(rows, cap * sizeof *rows);
					if (!grown) {
						free(rows);
						return NULL;
					}
					rows = grown;
				}
				rows[n++] =
				    (row){obj, a, i, j0 < 0 ? 0 : j0, j1};
			}
		}
	}
	*count = n;
	return rows ? rows : malloc(sizeof *rows);
}

static void samples_free(scan_samples *s)
{
	free(s->x);
	free(s->y);
	free(s->z);
	free(s->nx);
	free(s->ny);
	free(s->nz);
	free(s->area_of);
	free(s->object);
	memset(s, 0, sizeof *s);
}

/* Gathers the rows' samples in row order: the same for any thread count.
 * per_object, walls (may be NULL): each object's count and walls. */
static drape_status gather_rows(const row *rows, row_samples *out,
                                size_t n_rows, scan_samples *s,
                                uint64_t *per_object, thin_walls *walls,
                                double *area, drape_error *err)
{
	size_t total = 0;
	for (size_t r = 0; r < n_rows; r++)
		total += out[r].count;
	if (total > SAMPLE_MAX_CANDIDATES)
		return err_fail(err, DRAPE_E_INPUT,
		                "%zu surface samples: too many for one bake "
		                "(lower --resolution or --points)",
		                total);
	size_t alloc = total ? total : 1;
	s->x = malloc(alloc * sizeof *s->x);
	s->y = malloc(alloc * sizeof *s->y);
	s->z = malloc(alloc * sizeof *s->z);
	s->nx = malloc(alloc * sizeof *s->nx);
	s->ny = malloc(alloc * sizeof *s->ny);
	s->nz = malloc(alloc * sizeof *s->nz);
	s->area_of = malloc(alloc * sizeof *s->area_of);
	s->object = malloc(alloc * sizeof *s->object);
	if (!s->x || !s->y || !s->z || !s->nx || !s->ny || !s->nz ||
	    !s->area_of || !s->object)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for %zu surface samples", total);
	size_t k = 0;
	double sum = 0;
	for (size_t r = 0; r < n_rows; r++) {
		const row_samples *rs = &out[r];
		for (size_t i = 0; i < rs->count; i++, k++) {
			s->x[k] = rs->xyz[3 * i];
			s->y[k] = rs->xyz[3 * i + 1];
			s->z[k] = rs->xyz[3 * i + 2];
			s->nx[k] = rs->normal[3 * i];
			s->ny[k] = rs->normal[3 * i + 1];
			s->nz[k] = rs->normal[3 * i + 2];
			s->area_of[k] = rs->area[i];
			s->object[k] = (uint32_t)rows[r].object;
			sum += rs->area[i];
		}
		if (per_object)
			per_object[rows[r].object] += rs->count;
		if (walls) {
			thin_walls *w = &walls[rows[r].object];
			w->area += rs->walls.area;
			w->thin_area += rs->walls.thin_area;
			w->gap_area += rs->walls.gap_area;
		}
	}
	s->count = total;
	if (area)
		*area = sum;
	return DRAPE_OK;
}

/* Casts every row's rays at the scan's spacing into s; the grid's set
 * also counts each object's samples and the area. */
static drape_status cast_rays(struct drape_scan *sc, scan_samples *s,
                              int threads, const drape_progress *progress,
                              drape_error *err)
{
	size_t n_rows = 0;
	row *rows = plan_rows(sc, &n_rows);
	row_samples *out = rows ? calloc(n_rows + 1, sizeof *out) : NULL;
	scan_worker *workers = calloc((size_t)threads, sizeof *workers);
	drape_status st = DRAPE_OK;
	if (!rows || !out || !workers) {
		st = err_fail(err, DRAPE_E_NOMEM, "out of memory scanning");
		goto done;
	}
	int failed = 0;
	for (size_t start = 0; start < n_rows && !failed;
	     start += ROWS_PER_STEP) {
		if (progress_report(progress, "scan", start, n_rows)) {
			st = err_fail(err, DRAPE_E_CANCELLED, "cancelled");
			goto done;
		}
		size_t end = start + ROWS_PER_STEP < n_rows
		                 ? start + ROWS_PER_STEP
		                 : n_rows;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)             \
    reduction(min                                                              \
              : failed)
		for (size_t r = start; r < end; r++) {
			int t = omp_get_thread_num();
			int rc =
			    scan_row(sc, &rows[r], &workers[t], t, &out[r]);
			failed = rc < failed ? rc : failed;
		}
	}
	if (failed == -1)
		st = err_fail(err, DRAPE_E_INPUT,
		              "the renderer could not intersect a ray with the "
		              "scene");
	else if (failed)
		st = err_fail(err, DRAPE_E_NOMEM, "out of memory scanning");
	if (!st) {
		progress_report(progress, "scan", n_rows, n_rows);
		samples_free(s);
		int counting = s == &sc->grid;
		if (counting) {
			memset(sc->object_samples, 0,
			       sc->object_count * sizeof *sc->object_samples);
			memset(sc->walls, 0,
			       sc->object_count * sizeof *sc->walls);
		}
		st = gather_rows(rows, out, n_rows, s,
		                 counting ? sc->object_samples : NULL,
		                 counting ? sc->walls : NULL,
		                 counting ? &sc->area : NULL, err);
	}
done:
	for (size_t r = 0; out && r < n_rows; r++) {
		free(out[r].xyz);
		free(out[r].normal);
		free(out[r].area);
	}
	for (int t = 0; workers && t < threads; t++) {
		free(workers[t].hits);
		free(workers[t].along);
	}
	free(workers);
	free(out);
	free(rows);
	return st;
}

/* ---- the scan ------------------------------------------------------------ */

/* A scan finer than this is first cast at it, to estimate what the full
 * scan will hold: its sample count grows as the square of the resolution
 * (a sphere on a plane at 16384 grew by 60 MB a second, into gigabytes,
 * before anything refused it). */
#define PROBE_RESOLUTION 256

/* The full scan's samples and its grid's band voxels, estimated from a
 * scan PROBE_RESOLUTION across (1/64 of the rays at 2048), and refused up
 * front when they would not fit. */
static drape_status probe_scan(struct drape_scan *sc, int threads,
                               drape_error *err)
{
	const double ratio = sc->opt.resolution / (double)PROBE_RESOLUTION;
	if (ratio <= 4)
		return DRAPE_OK; /* the probe would cost a sixteenth */
	scan_samples probe = {0};
	const double full = sc->spacing;
	sc->spacing = full * ratio;
	drape_status st = cast_rays(sc, &probe, threads, NULL, err);
	sc->spacing = full;
	double area = 0;
	for (size_t i = 0; i < probe.count; i++)
		area += probe.area_of[i];
	const double samples = (double)probe.count * ratio * ratio;
	samples_free(&probe);
	if (st)
		return st;
	if (samples > (double)SAMPLE_MAX_CANDIDATES)
		return err_fail(err, DRAPE_E_INPUT,
		                "resolution %d would take about %.3g surface "
		                "samples, more than one bake holds (%.3g): "
		                "lower --resolution",
		                sc->opt.resolution, samples,
		                (double)SAMPLE_MAX_CANDIDATES);
	const double voxels = memory_band_voxels(area, sc->voxel, sc->opt.band);
	char what[160];
	snprintf(what, sizeof what,
	         "resolution %d (about %.3g surface samples, %.3g voxels in "
	         "the band)",
	         sc->opt.resolution, samples, voxels);
	return memory_budget_check(samples * BUDGET_BYTES_PER_SCAN_SAMPLE +
	                               voxels * BUDGET_BYTES_PER_BAND_VOXEL,
	                           what, "lower --resolution", err);
}

/* The spacing of the points from the sampled area; where the finest
 * points are closer than the rays allow, a finer scan. */
static drape_status choose_point_spacing(struct drape_scan *sc, double *want,
                                         drape_error *err)
{
	double lo[3], hi[3], diag2 = 0;
	for (int a = 0; a < 3; a++) {
		lo[a] = INFINITY;
		hi[a] = -INFINITY;
	}
	const scan_samples *g = &sc->grid;
	for (size_t i = 0; i < g->count; i++) {
		const double p[3] = {g->x[i], g->y[i], g->z[i]};
		for (int a = 0; a < 3; a++) {
			lo[a] = fmin(lo[a], p[a]);
			hi[a] = fmax(hi[a], p[a]);
		}
	}
	for (int a = 0; a < 3; a++)
		diag2 += g->count ? (hi[a] - lo[a]) * (hi[a] - lo[a]) : 0;
	drape_status st = bake_choose_spacing(&sc->opt, sc->area, sqrt(diag2),
	                                      &sc->r0, &sc->levels, err);
	if (st)
		return st;
	sc->rM = sc->r0 / (double)(1u << (sc->levels - 1));
	*want = sc->rM / sqrt(SAMPLE_CANDIDATES_PER_AREA);
	return DRAPE_OK;
}

drape_status drape_scan_surfaces(const drape_surfaces *s, const double *box,
                                 const drape_bake_options *opt,
                                 const drape_progress *progress,
                                 drape_scan **out, drape_error *err)
{
	drape_error_clear(err);
	if (!out)
		return err_fail(err, DRAPE_E_INVALID, "no scan to return");
	*out = NULL;
	drape_status st = check_surfaces(s, err);
	if (st)
		return st;
	struct drape_scan *sc = calloc(1, sizeof *sc);
	if (!sc)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	sc->surfaces = s;
	if (opt)
		sc->opt = *opt;
	else
		drape_bake_options_init(&sc->opt);
	sc->object_count = s->object_count;
	sc->object_samples =
	    calloc(s->object_count, sizeof *sc->object_samples);
	sc->clipped = calloc(s->object_count, 1);
	sc->walls = calloc(s->object_count, sizeof *sc->walls);
	if (!sc->object_samples || !sc->clipped || !sc->walls)
		st = err_fail(err, DRAPE_E_NOMEM, "out of memory");
	if (!st)
		st = bake_check_options(&sc->opt, err);
	if (!st)
		st = choose_box(s, box, sc->clipped, sc->box, err);
	if (st) {
		drape_scan_free(sc);
		return st;
	}
	int threads =
	    sc->opt.threads > 0 ? sc->opt.threads : omp_get_max_threads();
	if (s->threads > 0 && threads > s->threads)
		threads = s->threads;
	sc->opt.threads = threads;
	sc->voxel = longest_side(sc->box, sc->box + 3) / sc->opt.resolution;
	sc->spacing = sc->voxel / RAYS_PER_VOXEL;
	double want = 0;
	st = probe_scan(sc, threads, err);
	if (!st)
		st = cast_rays(sc, &sc->grid, threads, progress, err);
	if (!st && sc->grid.count == 0)
		st = err_fail(err, DRAPE_E_INPUT,
		              "no surface inside the bake box (%g, %g, %g) - "
		              "(%g, %g, %g)",
		              sc->box[0], sc->box[1], sc->box[2], sc->box[3],
		              sc->box[4], sc->box[5]);
	if (!st)
		st = choose_point_spacing(sc, &want, err);
	/* Points finer than the rays: for them, rays as fine as they need
	 * (the count grows as the square: refuse what cannot fit). */
	if (!st && want < 0.5 * sc->spacing) {
		double grow = (sc->spacing / want) * (sc->spacing / want);
		double coarse = sc->spacing;
		const double fine = (double)sc->grid.count * grow;
		if (fine > (double)SAMPLE_MAX_CANDIDATES)
			st = err_fail(err, DRAPE_E_INPUT,
			              "the points asked for need about %.0f "
			              "surface samples: too many (lower "
			              "--points or raise --r0)",
			              fine);
		else
			st = memory_budget_check(
			    (fine + (double)sc->grid.count) *
			        BUDGET_BYTES_PER_SCAN_SAMPLE,
			    "the points asked for (a finer scan for them)",
			    "lower --points or raise --r0", err);
		if (!st) {
			sc->spacing = want;
			st = cast_rays(sc, &sc->fine, threads, progress, err);
			sc->spacing = coarse;
		}
	}
	if (st) {
		drape_scan_free(sc);
		return st;
	}
	*out = sc;
	return DRAPE_OK;
}

void drape_scan_box(const drape_scan *scan, double box[6])
{
	memcpy(box, scan->box, sizeof scan->box);
}

uint64_t drape_scan_object_samples(const drape_scan *scan, size_t object,
                                   int *clipped)
{
	if (!scan || object >= scan->object_count)
		return 0;
	if (clipped)
		*clipped = scan->clipped[object];
	return scan->object_samples[object];
}

double drape_scan_object_thin(const drape_scan *scan, size_t object,
                              double *thickness)
{
	if (thickness)
		*thickness = 0;
	if (!scan || object >= scan->object_count)
		return 0;
	const thin_walls *w = &scan->walls[object];
	if (!(w->thin_area > 0) || !(w->area > 0))
		return 0;
	if (thickness)
		*thickness = w->gap_area / w->thin_area;
	return w->thin_area / w->area;
}

static uint64_t hash_samples(uint64_t h, const scan_samples *s)
{
	h = hash_fnv1a64_update(h, &s->count, sizeof s->count);
	h = hash_fnv1a64_update(h, s->x, s->count * sizeof *s->x);
	h = hash_fnv1a64_update(h, s->y, s->count * sizeof *s->y);
	h = hash_fnv1a64_update(h, s->z, s->count * sizeof *s->z);
	h = hash_fnv1a64_update(h, s->nx, s->count * sizeof *s->nx);
	h = hash_fnv1a64_update(h, s->ny, s->count * sizeof *s->ny);
	h = hash_fnv1a64_update(h, s->nz, s->count * sizeof *s->nz);
	return hash_fnv1a64_update(h, s->object, s->count * sizeof *s->object);
}

uint64_t drape_scan_key(const drape_scan *sc)
{
	uint64_t h = HASH_FNV1A64_START;
	const char *version = drape_version();
	int32_t format = DRAPE_FORMAT_VERSION;
	h = hash_fnv1a64_update(h, version, strlen(version));
	h = hash_fnv1a64_update(h, &format, sizeof format);
	const drape_bake_options *o = &sc->opt;
	h = hash_fnv1a64_update(h, &o->resolution, sizeof o->resolution);
	h = hash_fnv1a64_update(h, &o->band, sizeof o->band);
	h = hash_fnv1a64_update(h, &o->r0, sizeof o->r0);
	h = hash_fnv1a64_update(h, &o->levels, sizeof o->levels);
	h = hash_fnv1a64_update(h, &o->points, sizeof o->points);
	h = hash_fnv1a64_update(h, &o->seed, sizeof o->seed);
	h = hash_fnv1a64_update(h, sc->box, sizeof sc->box);
	h = hash_samples(h, &sc->grid);
	h = hash_samples(h, &sc->fine);
	for (size_t i = 0; i < sc->object_count; i++) {
		const char *name = sc->surfaces->objects[i].name;
		if (name)
			h = hash_fnv1a64_update(h, name, strlen(name) + 1);
	}
	return h;
}

drape_status scan_candidates(const struct drape_scan *sc, uint64_t seed,
                             sample_candidates *c, drape_error *err)
{
	const scan_samples *s = sc->fine.count ? &sc->fine : &sc->grid;
	drape_status st = sample_candidates_alloc(c, s->count, err);
	uint32_t *key = st ? NULL : malloc((s->count + 1) * sizeof *key);
	if (st || !key) {
		sample_candidates_free(c);
		return st ? st
		          : err_fail(err, DRAPE_E_NOMEM,
		                     "out of memory sampling");
	}
	for (size_t i = 0; i < s->count; i++) {
		c->x[i] = (float)s->x[i];
		c->y[i] = (float)s->y[i];
		c->z[i] = (float)s->z[i];
		c->nx[i] = s->nx[i];
		c->ny[i] = s->ny[i];
		c->nz[i] = s->nz[i];
		c->object[i] = (int32_t)s->object[i];
		key[i] =
		    (uint32_t)(hash_mix64(seed ^ hash_mix64(2 * i + 1)) >> 32);
	}
	int failed = sample_radix_order(key, s->count, c->order);
	free(key);
	if (failed) {
		sample_candidates_free(c);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory sampling");
	}
	return DRAPE_OK;
}

void drape_scan_free(drape_scan *sc)
{
	if (!sc)
		return;
	samples_free(&sc->grid);
	samples_free(&sc->fine);
	free(sc->object_samples);
	free(sc->clipped);
	free(sc->walls);
	free(sc);
}
