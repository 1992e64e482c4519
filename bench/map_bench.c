/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * map_bench - the inverse map on the floor-to-wall edit: median cost of a
 * query inside the edit on one core, the identity fast path, the ratio to
 * a brute-force blend over all points, and a 1920x1080 batch.  Prints
 * figures; asserts nothing.
 *
 *   map_bench CORNER.obj [-p POINTS] [-j THREADS]
 */
#include "drape.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int by_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static uint64_t rng = 88172645463325252ull;
static double uniform(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

/* A point of the L (floor z = 0, wall x = 0) from unfolded (u, v):
 * u in [0, 1] on the floor, [-1, 0) up the wall. */
static void on_l(double u, double v, float p[3])
{
	p[0] = u >= 0 ? (float)u : 0;
	p[1] = (float)v;
	p[2] = u >= 0 ? 0 : (float)-u;
}

/* Median ns per query over batches of `batch` queries, one thread. */
static double median_ns(const drape_map *m, const float *q, size_t n,
                        size_t batch, float *sink)
{
	size_t nb = n / batch;
	double *t = malloc(nb * sizeof *t);
	for (size_t b = 0; b < nb; b++) {
		double t0 = now();
		for (size_t i = b * batch; i < (b + 1) * batch; i++)
			drape_map_eval(m, q + 3 * i, sink + 3 * i, NULL);
		t[b] = (now() - t0) / (double)batch * 1e9;
	}
	qsort(t, nb, sizeof *t, by_double);
	double med = t[nb / 2];
	free(t);
	return med;
}

/* Eq. 5 over every point, with the map's weight, no cells: the yardstick
 * the cells are measured against. */
static void brute_force(const drape_solution_points *p, double sigma,
                        const float y[3], float x[3])
{
	double r2 = 9 * sigma * sigma, wsum = 0, acc[3] = {0, 0, 0};
	for (size_t i = 0; i < p->count; i++) {
		double e[3] = {y[0] - p->x[i], y[1] - p->y[i], y[2] - p->z[i]};
		double t = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / r2;
		if (t >= 1)
			continue;
		double w = (1 - t) * (1 - t) * (1 - t) * (1 - t);
		const float *q = p->q + 4 * i;
		/* R^-1 e: rotate by the conjugate */
		double qx = -q[0], qy = -q[1], qz = -q[2], qw = q[3];
		double c[3] = {qy * e[2] - qz * e[1], qz * e[0] - qx * e[2],
		               qx * e[1] - qy * e[0]};
		double cc[3] = {qy * c[2] - qz * c[1], qz * c[0] - qx * c[2],
		                qx * c[1] - qy * c[0]};
		double g[3] = {p->rest_x[i], p->rest_y[i], p->rest_z[i]};
		for (int a = 0; a < 3; a++)
			acc[a] += w * (g[a] + e[a] + 2 * qw * c[a] + 2 * cc[a]);
		wsum += w;
	}
	for (int a = 0; a < 3; a++)
		x[a] = wsum > 0 ? (float)(acc[a] / wsum) : y[a];
}

/* The best of three batch runs over the frame, seconds. */
static double best_batch(const drape_map *m, size_t np, const float *fx,
                         const float *fy, const float *fz, float *ox, float *oy,
                         float *oz, int threads)
{
	double best = 1e9;
	for (int k = 0; k < 3; k++) {
		double t0 = now();
		drape_map_eval_batch(m, np, fx, fy, fz, ox, oy, oz, NULL,
		                     threads);
		double t = now() - t0;
		best = t < best ? t : best;
	}
	return best;
}

int main(int argc, char **argv)
{
	long points = 20000;
	int threads = 2, c;
	while ((c = getopt(argc, argv, "p:j:")) != -1) {
		if (c == 'p')
			points = atol(optarg);
		else if (c == 'j')
			threads = atoi(optarg);
		else
			return 1;
	}
	if (optind + 1 != argc) {
		fprintf(stderr, "usage: map_bench CORNER.obj [-p N] [-j N]\n");
		return 1;
	}
	const char *paths[1] = {argv[optind]};
	drape_bake_options bo;
	drape_bake_options_init(&bo);
	bo.points = (uint64_t)points;
	drape_bake *bake;
	drape_error e;
	if (drape_bake_meshes(paths, 1, &bo, NULL, &bake, &e)) {
		fprintf(stderr, "bake: %s\n", e.message);
		return 2;
	}
	const char *text = "drape { shadow drag <0.35, 0.5, 0>, <0, 0.5, 0.15> "
	                   "region { <0.2, 0.5, 0.05>, 0.45 } }";
	drape_edit_list *edits;
	drape_solver *sv;
	drape_solution *sol;
	drape_solve_options so;
	drape_solve_options_init(&so);
	so.threads = threads;
	if (drape_edits_parse(text, strlen(text), "bench", &edits, &e) ||
	    drape_solver_new(bake, threads, &sv, &e) ||
	    drape_solve(sv, drape_edit_list_get(edits, 0), "bench", NULL, &so,
	                &sol, NULL, &e)) {
		fprintf(stderr, "solve: %s\n", e.message);
		return 2;
	}
	double t0 = now();
	drape_map *m;
	if (drape_map_new(bake, sol, NULL, &m, &e)) {
		fprintf(stderr, "map: %s\n", e.message);
		return 2;
	}
	double t_build = now() - t0;
	drape_bake_summary sum;
	drape_bake_summarize(bake, &sum);

	/* queries inside the edit (where the signal is taken from elsewhere)
	 * and far from it (the identity) */
	size_t n = 200000;
	float *in = malloc(3 * n * sizeof *in),
	      *far = malloc(3 * n * sizeof *far),
	      *out = malloc(3 * n * sizeof *out);
	size_t moved = 0;
	for (size_t i = 0; i < n; i++) {
		/* a disc of radius 0.4 around the region's centre, unfolded */
		double a = 6.283185307 * uniform(), r = 0.4 * sqrt(uniform());
		on_l(0.15 + r * cos(a), 0.5 + r * sin(a), in + 3 * i);
		on_l(0.75 + 0.2 * uniform(), 0.05 + 0.9 * uniform(),
		     far + 3 * i);
	}
	for (size_t i = 0; i < n; i++)
		moved +=
		    (size_t)drape_map_eval(m, in + 3 * i, out + 3 * i, NULL);
	double med = median_ns(m, in, n, 1000, out);
	/* the same disc scanned in rows, as a renderer's pixels come */
	size_t side = (size_t)sqrt((double)n * 4 / 3.14159265), nc = 0;
	float *rows = malloc(3 * side * side * sizeof *rows);
	for (size_t j = 0; j < side; j++)
		for (size_t i = 0; i < side; i++) {
			double du =
			           0.8 * ((double)i + 0.5) / (double)side - 0.4,
			       dv =
			           0.8 * ((double)j + 0.5) / (double)side - 0.4;
			if (du * du + dv * dv < 0.16)
				on_l(0.15 + du, 0.5 + dv, rows + 3 * nc++);
		}
	double med_rows = median_ns(m, rows, nc, 1000, out);
	double med_far = median_ns(m, far, n, 1000, out);

	drape_solution_points p;
	drape_solution_get_points(sol, &p);
	size_t nb = 2000;
	t0 = now();
	for (size_t i = 0; i < nb; i++)
		brute_force(&p, drape_map_sigma(m), in + 3 * i, out + 3 * i);
	double brute = (now() - t0) / (double)nb * 1e9;

	/* a 1920 x 1080 frame of shading points over the L */
	size_t W = 1920, H = 1080, np = W * H;
	float *fx = malloc(np * sizeof *fx), *fy = malloc(np * sizeof *fy),
	      *fz = malloc(np * sizeof *fz), *ox = malloc(np * sizeof *ox),
	      *oy = malloc(np * sizeof *oy), *oz = malloc(np * sizeof *oz);
	for (size_t j = 0; j < H; j++)
		for (size_t i = 0; i < W; i++) {
			float q[3];
			on_l(-1 + 2 * ((double)i + 0.5) / (double)W,
			     ((double)j + 0.5) / (double)H, q);
			fx[j * W + i] = q[0];
			fy[j * W + i] = q[1];
			fz[j * W + i] = q[2];
		}
	double best = best_batch(m, np, fx, fy, fz, ox, oy, oz, threads);
	size_t frame_moved = 0;
	for (size_t i = 0; i < np; i++)
		frame_moved +=
		    ox[i] != fx[i] || oy[i] != fy[i] || oz[i] != fz[i];

	/* the same map tabulated at the voxels, as the renderer builds it */
	drape_map_options mo;
	drape_map_options_init(&mo);
	mo.tabulate = 1;
	mo.threads = threads;
	t0 = now();
	drape_map *mt;
	if (drape_map_new(bake, sol, &mo, &mt, &e)) {
		fprintf(stderr, "map: %s\n", e.message);
		return 2;
	}
	double t_table = now() - t0;
	double tab_rows = median_ns(mt, rows, nc, 1000, out);
	double tab_random = median_ns(mt, in, n, 1000, out);
	double err_max = 0, err_sum = 0;
	size_t err_far = 0;
	for (size_t i = 0; i < n; i++) {
		float xe[3], xt[3];
		drape_map_eval(m, in + 3 * i, xe, NULL);
		drape_map_eval(mt, in + 3 * i, xt, NULL);
		double d = sqrt((double)(xe[0] - xt[0]) * (xe[0] - xt[0]) +
		                (double)(xe[1] - xt[1]) * (xe[1] - xt[1]) +
		                (double)(xe[2] - xt[2]) * (xe[2] - xt[2]));
		err_max = d > err_max ? d : err_max;
		err_sum += d;
		err_far += d > 0.5 * sum.voxel_size;
	}
	double best_t = best_batch(mt, np, fx, fy, fz, ox, oy, oz, threads);

	printf("points=%llu sigma=%.4g (r_M) moved_points=%zu build_ms=%.1f\n",
	       (unsigned long long)sum.points, drape_map_sigma(m),
	       drape_map_moved_points(m), 1e3 * t_build);
	printf("query inside the edit: median %.0f ns in scanline order, %.0f "
	       "ns in random order (one core; %zu of %zu queries moved)\n",
	       med_rows, med, moved, n);
	printf("identity fast path:    median %.1f ns\n", med_far);
	printf("brute force over all points: %.0f ns per query -> the cells "
	       "are %.0fx faster\n",
	       brute, brute / med);
	printf("1920x1080 batch on %d threads: %.3f s (%.1f ns per pixel; "
	       "%.1f %% of pixels moved)\n",
	       threads, best, 1e9 * best / (double)np,
	       100.0 * (double)frame_moved / (double)np);
	printf(
	    "tabulated (drape_map_options.tabulate, as povray-drape uses it): "
	    "build %.1f ms on %d threads; query inside the edit: median %.0f "
	    "ns in scanline order, %.0f ns in random order; 1920x1080 batch "
	    "%.3f s\n",
	    1e3 * t_table, threads, tab_rows, tab_random, best_t);
	printf("tabulated vs exact, %zu queries inside the edit: max %.3g, "
	       "mean %.3g (%.3f and %.4f voxels); %zu queries differ by more "
	       "than half a voxel\n",
	       n, err_max, err_sum / (double)n, err_max / sum.voxel_size,
	       err_sum / (double)n / sum.voxel_size, err_far);
	drape_map_free(mt);
	free(rows);
	free(in);
	free(far);
	free(out);
	free(fx);
	free(fy);
	free(fz);
	free(ox);
	free(oy);
	free(oz);
	drape_map_free(m);
	drape_solution_free(sol);
	drape_solver_free(sv);
	drape_edit_list_free(edits);
	drape_bake_free(bake);
	return 0;
}
