/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A software picture of an edit: surfels for the surfaces, field lines
 * from rest to deformed points, constraint handles.  Plain C, no GL: the
 * tests and a user without a display see the same picture.
 */
#include "drape.h"

#include "bake_internal.h"
#include "error_internal.h"
#include "solver_internal.h"
#include "vec3.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct camera {
	double eye[3], right[3], up[3], fwd[3];
	double focal; /* pixels per unit at distance 1 */
	int width, height;
} camera;

typedef struct canvas {
	unsigned char *rgb;
	float *depth;
	int width, height;
} canvas;

void drape_viz_options_init(drape_viz_options *o)
{
	memset(o, 0, sizeof *o);
}

static int is_moved(const drape_solution *s, size_t i)
{
	return s->x[i] != s->rx[i] || s->y[i] != s->ry[i] ||
	       s->z[i] != s->rz[i];
}

/* The scene's up: the axis along which most surface faces (a floor);
 * near ties go to y, then z (POV-Ray's convention, then most tools'). */
static int dominant_axis(const struct drape_bake *b)
{
	double sum[3] = {0, 0, 0};
	for (size_t i = 0; i < b->point_count; i++) {
		sum[0] += fabs(b->nx[i]);
		sum[1] += fabs(b->ny[i]);
		sum[2] += fabs(b->nz[i]);
	}
	double top = fmax(sum[0], fmax(sum[1], sum[2]));
	return sum[1] >= 0.9 * top ? 1 : sum[2] >= 0.9 * top ? 2 : 0;
}

static drape_status make_camera(camera *c, const double eye[3],
                                const double target[3], const double up[3],
                                double fov, int w, int h, drape_error *err)
{
	memcpy(c->eye, eye, sizeof c->eye);
	for (int a = 0; a < 3; a++)
		c->fwd[a] = target[a] - eye[a];
	if (!vec3_normalize(c->fwd))
		return err_fail(
		    err, DRAPE_E_INVALID,
		    "the camera's eye and target are the same point");
	double u[3] = {up[0], up[1], up[2]};
	if (!vec3_normalize(u) || fabs(vec3_dot(u, c->fwd)) > 0.999) {
		/* the axis least along the view */
		double f[3] = {fabs(c->fwd[0]), fabs(c->fwd[1]),
		               fabs(c->fwd[2])};
		int k = f[0] <= f[1] && f[0] <= f[2] ? 0 : f[1] <= f[2] ? 1 : 2;
		u[0] = u[1] = u[2] = 0;
		u[k] = 1;
	}
	vec3_cross(c->fwd, u, c->right);
	vec3_normalize(c->right);
	vec3_cross(c->right, c->fwd, c->up);
	c->focal = 0.5 * h / tan(0.5 * fov * M_PI / 180);
	c->width = w;
	c->height = h;
	return DRAPE_OK;
}

/* Camera space (x right, y up, z depth) and pixel position of p. */
static int project(const camera *c, const double p[3], double px[3])
{
	double d[3] = {p[0] - c->eye[0], p[1] - c->eye[1], p[2] - c->eye[2]};
	double z = vec3_dot(d, c->fwd);
	if (!(z > 1e-9))
		return 0;
	px[0] = 0.5 * c->width + c->focal * vec3_dot(d, c->right) / z;
	px[1] = 0.5 * c->height - c->focal * vec3_dot(d, c->up) / z;
	px[2] = z;
	return 1;
}

static void pixel_ray(const camera *c, double x, double y, double d[3])
{
	double a = (x - 0.5 * c->width) / c->focal,
	       b = (0.5 * c->height - y) / c->focal;
	for (int k = 0; k < 3; k++)
		d[k] = c->fwd[k] + a * c->right[k] + b * c->up[k];
}

static const unsigned char palette[6][3] = {{205, 190, 170}, {170, 190, 205},
                                            {190, 205, 170}, {210, 175, 175},
                                            {185, 175, 210}, {205, 200, 160}};

/* One disc of radius rho at p with normal n, depth-tested. */
static void splat(canvas *cv, const camera *c, const double p[3],
                  const double n[3], double rho, const unsigned char base[3])
{
	double s[3];
	if (!project(c, p, s))
		return;
	double rad = rho * c->focal / s[2] + 1;
	int x0 = (int)floor(s[0] - rad), x1 = (int)ceil(s[0] + rad),
	    y0 = (int)floor(s[1] - rad), y1 = (int)ceil(s[1] + rad);
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 >= cv->width ? cv->width - 1 : x1;
	y1 = y1 >= cv->height ? cv->height - 1 : y1;
	double pe[3] = {p[0] - c->eye[0], p[1] - c->eye[1], p[2] - c->eye[2]};
	double pn = vec3_dot(pe, n);
	for (int y = y0; y <= y1; y++)
		for (int x = x0; x <= x1; x++) {
			double d[3];
			pixel_ray(c, x + 0.5, y + 0.5, d);
			double dn = vec3_dot(d, n);
			if (fabs(dn) < 1e-6)
				continue;
			double t = pn / dn; /* depth along fwd, as d.fwd = 1 */
			if (!(t > 0))
				continue;
			double h[3] = {t * d[0] - pe[0], t * d[1] - pe[1],
			               t * d[2] - pe[2]};
			if (vec3_dot(h, h) > rho * rho)
				continue;
			size_t k = (size_t)y * (size_t)cv->width + (size_t)x;
			if (!(t < cv->depth[k]))
				continue;
			cv->depth[k] = (float)t;
			/* a headlight and a light from above the camera */
			double len = sqrt(vec3_dot(d, d));
			double lam = fabs(dn) / len;
			double l2[3] = {c->up[0] - c->fwd[0],
			                c->up[1] - c->fwd[1],
			                c->up[2] - c->fwd[2]};
			double key =
			    fabs(vec3_dot(l2, n)) / sqrt(vec3_dot(l2, l2));
			double shade = 0.30 + 0.45 * lam + 0.30 * key;
			for (int a = 0; a < 3; a++) {
				double v = base[a] * shade;
				cv->rgb[3 * k + a] =
				    (unsigned char)(v > 255 ? 255 : v);
			}
		}
}

/* The bake's surfaces: a disc per deformation point, in `colour` or, when
 * that is NULL, in its object's colour. */
static void draw_surfaces(canvas *cv, const camera *c,
                          const struct drape_bake *b, double rho,
                          const unsigned char *colour)
{
	for (size_t i = 0; i < b->point_count; i++) {
		double p[3] = {b->px[i], b->py[i], b->pz[i]},
		       n[3] = {b->nx[i], b->ny[i], b->nz[i]};
		if (!vec3_normalize(n))
			continue;
		unsigned obj = b->object ? (unsigned)b->object[i] : 0;
		splat(cv, c, p, n, rho, colour ? colour : palette[obj % 6]);
	}
}

static void blend_pixel(canvas *cv, int x, int y, const unsigned char col[3],
                        double alpha)
{
	if (x < 0 || y < 0 || x >= cv->width || y >= cv->height)
		return;
	unsigned char *p =
	    cv->rgb + 3 * ((size_t)y * (size_t)cv->width + (size_t)x);
	for (int a = 0; a < 3; a++)
		p[a] = (unsigned char)(p[a] + alpha * (col[a] - p[a]) + 0.5);
}

/* A line from a to b (pixels, with depth), hidden where the surface lies
 * clearly in front; returns the pixels drawn. */
static size_t line(canvas *cv, const double a[3], const double b[3],
                   const unsigned char col[3], double alpha, int depth_test)
{
	double dx = b[0] - a[0], dy = b[1] - a[1];
	int steps = (int)ceil(fmax(fabs(dx), fabs(dy)));
	if (steps > 4 * (cv->width + cv->height))
		return 0; /* an end far off screen: not worth the walk */
	size_t drawn = 0;
	for (int i = 0; i <= steps; i++) {
		double t = steps ? (double)i / steps : 0;
		int x = (int)floor(a[0] + t * dx),
		    y = (int)floor(a[1] + t * dy);
		if (x < 0 || y < 0 || x >= cv->width || y >= cv->height)
			continue;
		double z = a[2] + t * (b[2] - a[2]);
		size_t k = (size_t)y * (size_t)cv->width + (size_t)x;
		if (depth_test && z > 1.02 * cv->depth[k])
			continue;
		blend_pixel(cv, x, y, col, alpha);
		drawn++;
	}
	return drawn;
}

static void handle(canvas *cv, const double p[3], const unsigned char col[3],
                   int cross)
{
	int cx = (int)floor(p[0]), cy = (int)floor(p[1]);
	for (int i = -6; i <= 6; i++)
		for (int w = -1; w <= 1; w++) {
			if (cross) {
				blend_pixel(cv, cx + i + w, cy + i, col, 1);
				blend_pixel(cv, cx + i + w, cy - i, col, 1);
			} else {
				for (int j = -5; j <= 5; j++)
					if (i * i + j * j <= 25 && w == 0)
						blend_pixel(cv, cx + i, cy + j,
						            col, 1);
			}
		}
}

/* How many of the moved points (rest and deformed places) a camera at eye
 * sees, from a small depth-only rendering of the surfaces. */
static size_t visible_moved(const struct drape_bake *b, const drape_solution *s,
                            const double eye[3], const double target[3],
                            const double up[3], double fov)
{
	enum { W = 160, H = 120 };
	camera c;
	if (make_camera(&c, eye, target, up, fov, W, H, NULL))
		return 0;
	static const unsigned char grey[3] = {128, 128, 128};
	canvas cv = {malloc(3 * W * H), malloc(W * H * sizeof(float)), W, H};
	size_t seen = 0;
	if (!cv.rgb || !cv.depth)
		goto done;
	for (int k = 0; k < W * H; k++)
		cv.depth[k] = FLT_MAX;
	draw_surfaces(&cv, &c, b, 1.5 * b->rM, grey);
	for (size_t i = 0; i < s->n; i++) {
		if (!is_moved(s, i))
			continue;
		const double p[2][3] = {{s->rx[i], s->ry[i], s->rz[i]},
		                        {s->x[i], s->y[i], s->z[i]}};
		for (int k = 0; k < 2; k++) {
			double px[3];
			if (!project(&c, p[k], px))
				continue;
			int x = (int)floor(px[0]), y = (int)floor(px[1]);
			if (x < 0 || y < 0 || x >= W || y >= H)
				continue;
			seen += px[2] <= 1.02 * cv.depth[y * W + x] + 2 * b->rM;
		}
	}
done:
	free(cv.rgb);
	free(cv.depth);
	return seen;
}

/* Frames the moved points (rest and deformed), or the whole scene, from
 * the side their surfaces face, a little from above; of the two sides of
 * those surfaces (normals may face either way) the one that sees more of
 * the moved points. */
static void auto_camera(const struct drape_bake *b, const drape_solution *s,
                        double fov, double eye[3], double target[3],
                        double up[3])
{
	int ax = dominant_axis(b);
	double upv[3] = {0, 0, 0};
	upv[ax] = 1;
	double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX},
	       hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX}, n[3] = {0, 0, 0};
	size_t moved = 0;
	for (size_t i = 0; s && i < s->count; i++) {
		if (!is_moved(s, i))
			continue;
		const double p[2][3] = {{s->rx[i], s->ry[i], s->rz[i]},
		                        {s->x[i], s->y[i], s->z[i]}};
		for (int k = 0; k < 2; k++)
			for (int a = 0; a < 3; a++) {
				lo[a] = p[k][a] < lo[a] ? p[k][a] : lo[a];
				hi[a] = p[k][a] > hi[a] ? p[k][a] : hi[a];
			}
		if (i < b->point_count) {
			/* normals may face either way: count them towards up */
			double m[3] = {b->nx[i], b->ny[i], b->nz[i]};
			double sg = vec3_dot(m, upv) < 0 ? -1 : 1;
			for (int a = 0; a < 3; a++)
				n[a] += sg * m[a];
		}
		moved++;
	}
	double r;
	if (moved) {
		r = 0.5 * sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
		               (hi[1] - lo[1]) * (hi[1] - lo[1]) +
		               (hi[2] - lo[2]) * (hi[2] - lo[2]));
		r = 1.4 * r > 12 * b->rM ? 1.4 * r : 12 * b->rM;
	} else {
		memcpy(lo, b->bounds_min, sizeof lo);
		memcpy(hi, b->bounds_max, sizeof hi);
		r = 0.5 * sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
		               (hi[1] - lo[1]) * (hi[1] - lo[1]) +
		               (hi[2] - lo[2]) * (hi[2] - lo[2]));
	}
	for (int a = 0; a < 3; a++)
		target[a] = 0.5 * (lo[a] + hi[a]);
	/* a three-quarter view: the surfaces' normal, up a little and to
	 * the side, so neither a floor nor a wall is seen edge-on */
	double side[3], d[3];
	if (!vec3_normalize(n) || fabs(vec3_dot(n, upv)) > 0.999) {
		double a1[3] = {0, 0, 0};
		a1[(ax + 1) % 3] = 1;
		double a2[3] = {0, 0, 0};
		a2[(ax + 2) % 3] = 1;
		for (int a = 0; a < 3; a++)
			d[a] = (moved ? 1.1 : 0.8) * upv[a] + 0.6 * a1[a] +
			       0.5 * a2[a];
	} else {
		/* the normal's part across up: its sign is what is unknown */
		double along = vec3_dot(n, upv), across[3];
		for (int a = 0; a < 3; a++)
			across[a] = n[a] - along * upv[a];
		vec3_normalize(across);
		vec3_cross(upv, across, side);
		double best_eye[3] = {0, 0, 0};
		size_t best = 0;
		for (int flip = 0; flip < 2; flip++) {
			double sg = flip ? -1 : 1, e[3];
			for (int a = 0; a < 3; a++)
				d[a] = sg * across[a] +
				       (0.6 + fabs(along)) * upv[a] +
				       0.45 * side[a];
			vec3_normalize(d);
			double dist = r / sin(0.5 * fov * M_PI / 180);
			for (int a = 0; a < 3; a++)
				e[a] = target[a] + dist * d[a];
			size_t seen = visible_moved(b, s, e, target, upv, fov);
			if (flip == 0 || seen > best) {
				best = seen;
				memcpy(best_eye, e, sizeof e);
			}
		}
		memcpy(eye, best_eye, sizeof best_eye);
		memcpy(up, upv, sizeof upv);
		return;
	}
	vec3_normalize(d);
	double dist = r / sin(0.5 * fov * M_PI / 180);
	for (int a = 0; a < 3; a++)
		eye[a] = target[a] + dist * d[a];
	memcpy(up, upv, sizeof upv);
}

/* The background: a light vertical gradient, depth at infinity. */
static void clear_canvas(canvas *cv)
{
	for (int y = 0; y < cv->height; y++)
		for (int x = 0; x < cv->width; x++) {
			size_t k = (size_t)y * (size_t)cv->width + (size_t)x;
			double t = (double)y / cv->height;
			cv->rgb[3 * k] = (unsigned char)(238 - 38 * t);
			cv->rgb[3 * k + 1] = (unsigned char)(240 - 36 * t);
			cv->rgb[3 * k + 2] = (unsigned char)(244 - 32 * t);
			cv->depth[k] = FLT_MAX;
		}
}

/* A line from each moved point's rest place to its deformed one, at most
 * max_lines of them spread evenly; returns how many were drawn. */
static size_t draw_field_lines(canvas *cv, const camera *cam,
                               const drape_solution *s, int max_lines)
{
	size_t moved = 0, drawn = 0;
	for (size_t i = 0; i < s->n; i++)
		moved += (size_t)is_moved(s, i);
	size_t cap = max_lines > 0 ? (size_t)max_lines : 3000;
	size_t stride = moved > cap ? (moved + cap - 1) / cap : 1;
	static const unsigned char ink[3] = {25, 55, 150},
	                           tip[3] = {10, 20, 60};
	size_t seen = 0;
	for (size_t i = 0; i < s->n; i++) {
		if (!is_moved(s, i) || seen++ % stride)
			continue;
		double a[3] = {s->rx[i], s->ry[i], s->rz[i]},
		       c[3] = {s->x[i], s->y[i], s->z[i]}, pa[3], pc[3];
		if (!project(cam, a, pa) || !project(cam, c, pc))
			continue;
		if (line(cv, pa, pc, ink, 0.6, 1))
			drawn++;
		blend_pixel(cv, (int)floor(pc[0]), (int)floor(pc[1]), tip, 0.9);
	}
	return drawn;
}

/* The constraint points: red at the source, green at the target, joined
 * by a dark line. */
static void draw_handles(canvas *cv, const camera *cam, const drape_solution *s)
{
	static const unsigned char red[3] = {220, 30, 30},
	                           green[3] = {20, 170, 40},
	                           dark[3] = {20, 20, 20};
	for (size_t i = s->n; i < s->count; i++) {
		double a[3] = {s->rx[i], s->ry[i], s->rz[i]},
		       c[3] = {s->x[i], s->y[i], s->z[i]}, pa[3], pc[3];
		int va = project(cam, a, pa), vc = project(cam, c, pc);
		if (va && vc) {
			double pa1[3] = {pa[0] + 1, pa[1], pa[2]},
			       pc1[3] = {pc[0] + 1, pc[1], pc[2]};
			line(cv, pa, pc, dark, 0.9, 0);
			line(cv, pa1, pc1, dark, 0.9, 0);
		}
		if (va)
			handle(cv, pa, red, 1);
		if (vc)
			handle(cv, pc, green, 0);
	}
}

/* The camera the options give, or one that frames the edit. */
static drape_status choose_camera(const drape_bake *b, const drape_solution *s,
                                  const drape_viz_options *o, double fov, int w,
                                  int h, camera *cam, drape_error *err)
{
	double eye[3], target[3], up[3];
	if (o->has_camera) {
		memcpy(eye, o->eye, sizeof eye);
		memcpy(target, o->target, sizeof target);
		memcpy(up, o->up, sizeof up);
	} else {
		auto_camera(b, s, fov, eye, target, up);
		if (o->up[0] || o->up[1] || o->up[2])
			memcpy(up, o->up, sizeof up);
	}
	return make_camera(cam, eye, target, up, fov, w, h, err);
}

drape_status drape_viz_render(const drape_bake *b, const drape_solution *s,
                              const drape_viz_options *opt, unsigned char **rgb,
                              int *width, int *height, size_t *lines,
                              drape_error *err)
{
	drape_error_clear(err);
	if (!b || !rgb || !width || !height)
		return err_fail(err, DRAPE_E_INVALID, "no bake to draw");
	*rgb = NULL;
	drape_viz_options o;
	if (opt)
		o = *opt;
	else
		drape_viz_options_init(&o);
	int w = o.width > 0 ? o.width : 960, h = o.height > 0 ? o.height : 720;
	if (w > 16384 || h > 16384)
		return err_fail(err, DRAPE_E_INVALID,
		                "image %d x %d is larger than 16384 x 16384", w,
		                h);
	double fov =
	    o.fov_degrees > 0 && o.fov_degrees < 170 ? o.fov_degrees : 40;
	if (s && !solution_of_bake(s, b))
		return err_fail(err, DRAPE_E_INPUT,
		                "the solution belongs to another bake");
	camera cam;
	drape_status st = choose_camera(b, s, &o, fov, w, h, &cam, err);
	if (st)
		return st;
	canvas cv = {malloc((size_t)3 * (size_t)w * (size_t)h),
	             malloc((size_t)w * (size_t)h * sizeof(float)), w, h};
	if (!cv.rgb || !cv.depth) {
		free(cv.rgb);
		free(cv.depth);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for a %d x %d image", w, h);
	}
	clear_canvas(&cv);
	draw_surfaces(&cv, &cam, b, 1.0 * b->rM, NULL);
	size_t drawn = 0;
	if (s) {
		drawn = draw_field_lines(&cv, &cam, s, o.max_lines);
		draw_handles(&cv, &cam, s);
	}
	free(cv.depth);
	*rgb = cv.rgb;
	*width = w;
	*height = h;
	if (lines)
		*lines = drawn;
	return DRAPE_OK;
}
