/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * grid_bench - a bake's offset grid as a renderer meets it: the time to
 * read the file, the memory the loaded bake holds, and the closest-point
 * lookup over a million points about the band (random active voxels, each
 * moved by up to half a voxel on every axis, the same points every run),
 * in random order and again brick after brick, as a render's or a solve's
 * coherent queries come.
 *
 *   grid_bench BAKE.vdb [-n POINTS] [-o ANSWERS] [-c ANSWERS]
 *
 * -o writes the answers (3 floats a point, then the return code as a
 * float); -c compares with answers written earlier, by another build, and
 * prints the worst distance in voxels.  Prints key=value figures.
 */
#include "drape.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static uint64_t mix(uint64_t x)
{
	x ^= x >> 33;
	x *= UINT64_C(0xff51afd7ed558ccd);
	x ^= x >> 33;
	x *= UINT64_C(0xc4ceb9fe1a85ec53);
	x ^= x >> 33;
	return x;
}

static int by_key(const void *a, const void *b)
{
	uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
	return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
	const char *path = NULL, *write_to = NULL, *compare = NULL;
	size_t n = 1000000;
	for (int i = 1; i < argc; i++) {
		if (!strcmp(argv[i], "-n") && i + 1 < argc)
			n = (size_t)atol(argv[++i]);
		else if (!strcmp(argv[i], "-o") && i + 1 < argc)
			write_to = argv[++i];
		else if (!strcmp(argv[i], "-c") && i + 1 < argc)
			compare = argv[++i];
		else
			path = argv[i];
	}
	if (!path || !n) {
		fprintf(stderr, "usage: grid_bench BAKE.vdb [-n POINTS] "
		                "[-o ANSWERS] [-c ANSWERS]\n");
		return 2;
	}
	drape_bake *bake = NULL;
	drape_error err;
	double t0 = now();
	if (drape_bake_read(path, &bake, &err)) {
		fprintf(stderr, "grid_bench: %s\n", err.message);
		return 1;
	}
	double t_read = now() - t0;
	drape_bake_summary s;
	drape_bake_summarize(bake, &s);
	drape_grid_view g;
	drape_bake_grid(bake, &g);
	float *p = malloc(3 * n * sizeof *p),
	      *out = malloc(4 * n * sizeof *out);
	uint64_t *order = malloc(n * sizeof *order);
	float *sorted = malloc(3 * n * sizeof *sorted);
	if (!p || !out || !order || !sorted || !g.brick_count)
		return 1;
	for (size_t k = 0, t = 0; k < n; t++) {
		size_t b = (size_t)(mix(t) % g.brick_count);
		unsigned v =
		    (unsigned)(mix(t ^ 0x9e3779b9u) % DRAPE_BRICK_VOXELS);
		if (!(g.mask[8 * b + v / 64] >> (v % 64) & 1))
			continue;
		uint64_t r = mix(3 * t + 1);
		int32_t c[3] = {g.origin[3 * b] + (int32_t)(v >> 6),
		                g.origin[3 * b + 1] + (int32_t)(v >> 3 & 7),
		                g.origin[3 * b + 2] + (int32_t)(v & 7)};
		for (int a = 0; a < 3; a++)
			p[3 * k + a] =
			    (float)((c[a] +
			             (double)(r >> (21 * a) & 0x1fffff) /
			                 (double)0x200000 -
			             0.5) *
			            g.voxel_size);
		order[k] = (uint64_t)b << 40 | (uint64_t)v << 24 | k;
		k++;
	}
	qsort(order, n, sizeof *order, by_key);
	for (size_t k = 0; k < n; k++)
		memcpy(sorted + 3 * k, p + 3 * (order[k] & 0xffffff),
		       3 * sizeof *p);
	double best = INFINITY;
	for (int round = 0; round < 3; round++) {
		t0 = now();
		for (size_t k = 0; k < n; k++)
			out[4 * k + 3] = (float)drape_bake_closest(
			    bake, p + 3 * k, out + 4 * k);
		double t = now() - t0;
		best = t < best ? t : best;
	}
	double coherent = INFINITY;
	for (int round = 0; round < 3; round++) {
		float q[3];
		double sum = 0;
		t0 = now();
		for (size_t k = 0; k < n; k++)
			sum +=
			    drape_bake_closest(bake, sorted + 3 * k, q) + q[0];
		double t = now() - t0;
		coherent = t < coherent ? t : coherent;
		if (sum == 1e300)
			puts("");
	}
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	printf("bricks=%llu active_voxels=%llu read_s=%.3f memory_mib=%.1f "
	       "lookup_ns=%.1f coherent_ns=%.1f peak_rss_mb=%.0f\n",
	       (unsigned long long)s.bricks,
	       (unsigned long long)s.active_voxels, t_read,
	       (double)s.memory_bytes / (1024.0 * 1024.0),
	       1e9 * best / (double)n, 1e9 * coherent / (double)n,
	       (double)ru.ru_maxrss / 1024.0);
	int rc = 0;
	if (write_to) {
		FILE *f = fopen(write_to, "wb");
		if (!f || fwrite(out, sizeof *out, 4 * n, f) != 4 * n ||
		    fclose(f)) {
			fprintf(stderr, "grid_bench: cannot write %s\n",
			        write_to);
			rc = 1;
		}
	}
	if (compare) {
		float *was = malloc(4 * n * sizeof *was);
		FILE *f = fopen(compare, "rb");
		if (!was || !f || fread(was, sizeof *was, 4 * n, f) != 4 * n) {
			fprintf(stderr, "grid_bench: cannot read %s\n",
			        compare);
			rc = 1;
		} else {
			double worst = 0;
			size_t codes = 0;
			for (size_t k = 0; k < n; k++) {
				codes += was[4 * k + 3] != out[4 * k + 3];
				if (!(was[4 * k + 3] > 0 && out[4 * k + 3] > 0))
					continue;
				double d = 0;
				for (int a = 0; a < 3; a++)
					d += (double)(was[4 * k + a] -
					              out[4 * k + a]) *
					     (was[4 * k + a] - out[4 * k + a]);
				d = sqrt(d) / g.voxel_size;
				worst = d > worst ? d : worst;
			}
			printf(
			    "compared=%zu worst_voxels=%.5f codes_differ=%zu\n",
			    n, worst, codes);
		}
		if (f)
			fclose(f);
		free(was);
	}
	free(p);
	free(out);
	free(order);
	free(sorted);
	drape_bake_free(bake);
	return rc;
}
