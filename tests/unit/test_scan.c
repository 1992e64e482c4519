/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Scene bakes (drape_scan_surfaces, drape_bake_scan) against analytic
 * surfaces known only through rays, as a renderer serves them: a sphere,
 * a plane, a box, a capped cylinder, a torus and a CSG difference (a box
 * with a spherical dent).  The offset grid's closest points are compared
 * with the exact ones at every active voxel.
 */
#include "harness.h"

#include "../../src/bake_internal.h"

#include <stdint.h>
#include <time.h>

typedef struct shape shape;
struct shape {
	const char *name;
	/* all hits along o + t d, 0 < t < t_max */
	int (*hits)(const shape *s, const double o[3], const double d[3],
	            double t_max, drape_surface_hit *out, int cap);
	void (*closest)(const shape *s, const double q[3], double out[3]);
	double lo[3], hi[3];
	int infinite;
	double a, b; /* radii */
};

static double dot(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int push(drape_surface_hit *out, int n, int cap, double t, double t_max,
                const double nrm[3])
{
	if (!(t > 0 && t < t_max))
		return n;
	if (n < cap) {
		out[n].t = t;
		memcpy(out[n].normal, nrm, 3 * sizeof *nrm);
	}
	return n + 1;
}

/* ---- sphere at the origin, radius a ---- */

static int sphere_roots(double r, const double c[3], const double o[3],
                        const double d[3], double t[2])
{
	double oc[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
	double b = dot(oc, d), cc = dot(oc, oc) - r * r, disc = b * b - cc;
	if (disc <= 0)
		return 0;
	double s = sqrt(disc);
	t[0] = -b - s;
	t[1] = -b + s;
	return 2;
}

static int sphere_hits(const shape *s, const double o[3], const double d[3],
                       double t_max, drape_surface_hit *out, int cap)
{
	static const double c[3] = {0, 0, 0};
	double t[2];
	int n = 0;
	if (sphere_roots(s->a, c, o, d, t))
		for (int k = 0; k < 2; k++) {
			double p[3] = {o[0] + t[k] * d[0], o[1] + t[k] * d[1],
			               o[2] + t[k] * d[2]};
			n = push(out, n, cap, t[k], t_max, p);
		}
	return n;
}

static void sphere_closest(const shape *s, const double q[3], double out[3])
{
	double l = sqrt(dot(q, q));
	for (int k = 0; k < 3; k++)
		out[k] = s->a * q[k] / l;
}

/* ---- the plane z = 0 ---- */

static int plane_hits(const shape *s, const double o[3], const double d[3],
                      double t_max, drape_surface_hit *out, int cap)
{
	(void)s;
	static const double up[3] = {0, 0, 1};
	if (d[2] == 0)
		return 0;
	return push(out, 0, cap, -o[2] / d[2], t_max, up);
}

static void plane_closest(const shape *s, const double q[3], double out[3])
{
	(void)s;
	out[0] = q[0];
	out[1] = q[1];
	out[2] = 0;
}

/* ---- axis-aligned boxes ---- */

static int box_roots(const double lo[3], const double hi[3], const double o[3],
                     const double d[3], double t[2], int axis[2])
{
	double t0 = -INFINITY, t1 = INFINITY;
	int a0 = -1, a1 = -1;
	for (int a = 0; a < 3; a++) {
		if (d[a] == 0) {
			if (o[a] < lo[a] || o[a] > hi[a])
				return 0;
			continue;
		}
		double u = (lo[a] - o[a]) / d[a], v = (hi[a] - o[a]) / d[a];
		if (u > v) {
			double w = u;
			u = v;
			v = w;
		}
		if (u > t0) {
			t0 = u;
			a0 = a;
		}
		if (v < t1) {
			t1 = v;
			a1 = a;
		}
	}
	if (!(t0 < t1))
		return 0;
	t[0] = t0;
	t[1] = t1;
	axis[0] = a0;
	axis[1] = a1;
	return 2;
}

static int box_hits(const shape *s, const double o[3], const double d[3],
                    double t_max, drape_surface_hit *out, int cap)
{
	double t[2];
	int ax[2], n = 0;
	if (box_roots(s->lo, s->hi, o, d, t, ax))
		for (int k = 0; k < 2; k++) {
			/* outward, as povray-drape gives them: against the
			 * ray where it enters, along it where it leaves */
			double nrm[3] = {0, 0, 0};
			nrm[ax[k]] = (k ? 1 : -1) * (d[ax[k]] > 0 ? 1 : -1);
			n = push(out, n, cap, t[k], t_max, nrm);
		}
	return n;
}

/* The closest point on each face's rectangle, the nearest of them. */
static void box_closest_of(const double lo[3], const double hi[3],
                           const double q[3], double out[3])
{
	double best = INFINITY;
	for (int f = 0; f < 6; f++) {
		int a = f / 2;
		double p[3];
		for (int k = 0; k < 3; k++)
			p[k] = fmin(fmax(q[k], lo[k]), hi[k]);
		p[a] = f % 2 ? hi[a] : lo[a];
		double e[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
		if (dot(e, e) < best) {
			best = dot(e, e);
			memcpy(out, p, sizeof p);
		}
	}
}

static void box_closest(const shape *s, const double q[3], double out[3])
{
	box_closest_of(s->lo, s->hi, q, out);
}

/* ---- capped cylinder on z, radius a, z in [lo, hi] ---- */

static int cylinder_hits(const shape *s, const double o[3], const double d[3],
                         double t_max, drape_surface_hit *out, int cap)
{
	int n = 0;
	double A = d[0] * d[0] + d[1] * d[1], B = o[0] * d[0] + o[1] * d[1],
	       C = o[0] * o[0] + o[1] * o[1] - s->a * s->a;
	if (A > 0 && B * B - A * C > 0) {
		double r = sqrt(B * B - A * C);
		for (int k = -1; k <= 1; k += 2) {
			double t = (-B + k * r) / A, z = o[2] + t * d[2];
			double nrm[3] = {o[0] + t * d[0], o[1] + t * d[1], 0};
			if (z >= s->lo[2] && z <= s->hi[2])
				n = push(out, n, cap, t, t_max, nrm);
		}
	}
	if (d[2] != 0)
		for (int k = 0; k < 2; k++) {
			double z = k ? s->hi[2] : s->lo[2],
			       t = (z - o[2]) / d[2];
			double x = o[0] + t * d[0], y = o[1] + t * d[1];
			static const double up[3] = {0, 0, 1};
			if (x * x + y * y <= s->a * s->a)
				n = push(out, n, cap, t, t_max, up);
		}
	return n;
}

static void cylinder_closest(const shape *s, const double q[3], double out[3])
{
	double r = hypot(q[0], q[1]), ux = r > 0 ? q[0] / r : 1,
	       uy = r > 0 ? q[1] / r : 0;
	double z = fmin(fmax(q[2], s->lo[2]), s->hi[2]);
	double c[3][3] = {
	    {s->a * ux, s->a * uy, z}, {0, 0, s->lo[2]}, {0, 0, s->hi[2]}};
	double rr = fmin(r, s->a);
	for (int k = 1; k < 3; k++) {
		c[k][0] = rr * ux;
		c[k][1] = rr * uy;
	}
	double best = INFINITY;
	for (int k = 0; k < 3; k++) {
		double e[3] = {c[k][0] - q[0], c[k][1] - q[1], c[k][2] - q[2]};
		if (dot(e, e) < best) {
			best = dot(e, e);
			memcpy(out, c[k], sizeof c[k]);
		}
	}
}

/* ---- torus about z: major radius a, minor b ---- */

static double torus_f(const shape *s, const double p[3])
{
	double k = dot(p, p) + s->a * s->a - s->b * s->b;
	return k * k - 4 * s->a * s->a * (p[0] * p[0] + p[1] * p[1]);
}

static int torus_hits(const shape *s, const double o[3], const double d[3],
                      double t_max, drape_surface_hit *out, int cap)
{
	double t[2];
	int ax[2], n = 0;
	if (!box_roots(s->lo, s->hi, o, d, t, ax))
		return 0;
	double step = s->b / 64, t0 = fmax(t[0], 0), t1 = fmin(t[1], t_max);
	double p[3];
	for (int k = 0; k < 3; k++)
		p[k] = o[k] + t0 * d[k];
	double f0 = torus_f(s, p);
	for (double a = t0; a < t1; a += step) {
		double b = fmin(a + step, t1);
		for (int k = 0; k < 3; k++)
			p[k] = o[k] + b * d[k];
		double f1 = torus_f(s, p);
		if ((f0 < 0) != (f1 < 0)) {
			double lo = a, hi = b, flo = f0;
			for (int it = 0; it < 80; it++) {
				double mid = 0.5 * (lo + hi);
				for (int k = 0; k < 3; k++)
					p[k] = o[k] + mid * d[k];
				double fm = torus_f(s, p);
				if ((fm < 0) == (flo < 0)) {
					lo = mid;
					flo = fm;
				} else
					hi = mid;
			}
			double tt = 0.5 * (lo + hi);
			for (int k = 0; k < 3; k++)
				p[k] = o[k] + tt * d[k];
			double kk = dot(p, p) + s->a * s->a - s->b * s->b;
			double g[3] = {4 * kk * p[0] - 8 * s->a * s->a * p[0],
			               4 * kk * p[1] - 8 * s->a * s->a * p[1],
			               4 * kk * p[2]};
			n = push(out, n, cap, tt, t_max, g);
		}
		f0 = f1;
	}
	return n;
}

static void torus_closest(const shape *s, const double q[3], double out[3])
{
	double r = hypot(q[0], q[1]);
	double c[3] = {s->a * q[0] / r, s->a * q[1] / r, 0};
	double e[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
	double l = sqrt(dot(e, e));
	for (int k = 0; k < 3; k++)
		out[k] = c[k] + s->b * e[k] / l;
}

/* ---- difference: box [-1,1]^3 minus the sphere at (0,0,1) of radius a */

static const double dent_c[3] = {0, 0, 1};

static int inside_dent(const shape *s, const double p[3])
{
	double e[3] = {p[0] - dent_c[0], p[1] - dent_c[1], p[2] - dent_c[2]};
	return dot(e, e) < s->a * s->a;
}

static int dent_hits(const shape *s, const double o[3], const double d[3],
                     double t_max, drape_surface_hit *out, int cap)
{
	double t[2];
	int ax[2], n = 0;
	if (box_roots(s->lo, s->hi, o, d, t, ax))
		for (int k = 0; k < 2; k++) {
			double p[3] = {o[0] + t[k] * d[0], o[1] + t[k] * d[1],
			               o[2] + t[k] * d[2]};
			double nrm[3] = {0, 0, 0};
			nrm[ax[k]] = 1;
			if (!inside_dent(s, p))
				n = push(out, n, cap, t[k], t_max, nrm);
		}
	if (sphere_roots(s->a, dent_c, o, d, t))
		for (int k = 0; k < 2; k++) {
			double p[3] = {o[0] + t[k] * d[0], o[1] + t[k] * d[1],
			               o[2] + t[k] * d[2]};
			double nrm[3] = {p[0] - dent_c[0], p[1] - dent_c[1],
			                 p[2] - dent_c[2]};
			int in = 1;
			for (int a = 0; a < 3; a++)
				in &= p[a] > s->lo[a] && p[a] < s->hi[a];
			if (in)
				n = push(out, n, cap, t[k], t_max, nrm);
		}
	return n;
}

static void dent_closest(const shape *s, const double q[3], double out[3])
{
	double cand[3][3];
	int n = 0;
	box_closest_of(s->lo, s->hi, q, cand[n]);
	/* in the dent's disc on the top face: the rim instead */
	if (cand[n][2] == s->hi[2] && inside_dent(s, cand[n])) {
		double r = hypot(q[0], q[1]);
		cand[n][0] = r > 0 ? s->a * q[0] / r : s->a;
		cand[n][1] = r > 0 ? s->a * q[1] / r : 0;
	}
	n++;
	/* every face but the top one: the box's own nearest, when not top */
	double best_face = INFINITY;
	for (int f = 0; f < 5; f++) {
		int a = f / 2;
		double p[3];
		for (int k = 0; k < 3; k++)
			p[k] = fmin(fmax(q[k], s->lo[k]), s->hi[k]);
		p[a] = f % 2 ? s->hi[a] : s->lo[a];
		double e[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
		if (dot(e, e) < best_face) {
			best_face = dot(e, e);
			memcpy(cand[n], p, sizeof p);
		}
	}
	n++;
	/* the rim circle */
	double r = hypot(q[0], q[1]);
	double rim[3] = {r > 0 ? s->a * q[0] / r : s->a,
	                 r > 0 ? s->a * q[1] / r : 0, 1};
	double e[3] = {q[0] - dent_c[0], q[1] - dent_c[1], q[2] - dent_c[2]};
	double l = sqrt(dot(e, e));
	double sp[3] = {dent_c[0] + s->a * e[0] / l,
	                dent_c[1] + s->a * e[1] / l,
	                dent_c[2] + s->a * e[2] / l};
	memcpy(cand[n++], sp[2] <= s->hi[2] ? sp : rim, sizeof sp);
	double best = INFINITY;
	double all[4][3];
	memcpy(all, cand, sizeof cand);
	memcpy(all[3], rim, sizeof rim);
	for (int k = 0; k < 4; k++) {
		double d[3] = {all[k][0] - q[0], all[k][1] - q[1],
		               all[k][2] - q[2]};
		if (dot(d, d) < best) {
			best = dot(d, d);
			memcpy(out, all[k], sizeof all[k]);
		}
	}
}

/* ---- the renderer's side ---- */

static int intersect(void *user, int thread, size_t object, const double o[3],
                     const double d[3], double t_max, drape_surface_hit *hits,
                     int cap)
{
	(void)thread;
	const shape *s = ((const shape **)user)[object];
	return s->hits(s, o, d, t_max, hits, cap);
}

typedef struct scene {
	const shape *shapes[2];
	drape_surface_object objects[2];
	drape_surfaces surf;
} scene;

static void scene_of(scene *sc, const shape *a, const shape *b)
{
	memset(sc, 0, sizeof *sc);
	sc->shapes[0] = a;
	sc->shapes[1] = b;
	for (int i = 0; i < (b ? 2 : 1); i++) {
		const shape *s = sc->shapes[i];
		sc->objects[i].name = s->name;
		memcpy(sc->objects[i].bounds_min, s->lo, sizeof s->lo);
		memcpy(sc->objects[i].bounds_max, s->hi, sizeof s->hi);
		sc->objects[i].infinite = s->infinite;
	}
	sc->surf.object_count = b ? 2 : 1;
	sc->surf.objects = sc->objects;
	sc->surf.intersect = intersect;
	sc->surf.user = (void *)sc->shapes;
	sc->surf.threads = 8;
}

static drape_bake *bake_scene(const scene *sc, const double *box,
                              int resolution, int threads, double r0)
{
	drape_bake_options opt;
	drape_bake_options_init(&opt);
	opt.resolution = resolution;
	opt.r0 = r0;
	opt.threads = threads;
	drape_scan *scan = NULL;
	drape_bake *bake = NULL;
	drape_error err;
	if (drape_scan_surfaces(&sc->surf, box, &opt, NULL, &scan, &err)) {
		printf("# scan: %s\n", err.message);
		return NULL;
	}
	if (drape_bake_scan(scan, NULL, &bake, &err))
		printf("# bake: %s\n", err.message);
	drape_scan_free(scan);
	return bake;
}

/* The exact closest point over the scene's shapes. */
static void exact_closest(const scene *sc, const double q[3], double out[3])
{
	double best = INFINITY;
	for (size_t i = 0; i < sc->surf.object_count; i++) {
		double p[3];
		sc->shapes[i]->closest(sc->shapes[i], q, p);
		double e[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
		if (dot(e, e) < best) {
			best = dot(e, e);
			memcpy(out, p, sizeof p);
		}
	}
}

/* The grid against the exact closest points: the fraction of active voxels
 * within 0.1 voxel, the worst error in voxels; the points on the surface
 * (worst distance over the extent) and each level's spacing. */
static void check_accuracy(const scene *sc, const double *box, int resolution)
{
	struct timespec t0, t1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	/* points about a voxel apart: from the grid's own samples */
	drape_bake *bake = bake_scene(sc, box, resolution, 0, 0.4);
	clock_gettime(CLOCK_MONOTONIC, &t1);
	printf("# %s: baked in %.2f s\n", sc->shapes[0]->name,
	       (double)(t1.tv_sec - t0.tv_sec) +
	           1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
	CHECK(bake != NULL);
	if (!bake)
		return;
	drape_grid_view g;
	drape_bake_grid(bake, &g);
	double v = g.voxel_size, worst = 0;
	size_t active = 0, good = 0;
	for (size_t b = 0; b < g.brick_count; b++)
		for (unsigned o = 0; o < DRAPE_BRICK_VOXELS; o++) {
			if (!(g.mask[8 * b + (o >> 6)] >> (o & 63) & 1))
				continue;
			double q[3] = {
			    (g.origin[3 * b] + (int)(o >> 6)) * v,
			    (g.origin[3 * b + 1] + (int)(o >> 3 & 7)) * v,
			    (g.origin[3 * b + 2] + (int)(o & 7)) * v};
			double c[3];
			drape_grid_voxel_closest(&g, b, o, c);
			double exact[3];
			exact_closest(sc, q, exact);
			double e[3] = {c[0] - exact[0], c[1] - exact[1],
			               c[2] - exact[2]};
			double err = sqrt(dot(e, e)) / v;
			/* where two closest points tie (to the packed grid's
			 * 0.01 voxel), either is right */
			double dq[3] = {c[0] - q[0], c[1] - q[1], c[2] - q[2]},
			       de[3] = {exact[0] - q[0], exact[1] - q[1],
			                exact[2] - q[2]};
			double tie =
			    fabs(sqrt(dot(dq, dq)) - sqrt(dot(de, de))) / v;
			double on[3], cd[3] = {c[0], c[1], c[2]};
			exact_closest(sc, cd, on);
			double off[3] = {on[0] - c[0], on[1] - c[1],
			                 on[2] - c[2]};
			if (tie < 0.02 && sqrt(dot(off, off)) / v < 0.02)
				err = fmin(err, tie);
			if (getenv("SCAN_DEBUG") && err > 0.1)
				printf("# q %.3f %.3f %.3f got %.3f %.3f %.3f "
				       "exact %.3f %.3f %.3f err %.2f\n",
				       q[0], q[1], q[2], c[0], c[1], c[2],
				       exact[0], exact[1], exact[2], err);
			worst = worse(worst, err);
			active++;
			good += err <= 0.1;
		}
	drape_bake_summary s;
	drape_bake_summarize(bake, &s);
	double extent = 0;
	for (int a = 0; a < 3; a++)
		extent = fmax(extent, s.bounds_max[a] - s.bounds_min[a]);
	double worst_point = 0;
	for (size_t i = 0; i < bake->point_count; i++) {
		double p[3] = {bake->px[i], bake->py[i], bake->pz[i]}, on[3];
		exact_closest(sc, p, on);
		double e[3] = {on[0] - p[0], on[1] - p[1], on[2] - p[2]};
		worst_point = worse(worst_point, sqrt(dot(e, e)) / extent);
	}
	double fraction = active ? (double)good / (double)active : 0;
	printf("# %s: %zu active voxels, %.2f %% within 0.1 voxel, worst "
	       "%.3f voxel; %zu points, worst %.2g of the extent off\n",
	       sc->shapes[0]->name, active, 100 * fraction, worst,
	       bake->point_count, worst_point);
	CHECK(active > 100);
	CHECK(fraction >= 0.99);
	CHECK(worst <= 0.5);
	/* floats: the points are stored in single precision */
	CHECK(worst_point <= 1e-4);
	for (int j = 0; j < s.levels; j++) {
		double d = 0;
		CHECK(drape_bake_min_distance(bake, j, &d, NULL) == DRAPE_OK);
		CHECK(d >= s.level_radius[j] * (1 - 1e-5));
	}
	drape_bake_free(bake);
}

static shape sphere = {
    "sphere", sphere_hits, sphere_closest, {-1, -1, -1}, {1, 1, 1}, 0, 1, 0};
static shape plane = {
    "plane", plane_hits, plane_closest, {0, 0, 0}, {0, 0, 0}, 1, 0, 0};
static shape box = {"box",          box_hits, box_closest, {-1, -0.5, -0.25},
                    {1, 0.5, 0.25}, 0,        0,           0};
static shape cylinder = {"cylinder",
                         cylinder_hits,
                         cylinder_closest,
                         {-0.5, -0.5, -1},
                         {0.5, 0.5, 1},
                         0,
                         0.5,
                         0};
static shape torus = {
    "torus", torus_hits, torus_closest, {-1.3, -1.3, -0.3}, {1.3, 1.3, 0.3}, 0,
    1,       0.3};
static shape dent = {"difference", dent_hits, dent_closest, {-1, -1, -1},
                     {1, 1, 1},    0,         0.6,          0};

#define RES 48

TEST(sphere_exact)
{
	scene sc;
	scene_of(&sc, &sphere, NULL);
	check_accuracy(&sc, NULL, RES);
}

TEST(plane_clipped_to_the_box)
{
	scene sc;
	scene_of(&sc, &plane, NULL);
	const double b[6] = {-1, -1, -0.5, 1, 1, 0.5};
	check_accuracy(&sc, b, RES);
}

TEST(box_edges_and_corners)
{
	scene sc;
	scene_of(&sc, &box, NULL);
	check_accuracy(&sc, NULL, RES);
}

TEST(cylinder_rims)
{
	scene sc;
	scene_of(&sc, &cylinder, NULL);
	check_accuracy(&sc, NULL, RES);
}

TEST(torus_exact)
{
	scene sc;
	scene_of(&sc, &torus, NULL);
	check_accuracy(&sc, NULL, RES);
}

TEST(difference_box_minus_sphere)
{
	scene sc;
	scene_of(&sc, &dent, NULL);
	check_accuracy(&sc, NULL, RES);
}

/* The same bytes for one thread and two. */
TEST(threads_same_bytes)
{
	scene sc;
	scene_of(&sc, &dent, NULL);
	char a[] = "/tmp/drape-scan-XXXXXX";
	CHECK(mkdtemp(a) != NULL);
	char p1[64], p2[64];
	snprintf(p1, sizeof p1, "%s/1.vdb", a);
	snprintf(p2, sizeof p2, "%s/2.vdb", a);
	/* the default points are finer than a voxel at this resolution:
	 * their own rays */
	drape_bake *b1 = bake_scene(&sc, NULL, 32, 1, 0);
	drape_bake *b2 = bake_scene(&sc, NULL, 32, 2, 0);
	CHECK(b1 && b2);
	if (b1 && b2) {
		CHECK(drape_bake_write(b1, p1, NULL) == DRAPE_OK);
		CHECK(drape_bake_write(b2, p2, NULL) == DRAPE_OK);
		size_t n1 = 0, n2 = 0;
		char *s1 = slurp(p1, &n1), *s2 = slurp(p2, &n2);
		CHECK(s1 && s2 && n1 == n2 && n1 > 0 &&
		      memcmp(s1, s2, n1) == 0);
		free(s1);
		free(s2);
	}
	drape_bake_free(b1);
	drape_bake_free(b2);
	unlink(p1);
	unlink(p2);
	rmdir(a);
}

/* The bake's own triangles lie on the surface and cover it. */
TEST(tessellation_lies_on_the_surface)
{
	scene sc;
	scene_of(&sc, &sphere, NULL);
	drape_bake *bake = bake_scene(&sc, NULL, RES, 0, 0.4);
	CHECK(bake != NULL);
	if (!bake)
		return;
	drape_mesh *m = NULL;
	drape_error err;
	CHECK(drape_bake_tessellate(bake, &m, &err) == DRAPE_OK);
	if (m) {
		drape_triangles t;
		drape_mesh_triangles(m, &t);
		drape_grid_view g;
		drape_bake_grid(bake, &g);
		double worst = 0, area = 0;
		for (size_t i = 0; i < t.triangle_count; i++) {
			const double *p[3];
			for (int c = 0; c < 3; c++)
				p[c] = t.positions + 3 * t.indices[3 * i + c];
			double u[3], w[3];
			for (int a = 0; a < 3; a++) {
				u[a] = p[1][a] - p[0][a];
				w[a] = p[2][a] - p[0][a];
			}
			double n[3] = {u[1] * w[2] - u[2] * w[1],
			               u[2] * w[0] - u[0] * w[2],
			               u[0] * w[1] - u[1] * w[0]};
			area += 0.5 * sqrt(dot(n, n));
			for (int c = 0; c < 3; c++)
				worst = worse(worst,
				              fabs(sqrt(dot(p[c], p[c])) - 1) /
				                  g.voxel_size);
		}
		double exact = 4 * 3.14159265358979323846;
		printf("# tessellation: %zu triangles, vertices within %.3f "
		       "voxel of the sphere, area %.4f (exact %.4f)\n",
		       t.triangle_count, worst, area, exact);
		CHECK(t.triangle_count > 1000);
		CHECK(worst <= 0.1);
		CHECK(fabs(area - exact) <= 0.03 * exact);
		CHECK(t.object_count == 1);
	}
	drape_mesh_free(m);
	drape_bake_free(bake);
}

/* A plane alone has nothing to size the box by; a sky sphere is no size. */
TEST(box_choice)
{
	scene sc;
	scene_of(&sc, &plane, NULL);
	drape_scan *scan = NULL;
	drape_error err;
	CHECK(drape_scan_surfaces(&sc.surf, NULL, NULL, NULL, &scan, &err) ==
	      DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(err.message, "--box");
	shape sky = sphere;
	sky.name = "sky";
	sky.a = 1000;
	for (int a = 0; a < 3; a++) {
		sky.lo[a] = -1000;
		sky.hi[a] = 1000;
	}
	scene_of(&sc, &sky, &box);
	drape_bake_options opt;
	drape_bake_options_init(&opt);
	opt.resolution = 16;
	CHECK(drape_scan_surfaces(&sc.surf, NULL, &opt, NULL, &scan, &err) ==
	      DRAPE_OK);
	double bx[6];
	drape_scan_box(scan, bx);
	/* the box's bounds, grown by the margin of its longest side (2) */
	CHECK_NEAR(bx[0], -1 - 2 * DRAPE_SCAN_MARGIN, 1e-12);
	CHECK_NEAR(bx[5], 0.25 + 2 * DRAPE_SCAN_MARGIN, 1e-12);
	int clipped = 0;
	CHECK(drape_scan_object_samples(scan, 0, &clipped) == 0);
	CHECK(clipped == 2);
	CHECK(drape_scan_object_samples(scan, 1, &clipped) > 0);
	CHECK(clipped == 0);
	uint64_t k1 = drape_scan_key(scan);
	drape_scan_free(scan);
	/* a moved box: another key */
	shape moved = box;
	moved.lo[0] += 0.01;
	scene_of(&sc, &sky, &moved);
	CHECK(drape_scan_surfaces(&sc.surf, NULL, &opt, NULL, &scan, &err) ==
	      DRAPE_OK);
	CHECK(drape_scan_key(scan) != k1);
	drape_scan_free(scan);
	scene_of(&sc, &sky, &box);
	CHECK(drape_scan_surfaces(&sc.surf, NULL, &opt, NULL, &scan, &err) ==
	      DRAPE_OK);
	CHECK(drape_scan_key(scan) == k1);
	drape_scan_free(scan);
}

/* A slab thinner than two voxels: its faces' share, and its thickness,
 * measured by the scan's rays; a thick box and a sphere are no walls. */
TEST(thin_walls)
{
	shape slab = box;
	slab.name = "slab";
	slab.lo[1] = -0.02;
	slab.hi[1] = 0.02;
	const shape *shapes[3] = {&slab, &box, &sphere};
	for (int k = 0; k < 3; k++) {
		scene sc;
		scene_of(&sc, shapes[k], NULL);
		drape_bake_options opt;
		drape_bake_options_init(&opt);
		opt.resolution = 64; /* a voxel of 0.0375 (box 2.4 across) */
		drape_scan *scan = NULL;
		drape_error err;
		CHECK(drape_scan_surfaces(&sc.surf, NULL, &opt, NULL, &scan,
		                          &err) == DRAPE_OK);
		double thickness = -1;
		double share = drape_scan_object_thin(scan, 0, &thickness);
		printf("# %s: %.3f of it on thin walls, %.4f thick\n",
		       shapes[k]->name, share, thickness);
		if (k == 0) {
			/* top and bottom (4 of 4.2 square units) */
			CHECK(share > 0.9 && share < 0.99);
			CHECK_NEAR(thickness, 0.04, 1e-9);
		} else {
			CHECK(share == 0);
			CHECK(thickness == 0);
		}
		drape_scan_free(scan);
	}
}

int main(void)
{
	RUN(sphere_exact);
	RUN(thin_walls);
	RUN(plane_clipped_to_the_box);
	RUN(box_edges_and_corners);
	RUN(cylinder_rims);
	RUN(torus_exact);
	RUN(difference_box_minus_sphere);
	RUN(threads_same_bytes);
	RUN(tessellation_lies_on_the_surface);
	RUN(box_choice);
	return harness_done();
}
