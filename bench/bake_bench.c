/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * bake_bench - times the phases of a bake on one mesh, optionally
 * subdivided (1:4 midpoint split, watertight), against OpenVDB's own
 * meshToVolume with a polygon-index grid for the same band and voxel size
 * (bench/mesh_to_volume.cpp).
 *
 *   bake_bench MESH [-s SUBDIVISIONS] [-r RESOLUTION] [-p POINTS]
 *              [-j THREADS] [-o OUT.vdb]
 *
 * Uses libdrape's public API alone, as any program would: the mesh read
 * with drape_mesh_read, subdivided here, baked with drape_bake_triangles;
 * the phases are timed at the progress reports.  Prints one line of
 * key=value figures.
 */
#include "drape.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

/* bench/mesh_to_volume.cpp: active voxels of OpenVDB's meshToVolume
 * (unsigned distance, polygon-index grid), -1 on failure */
long long bench_mesh_to_volume(const double *xyz, size_t vertices,
                               const uint32_t *tri, size_t triangles,
                               double voxel_size, double band, int threads);

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A triangle soup of one object, owned here. */
typedef struct soup {
	double *xyz;
	uint32_t *tri;
	size_t vertices, triangles;
} soup;

static int soup_from_mesh(soup *s, const drape_mesh *m)
{
	drape_triangles t;
	drape_mesh_triangles(m, &t);
	s->vertices = t.vertex_count;
	s->triangles = t.triangle_count;
	s->xyz = malloc(3 * s->vertices * sizeof *s->xyz);
	s->tri = malloc(3 * s->triangles * sizeof *s->tri);
	if (!s->xyz || !s->tri)
		return -1;
	memcpy(s->xyz, t.positions, 3 * s->vertices * sizeof *s->xyz);
	memcpy(s->tri, t.indices, 3 * s->triangles * sizeof *s->tri);
	return 0;
}

static void soup_free(soup *s)
{
	free(s->xyz);
	free(s->tri);
}

static uint64_t mix64(uint64_t x)
{
	x += 0x9e3779b97f4a7c15ull;
	x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
	x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
	return x ^ (x >> 31);
}

/* One 1:4 split; edge midpoints shared through a hash of vertex pairs. */
static int subdivide(soup *m)
{
	size_t nt = m->triangles, size = 16;
	while (size < 6 * nt)
		size *= 2;
	uint64_t *keys = malloc(size * sizeof *keys);
	uint32_t *vals = malloc(size * sizeof *vals);
	size_t nv = m->vertices + 3 * nt / 2 + 3 * nt % 2 + nt;
	double *xyz = realloc(m->xyz, 3 * sizeof(double) * nv);
	uint32_t *tri = malloc(12 * nt * sizeof *tri);
	if (!keys || !vals || !xyz || !tri) {
		free(keys);
		free(vals);
		free(tri);
		return -1;
	}
	m->xyz = xyz;
	memset(keys, 0xff, size * sizeof *keys);
	for (size_t t = 0; t < nt; t++) {
		uint32_t v[3], mid[3];
		for (int k = 0; k < 3; k++)
			v[k] = m->tri[3 * t + k];
		for (int k = 0; k < 3; k++) {
			uint32_t a = v[k], b = v[(k + 1) % 3];
			uint64_t key = a < b ? (uint64_t)a << 32 | b
			                     : (uint64_t)b << 32 | a;
			size_t h = (size_t)mix64(key) & (size - 1);
			while (keys[h] != UINT64_MAX && keys[h] != key)
				h = (h + 1) & (size - 1);
			if (keys[h] != key) {
				keys[h] = key;
				vals[h] = (uint32_t)m->vertices;
				double *p = m->xyz + 3 * m->vertices++;
				for (int c = 0; c < 3; c++)
					p[c] = 0.5 * (m->xyz[3 * a + c] +
					              m->xyz[3 * b + c]);
			}
			mid[k] = vals[h];
		}
		uint32_t split[12] = {v[0], mid[0], mid[2], mid[0],
		                      v[1], mid[1], mid[2], mid[1],
		                      v[2], mid[0], mid[1], mid[2]};
		memcpy(tri + 12 * t, split, sizeof split);
	}
	free(keys);
	free(vals);
	free(m->tri);
	m->tri = tri;
	m->triangles = 4 * nt;
	return 0;
}

/* Writes s as a binary PLY and times reading it back as a mesh file (the
 * read of a mesh of that size); the mesh read replaces s.  -1 on failure. */
static double time_read_as_ply(soup *s)
{
	char tmp[] = "/tmp/drape-bench-XXXXXX", path[64];
	int fd = mkstemp(tmp);
	FILE *f = fd >= 0 ? fdopen(fd, "wb") : NULL;
	if (!f)
		return -1;
	snprintf(path, sizeof path, "%s.ply", tmp); /* the reader wants .ply */
	fprintf(f,
	        "ply\nformat binary_little_endian 1.0\n"
	        "element vertex %zu\nproperty float x\n"
	        "property float y\nproperty float z\n"
	        "element face %zu\n"
	        "property list uchar int vertex_indices\n"
	        "end_header\n",
	        s->vertices, s->triangles);
	for (size_t v = 0; v < s->vertices; v++) {
		float p[3] = {(float)s->xyz[3 * v], (float)s->xyz[3 * v + 1],
		              (float)s->xyz[3 * v + 2]};
		fwrite(p, sizeof p, 1, f);
	}
	for (size_t t = 0; t < s->triangles; t++) {
		unsigned char three = 3;
		int32_t idx[3] = {(int32_t)s->tri[3 * t],
		                  (int32_t)s->tri[3 * t + 1],
		                  (int32_t)s->tri[3 * t + 2]};
		fwrite(&three, 1, 1, f);
		fwrite(idx, sizeof idx, 1, f);
	}
	fclose(f);
	if (rename(tmp, path)) {
		unlink(tmp);
		return -1;
	}
	const char *paths[1] = {path};
	drape_mesh *again = NULL;
	drape_error err;
	double t0 = now();
	int bad = drape_mesh_read(paths, 1, NULL, &again, &err) != DRAPE_OK;
	double t = now() - t0;
	unlink(path);
	if (bad)
		return -1;
	soup_free(s);
	bad = soup_from_mesh(s, again);
	drape_mesh_free(again);
	return bad ? -1 : t;
}

/* When each phase of the bake began, from its progress reports. */
typedef struct phase_clock {
	double topology, grid, grid_done;
} phase_clock;

static int on_progress(void *user, const char *phase, uint64_t done,
                       uint64_t total)
{
	phase_clock *c = user;
	double t = now();
	if (!strcmp(phase, "topology") && !c->topology)
		c->topology = t;
	if (!strcmp(phase, "grid") && done == 0 && !c->grid)
		c->grid = t;
	if (!strcmp(phase, "grid") && done == total && total)
		c->grid_done = t;
	return 0;
}

int main(int argc, char **argv)
{
	int subdivisions = 0, resolution = 256, threads = 0, c;
	long points = 19000;
	const char *out = NULL;
	while ((c = getopt(argc, argv, "s:r:p:j:o:")) != -1) {
		switch (c) {
		case 's': subdivisions = atoi(optarg); break;
		case 'r': resolution = atoi(optarg); break;
		case 'p': points = atol(optarg); break;
		case 'j': threads = atoi(optarg); break;
		case 'o': out = optarg; break;
		default: return 1;
		}
	}
	if (optind + 1 != argc) {
		fprintf(stderr, "usage: bake_bench MESH [-s N] [-r RES] [-p N] "
		                "[-j N] [-o OUT.vdb]\n");
		return 1;
	}
	drape_error err;
	drape_mesh *m = NULL;
	const char *paths[1] = {argv[optind]};
	double t0 = now();
	if (drape_mesh_read(paths, 1, NULL, &m, &err)) {
		fprintf(stderr, "%s: %s\n", err.file, err.message);
		return 2;
	}
	double t_read = now() - t0;
	soup s;
	if (soup_from_mesh(&s, m))
		return 3;
	drape_mesh_free(m);
	for (int i = 0; i < subdivisions; i++)
		if (subdivide(&s))
			return 3;
	if (subdivisions > 0 && (t_read = time_read_as_ply(&s)) < 0)
		return 3;

	/* the bake, its phases timed at the progress reports */
	drape_triangles tri = {.positions = s.xyz,
	                       .vertex_count = s.vertices,
	                       .indices = s.tri,
	                       .triangle_count = s.triangles};
	drape_bake_options opt;
	drape_bake_options_init(&opt);
	opt.resolution = resolution;
	opt.points = (uint64_t)points;
	opt.levels = 5;
	opt.threads = threads;
	phase_clock clk = {0, 0, 0};
	drape_progress progress = {on_progress, &clk};
	drape_bake *b = NULL;
	t0 = now();
	if (drape_bake_triangles(&tri, &opt, &progress, &b, &err)) {
		fprintf(stderr, "bake: %s\n", err.message);
		return 3;
	}
	double t_end = now();
	double t_setup = clk.topology - t0,
	       t_topology = clk.grid - clk.topology;
	double t_grid = clk.grid_done - clk.grid,
	       t_sample = t_end - clk.grid_done;
	drape_bake_summary sum;
	drape_bake_summarize(b, &sum);

	t0 = now();
	long long ref_voxels =
	    bench_mesh_to_volume(s.xyz, s.vertices, s.tri, s.triangles,
	                         sum.voxel_size, sum.band, threads);
	double t_ref = now() - t0;

	double t_write = 0;
	long long file_size = -1;
	if (out) {
		t0 = now();
		if (drape_bake_write(b, out, &err)) {
			fprintf(stderr, "write: %s\n", err.message);
			return 3;
		}
		t_write = now() - t0;
		FILE *f = fopen(out, "rb");
		if (f) {
			fseek(f, 0, SEEK_END);
			file_size = ftell(f);
			fclose(f);
		}
	}
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	double total =
	    t_read + t_setup + t_topology + t_grid + t_sample + t_write;
	printf(
	    "triangles=%zu resolution=%d threads=%d read_s=%.3f "
	    "setup_s=%.3f topology_s=%.3f grid_s=%.3f sampling_s=%.3f "
	    "write_s=%.3f total_s=%.3f finest_points=%llu active_voxels=%llu "
	    "meshToVolume_s=%.3f meshToVolume_voxels=%lld "
	    "grid_vs_meshToVolume=%.2f peak_rss_mb=%.0f file_mb=%.1f\n",
	    s.triangles, resolution, threads, t_read, t_setup, t_topology,
	    t_grid, t_sample, t_write, total, (unsigned long long)sum.points,
	    (unsigned long long)sum.active_voxels, t_ref, ref_voxels,
	    t_grid / t_ref, (double)ru.ru_maxrss / 1024.0,
	    file_size >= 0 ? (double)file_size / 1048576.0 : 0.0);
	drape_bake_free(b);
	soup_free(&s);
	return 0;
}
