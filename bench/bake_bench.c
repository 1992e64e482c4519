/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * bake_bench - times the phases of a bake on one mesh, optionally
 * subdivided (1:4 midpoint split, watertight), against OpenVDB's own
 * meshToVolume with a polygon-index grid for the same band and voxel size.
 *
 *   bake_bench MESH [-s SUBDIVISIONS] [-r RESOLUTION] [-p POINTS]
 *              [-j THREADS] [-o OUT.vdb]
 *
 * Prints one line of key=value figures.
 */
#include "../src/bake_internal.h"
#include "../src/hash.h"
#include "../src/mesh.h"
#include "../src/sample.h"
#include "../vdb/drape_vdb.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* One 1:4 split; edge midpoints shared through a hash of vertex pairs. */
static void subdivide(mesh *m)
{
	size_t nt = m->triangle_count, size = 16;
	while (size < 6 * nt)
		size *= 2;
	uint64_t *keys = malloc(size * sizeof *keys);
	uint32_t *vals = malloc(size * sizeof *vals);
	memset(keys, 0xff, size * sizeof *keys);
	size_t nv = m->vertex_count + 3 * nt / 2 + 3 * nt % 2 + nt;
	m->xyz = realloc(m->xyz, 3 * sizeof(double) * nv);
	uint32_t *tri = malloc(12 * nt * sizeof *tri);
	uint32_t *obj = malloc(4 * nt * sizeof *obj);
	for (size_t t = 0; t < nt; t++) {
		uint32_t v[3], mid[3];
		for (int k = 0; k < 3; k++)
			v[k] = m->tri[3 * t + k];
		for (int k = 0; k < 3; k++) {
			uint32_t a = v[k], b = v[(k + 1) % 3];
			uint64_t key = a < b ? (uint64_t)a << 32 | b
			                     : (uint64_t)b << 32 | a;
			size_t h = (size_t)hash_mix64(key) & (size - 1);
			while (keys[h] != UINT64_MAX && keys[h] != key)
				h = (h + 1) & (size - 1);
			if (keys[h] != key) {
				keys[h] = key;
				vals[h] = (uint32_t)m->vertex_count;
				double *p = m->xyz + 3 * m->vertex_count++;
				for (int c = 0; c < 3; c++)
					p[c] = 0.5 * (m->xyz[3 * a + c] +
					              m->xyz[3 * b + c]);
			}
			mid[k] = vals[h];
		}
		uint32_t *o = tri + 12 * t;
		uint32_t split[12] = {v[0],   mid[0], mid[2], mid[0],
		                      v[1],   mid[1], mid[2], mid[1],
		                      v[2],   mid[0], mid[1], mid[2]};
		memcpy(o, split, sizeof split);
		for (int k = 0; k < 4; k++)
			obj[4 * t + k] = m->object[t];
	}
	free(keys);
	free(vals);
	free(m->tri);
	free(m->object);
	m->tri = tri;
	m->object = obj;
	m->triangle_count = 4 * nt;
	m->triangle_capacity = 4 * nt;
	m->vertex_capacity = nv;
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
	mesh m;
	mesh_init(&m);
	double t0 = now();
	if (mesh_read_file(&m, argv[optind], 0, NULL, &err)) {
		fprintf(stderr, "%s: %s\n", err.file, err.message);
		return 2;
	}
	double t_read = now() - t0;
	for (int i = 0; i < subdivisions; i++)
		subdivide(&m);
	if (subdivisions > 0) {
		/* time reading the subdivided mesh as a file (binary PLY) */
		char path[] = "/tmp/drape-bench-XXXXXX";
		int fd = mkstemp(path);
		FILE *f = fd >= 0 ? fdopen(fd, "wb") : NULL;
		if (f) {
			fprintf(f, "ply\nformat binary_little_endian 1.0\n"
			           "element vertex %zu\nproperty float x\n"
			           "property float y\nproperty float z\n"
			           "element face %zu\n"
			           "property list uchar int vertex_indices\n"
			           "end_header\n",
			        m.vertex_count, m.triangle_count);
			for (size_t v = 0; v < m.vertex_count; v++) {
				float p[3] = {(float)m.xyz[3 * v],
				              (float)m.xyz[3 * v + 1],
				              (float)m.xyz[3 * v + 2]};
				fwrite(p, sizeof p, 1, f);
			}
			for (size_t t = 0; t < m.triangle_count; t++) {
				unsigned char three = 3;
				int32_t idx[3] = {(int32_t)m.tri[3 * t],
				                  (int32_t)m.tri[3 * t + 1],
				                  (int32_t)m.tri[3 * t + 2]};
				fwrite(&three, 1, 1, f);
				fwrite(idx, sizeof idx, 1, f);
			}
			fclose(f);
			mesh again;
			mesh_init(&again);
			t0 = now();
			char ply[64];
			snprintf(ply, sizeof ply, "%s.ply", path);
			rename(path, ply);
			if (mesh_read_file(&again, ply, 0, NULL, &err) == 0)
				t_read = now() - t0;
			unlink(ply);
			mesh_free(&m);
			m = again;
		}
	}

	/* the bake's own phases, as drape_bake_meshes runs them */
	struct drape_bake *b = calloc(1, sizeof *b);
	b->resolution = resolution;
	b->band = 3;
	b->seed = 1;
	double lo[3] = {INFINITY, INFINITY, INFINITY},
	       hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	for (size_t v = 0; v < m.vertex_count; v++)
		for (int a = 0; a < 3; a++) {
			double x = m.xyz[3 * v + a];
			lo[a] = x < lo[a] ? x : lo[a];
			hi[a] = x > hi[a] ? x : hi[a];
		}
	double longest = 0;
	for (int a = 0; a < 3; a++)
		longest = hi[a] - lo[a] > longest ? hi[a] - lo[a] : longest;
	double voxel = longest / resolution;

	t0 = now();
	double area = sample_surface_area(&m);
	b->levels = 5;
	b->rM = sqrt(SAMPLE_DENSITY * area / (double)points);
	b->r0 = b->rM * 16;
	if (mesh_find_open_edges(&m, &err))
		return 3;
	double t_topology = now() - t0;

	t0 = now();
	if (dvdb_build_closest_grid(&m, voxel, 3, threads, &b->grid, &err)) {
		fprintf(stderr, "grid: %s\n", err.message);
		return 3;
	}
	double t_grid = now() - t0;

	t0 = now();
	if (sample_hierarchy(&m, b, threads, NULL, &err)) {
		fprintf(stderr, "sampling: %s\n", err.message);
		return 3;
	}
	double t_sample = now() - t0;

	t0 = now();
	long long ref_voxels =
	    dvdb_reference_mesh_to_volume(&m, voxel, 3, threads);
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
	double total = t_read + t_topology + t_grid + t_sample + t_write;
	printf("triangles=%zu resolution=%d threads=%d read_s=%.3f "
	       "topology_s=%.3f grid_s=%.3f sampling_s=%.3f write_s=%.3f "
	       "total_s=%.3f finest_points=%zu active_voxels=%zu "
	       "meshToVolume_s=%.3f meshToVolume_voxels=%lld "
	       "grid_vs_meshToVolume=%.2f peak_rss_mb=%.0f file_mb=%.1f\n",
	       m.triangle_count, resolution, threads, t_read, t_topology,
	       t_grid, t_sample, t_write, total, b->point_count,
	       grid_active_voxels(&b->grid), t_ref, ref_voxels,
	       t_grid / t_ref, (double)ru.ru_maxrss / 1024.0,
	       file_size >= 0 ? (double)file_size / 1048576.0 : 0.0);
	drape_bake_free(b);
	mesh_free(&m);
	return 0;
}
