/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The deformation point hierarchy and the bake file. */
#include "harness.h"
#include "mesh_fixture.h"

#include "../vdb/drape_vdb.h"
#include "bake_internal.h"
#include "hash.h"
#include "sample.h"
#include "vdb_seal.h"

#include <string.h>
#include <sys/stat.h>

static drape_bake *bake_corner(int threads, uint64_t points, drape_error *e)
{
	const char *paths[1] = {fixture("corner", 6, ".obj")};
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = 48;
	o.points = points;
	o.threads = threads;
	drape_bake *b = NULL;
	if (drape_bake_meshes(paths, 1, &o, NULL, &b, e))
		printf("# bake failed: %s\n", e->message);
	return b;
}

static double dist2(const drape_bake *b, size_t i, double x, double y, double z)
{
	double dx = b->px[i] - x, dy = b->py[i] - y, dz = b->pz[i] - z;
	return dx * dx + dy * dy + dz * dz;
}

TEST(levels_are_poisson_disk_nested_and_cover)
{
	drape_error e;
	drape_bake *b = bake_corner(0, 3000, &e);
	CHECK(b != NULL);
	if (!b)
		return;
	CHECK(b->levels >= 3);
	/* --points N sets r_M from the sampling density SAMPLE_DENSITY (0.60
	 * per r_M^2, measured on a closed mesh: bench/bake lands within 0.1 %
	 * of N).  Greedy sampling jams near the density of random sequential
	 * adsorption, 0.70 (discs of radius r_M / 2 covering 0.547); a small
	 * open scene under a short hierarchy packs up to it.  So the count
	 * lies between 0.9 N and 0.70 / 0.60 N, with 10 % to spare */
	printf("# %zu finest points for 3000 asked\n", b->point_count);
	CHECK(b->point_count >= 0.9 * 3000 &&
	      b->point_count <= 1.1 * (0.70 / SAMPLE_DENSITY) * 3000);
	for (int j = 0; j < b->levels; j++) {
		size_t n = b->level_end[j];
		double r = bake_level_radius(b, j), min2 = 1e300;
		CHECK(j == 0 || n > b->level_end[j - 1]);
		for (size_t i = 0; i < n; i++)
			for (size_t k = i + 1; k < n; k++) {
				double d =
				    dist2(b, i, b->px[k], b->py[k], b->pz[k]);
				min2 = d < min2 ? d : min2;
			}
		printf("# level %d: %zu points, r %.4g, min distance %.4g\n", j,
		       n, r, sqrt(min2));
		CHECK(sqrt(min2) >= r);
		/* coverage: random surface points are within 2 r_j */
		double worst = 0;
		for (uint64_t s = 0; s < 400; s++) {
			double u = hash_unit(2 * s), v = hash_unit(2 * s + 1);
			double x = s & 1 ? 0 : u, y = v, z = s & 1 ? u : 0;
			double best = 1e300;
			for (size_t i = 0; i < n; i++) {
				double d = dist2(b, i, x, y, z);
				best = d < best ? d : best;
			}
			worst = worse(worst, sqrt(best));
		}
		CHECK(worst <= 2 * r);
	}
	/* every point on the floor (z = 0) or the wall (x = 0), with the
	 * normal of its face */
	for (size_t i = 0; i < b->point_count; i++) {
		int floor = fabsf(b->pz[i]) < 1e-6f,
		    wall = fabsf(b->px[i]) < 1e-6f;
		CHECK(floor || wall);
		CHECK(fabsf(fabsf(floor ? b->nz[i] : b->nx[i]) - 1) < 1e-6f);
		CHECK(b->object[i] == 0);
	}
	drape_bake_free(b);
}

TEST(same_bytes_for_one_and_two_threads)
{
	drape_error e;
	drape_bake *a = bake_corner(1, 2000, &e), *b = bake_corner(2, 2000, &e);
	CHECK(a && b);
	if (!a || !b)
		return;
	char pa[400], pb[400];
	snprintf(pa, sizeof pa, "%s/a.vdb", fixture_dir);
	snprintf(pb, sizeof pb, "%s/b.vdb", fixture_dir);
	CHECK(drape_bake_write(a, pa, &e) == DRAPE_OK);
	CHECK(drape_bake_write(b, pb, &e) == DRAPE_OK);
	size_t na, nb;
	char *da = slurp(pa, &na), *db = slurp(pb, &nb);
	CHECK(da && db && na == nb && na > 1000 && memcmp(da, db, na) == 0);
	free(da);
	free(db);
	drape_bake_free(a);
	drape_bake_free(b);
}

/* Two objects in memory, interleaved with other data (a stride): a plane
 * of 3 x 3 vertices with one degenerate triangle, and a tilted square. */
typedef struct vertex {
	double p[3];
	float uv[2];
} vertex;

static vertex memory_vertices[13];
static uint32_t memory_indices[3 * 11], memory_objects[11];

static void make_memory_scene(drape_triangles *t)
{
	size_t nv = 0, nt = 0;
	for (int j = 0; j < 3; j++)
		for (int i = 0; i < 3; i++)
			memory_vertices[nv++] =
			    (vertex){{0.5 * i, 0.5 * j, 0}, {0, 0}};
	for (int j = 0; j < 2; j++)
		for (int i = 0; i < 2; i++) {
			uint32_t a = (uint32_t)(3 * j + i),
			         quad[6] = {a, a + 1, a + 4, a, a + 4, a + 3};
			for (int k = 0; k < 2; k++, nt++) {
				memcpy(memory_indices + 3 * nt, quad + 3 * k,
				       3 * sizeof *quad);
				memory_objects[nt] = 0;
			}
		}
	uint32_t degenerate[3] = {0, 0, 1};
	memcpy(memory_indices + 3 * nt, degenerate, sizeof degenerate);
	memory_objects[nt++] = 0;
	const double sq[4][3] = {
	    {0.2, 0.2, 0.3}, {0.8, 0.2, 0.5}, {0.8, 0.8, 0.5}, {0.2, 0.8, 0.3}};
	for (int k = 0; k < 4; k++)
		memory_vertices[nv++] =
		    (vertex){{sq[k][0], sq[k][1], sq[k][2]}, {1, 1}};
	uint32_t tris[6] = {9, 10, 11, 9, 11, 12};
	memcpy(memory_indices + 3 * nt, tris, sizeof tris);
	memory_objects[nt++] = 1;
	memory_objects[nt++] = 1;
	memset(t, 0, sizeof *t);
	t->positions = memory_vertices[0].p;
	t->position_stride = sizeof(vertex);
	t->vertex_count = nv;
	t->indices = memory_indices;
	t->triangle_count = nt;
	t->objects = memory_objects;
	t->object_count = 2;
}

/* Object o of the memory scene as an OBJ file, vertices in their order. */
static void write_obj(const char *path, uint32_t o, uint32_t first,
                      uint32_t count)
{
	FILE *f = fopen(path, "w");
	for (uint32_t v = first; v < first + count; v++)
		fprintf(f, "v %.17g %.17g %.17g\n", memory_vertices[v].p[0],
		        memory_vertices[v].p[1], memory_vertices[v].p[2]);
	for (size_t t = 0; t < 11; t++)
		if (memory_objects[t] == o)
			fprintf(f, "f %u %u %u\n",
			        memory_indices[3 * t] - first + 1,
			        memory_indices[3 * t + 1] - first + 1,
			        memory_indices[3 * t + 2] - first + 1);
	fclose(f);
}

static char *bake_bytes(drape_bake *b, const char *name, size_t *size)
{
	char path[400];
	drape_error e;
	snprintf(path, sizeof path, "%s/%s", fixture_dir, name);
	if (!b || drape_bake_write(b, path, &e))
		return NULL;
	return slurp(path, size);
}

TEST(triangles_from_memory_bake_as_the_same_files_do)
{
	drape_triangles t;
	make_memory_scene(&t);
	char p0[400], p1[400];
	snprintf(p0, sizeof p0, "%s/plane.obj", fixture_dir);
	snprintf(p1, sizeof p1, "%s/square.obj", fixture_dir);
	write_obj(p0, 0, 0, 9);
	write_obj(p1, 1, 9, 4);
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = 32;
	o.points = 400;
	drape_error e;
	const char *paths[2] = {p0, p1};
	drape_bake *from_files = NULL, *from_memory = NULL, *unnamed = NULL;
	CHECK(drape_bake_meshes(paths, 2, &o, NULL, &from_files, &e) ==
	      DRAPE_OK);
	/* the files' names and checksums: what a program would pass */
	size_t n0, n1;
	char *d0 = slurp(p0, &n0), *d1 = slurp(p1, &n1);
	drape_object_info info[2] = {{p0, hash_fnv1a64(d0, n0), 0},
	                             {p1, hash_fnv1a64(d1, n1), 0}};
	free(d0);
	free(d1);
	t.info = info;
	CHECK(drape_bake_triangles(&t, &o, NULL, &from_memory, &e) == DRAPE_OK);
	size_t na = 0, nb = 0;
	char *a = bake_bytes(from_files, "files.vdb", &na);
	char *b = bake_bytes(from_memory, "memory.vdb", &nb);
	CHECK(a && b && na == nb && na > 1000 && memcmp(a, b, na) == 0);
	free(a);
	free(b);
	/* the degenerate triangle is left out and counted in both */
	uint64_t tris = 0, degen = 0;
	CHECK(drape_bake_object_info(from_memory, 0, NULL, NULL, &tris, &degen,
	                             &e) == DRAPE_OK);
	CHECK(tris == 8 && degen == 1);

	/* without names: "object N" and a checksum of the triangles, the same
	 * for the same triangles whatever the stride */
	t.info = NULL;
	CHECK(drape_bake_triangles(&t, &o, NULL, &unnamed, &e) == DRAPE_OK);
	const char *name = NULL;
	uint64_t sum = 0, sum2 = 0;
	CHECK(drape_bake_object_info(unnamed, 1, &name, &sum, &tris, NULL,
	                             &e) == DRAPE_OK);
	CHECK(name && strcmp(name, "object 1") == 0 && tris == 2 && sum != 0);
	double packed[13 * 3];
	for (int v = 0; v < 13; v++)
		memcpy(packed + 3 * v, memory_vertices[v].p,
		       sizeof packed[0] * 3);
	t.positions = packed;
	t.position_stride = 0;
	drape_bake *again = NULL;
	CHECK(drape_bake_triangles(&t, &o, NULL, &again, &e) == DRAPE_OK);
	CHECK(drape_bake_object_info(again, 1, NULL, &sum2, NULL, NULL, &e) ==
	      DRAPE_OK);
	CHECK(sum == sum2);
	drape_bake_free(again);
	drape_bake_free(unnamed);
	drape_bake_free(from_files);
	drape_bake_free(from_memory);
}

TEST(bad_triangles_are_refused_with_the_reason)
{
	drape_triangles t;
	drape_bake *b = NULL;
	drape_error e;
	make_memory_scene(&t);
	memory_indices[4] = 13;
	CHECK(drape_bake_triangles(&t, NULL, NULL, &b, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "triangle 2 refers to vertex 13");
	make_memory_scene(&t);
	memory_objects[10] = 2;
	CHECK(drape_bake_triangles(&t, NULL, NULL, &b, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "triangle 11 belongs to object 2 of 2");
	make_memory_scene(&t);
	memory_vertices[3].p[1] = NAN;
	CHECK(drape_bake_triangles(&t, NULL, NULL, &b, &e) == DRAPE_E_INPUT);
	CHECK_STR_CONTAINS(e.message, "vertex 4 has a NaN");
	make_memory_scene(&t);
	t.position_stride = 8;
	CHECK(drape_bake_triangles(&t, NULL, NULL, &b, &e) == DRAPE_E_INVALID);
	make_memory_scene(&t);
	t.triangle_count = 0;
	CHECK(drape_bake_triangles(&t, NULL, NULL, &b, &e) == DRAPE_E_INPUT);
	CHECK(b == NULL);
}

/* The corner bake, written by write (drape_bake_write or _export) and read
 * back: 1 with both, 0 (nothing to free) otherwise. */
static int written_and_read(drape_status (*write)(const drape_bake *,
                                                  const char *, drape_error *),
                            const char *name, drape_bake **a, drape_bake **b)
{
	drape_error e;
	*a = bake_corner(0, 1500, &e);
	*b = NULL;
	CHECK(*a != NULL);
	if (!*a)
		return 0;
	char path[400];
	snprintf(path, sizeof path, "%s/%s", fixture_dir, name);
	CHECK(write(*a, path, &e) == DRAPE_OK);
	CHECK(drape_bake_read(path, b, &e) == DRAPE_OK);
	if (!*b) {
		printf("# %s\n", e.message);
		drape_bake_free(*a);
		return 0;
	}
	return 1;
}

TEST(file_round_trip_is_exact)
{
	drape_bake *a, *b;
	if (!written_and_read(drape_bake_write, "rt.vdb", &a, &b))
		return;
	CHECK(a->point_count == b->point_count && a->levels == b->levels);
	CHECK(memcmp(a->level_end, b->level_end, sizeof a->level_end) == 0);
	size_t n = a->point_count;
	/* every attribute: positions (the id attribute restores their order,
	 * the level their prefix), normals, objects */
	CHECK(memcmp(a->px, b->px, n * 4) == 0 &&
	      memcmp(a->py, b->py, n * 4) == 0 &&
	      memcmp(a->pz, b->pz, n * 4) == 0);
	CHECK(memcmp(a->nx, b->nx, n * 4) == 0 &&
	      memcmp(a->ny, b->ny, n * 4) == 0 &&
	      memcmp(a->nz, b->nz, n * 4) == 0);
	CHECK(memcmp(a->object, b->object, n * 4) == 0);
	CHECK(a->r0 == b->r0 && a->rM == b->rM && a->seed == b->seed);
	CHECK(a->resolution == b->resolution && a->band == b->band);
	CHECK(memcmp(a->bounds_min, b->bounds_min, sizeof a->bounds_min) == 0 &&
	      memcmp(a->bounds_max, b->bounds_max, sizeof a->bounds_max) == 0);
	CHECK(a->grid.brick_count == b->grid.brick_count);
	CHECK(a->grid.voxel_size == b->grid.voxel_size);
	size_t nb = a->grid.brick_count;
	CHECK(memcmp(a->grid.origin, b->grid.origin, nb * 12) == 0);
	CHECK(memcmp(a->grid.mask, b->grid.mask, nb * 64) == 0);
	CHECK(memcmp(a->grid.code, b->grid.code, nb * sizeof *a->grid.code) ==
	      0);
	CHECK(a->grid.data_bytes == b->grid.data_bytes &&
	      memcmp(a->grid.data, b->grid.data, a->grid.data_bytes) == 0);
	CHECK(b->mesh_count == 1 &&
	      a->meshes[0].checksum == b->meshes[0].checksum &&
	      a->meshes[0].triangles == b->meshes[0].triangles &&
	      a->meshes[0].degenerate == b->meshes[0].degenerate &&
	      strcmp(a->meshes[0].name, b->meshes[0].name) == 0);
	drape_bake_free(a);
	drape_bake_free(b);
}

/* An exported bake holds the closest points as floats, which read back
 * within a hundredth of a voxel of the packed ones, on the same band. */
TEST(exported_bake_reads_back_within_a_hundredth_of_a_voxel)
{
	drape_bake *a, *b;
	if (!written_and_read(drape_bake_export, "export.vdb", &a, &b))
		return;
	const offset_grid *ga = &a->grid, *gb = &b->grid;
	CHECK(ga->brick_count == gb->brick_count);
	size_t nb = ga->brick_count < gb->brick_count ? ga->brick_count
	                                              : gb->brick_count;
	CHECK(memcmp(ga->origin, gb->origin, nb * 12) == 0);
	CHECK(memcmp(ga->mask, gb->mask, nb * 64) == 0);
	double worst = 0;
	for (size_t k = 0; k < nb; k++)
		for (unsigned v = 0; v < GRID_BRICK_VOXELS; v++) {
			if (!grid_voxel_active(ga->mask + 8 * k, v))
				continue;
			float p[3], q[3];
			grid_voxel_point(ga, k, v, p);
			grid_voxel_point(gb, k, v, q);
			double d = sqrt((double)(p[0] - q[0]) * (p[0] - q[0]) +
			                (double)(p[1] - q[1]) * (p[1] - q[1]) +
			                (double)(p[2] - q[2]) * (p[2] - q[2]));
			worst = d > worst ? d : worst;
		}
	printf("# exported and read back: worst %.5f voxel\n",
	       worst / ga->voxel_size);
	CHECK(worst <= 0.01 * ga->voxel_size);
	drape_bake_free(a);
	drape_bake_free(b);
}

TEST(seed_changes_the_points)
{
	const char *paths[1] = {fixture("plane", 3, ".obj")};
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = 32;
	o.points = 300;
	drape_bake *a = NULL, *b = NULL;
	drape_error e;
	CHECK(drape_bake_meshes(paths, 1, &o, NULL, &a, &e) == DRAPE_OK);
	o.seed = 2;
	CHECK(drape_bake_meshes(paths, 1, &o, NULL, &b, &e) == DRAPE_OK);
	CHECK(a && b &&
	      (a->point_count != b->point_count ||
	       memcmp(a->px, b->px, a->point_count * 4) != 0));
	drape_bake_free(a);
	drape_bake_free(b);
}

static int cancel_in_grid(void *user, const char *phase, uint64_t d, uint64_t t)
{
	(void)user;
	(void)d;
	(void)t;
	return strcmp(phase, "grid") == 0;
}

TEST(options_are_checked_and_cancel_works)
{
	const char *paths[1] = {fixture("plane", 2, ".obj")};
	drape_bake_options o;
	drape_bake_options_init(&o);
	drape_bake *b = (drape_bake *)1;
	drape_error e;
	o.resolution = 2;
	CHECK(drape_bake_meshes(paths, 1, &o, NULL, &b, &e) == DRAPE_E_INVALID);
	CHECK(b == NULL);
	CHECK_STR_CONTAINS(e.message, "resolution");
	drape_bake_options_init(&o);
	o.points = 100;
	o.r0 = 0.1;
	o.levels = 3;
	CHECK(drape_bake_meshes(paths, 1, &o, NULL, &b, &e) == DRAPE_E_INVALID);
	drape_bake_options_init(&o);
	o.resolution = 16;
	drape_progress p = {cancel_in_grid, NULL};
	CHECK(drape_bake_meshes(paths, 1, &o, &p, &b, &e) == DRAPE_E_CANCELLED);
	CHECK(b == NULL);
}

TEST(reading_bad_files_fails_cleanly)
{
	drape_bake *b = (drape_bake *)1;
	drape_error e;
	char path[400];
	snprintf(path, sizeof path, "%s/none.vdb", fixture_dir);
	CHECK(drape_bake_read(path, &b, &e) == DRAPE_E_IO);
	CHECK(b == NULL);
	snprintf(path, sizeof path, "%s/junk.vdb", fixture_dir);
	FILE *f = fopen(path, "w");
	fputs("this is not a vdb file\n", f);
	fclose(f);
	CHECK(drape_bake_read(path, &b, &e) == DRAPE_E_INPUT);
	CHECK(strcmp(e.file, path) == 0);
	printf("# %s\n", e.message);
}

/* decodes bytes as a bake; 1 when refused as bad input */
static int refused(const unsigned char *bytes, size_t size, drape_error *e)
{
	struct drape_bake *b = calloc(1, sizeof *b);
	drape_status st = dvdb_decode_bake(bytes, size, "t.vdb", b, e);
	drape_bake_free(b);
	return st == DRAPE_E_INPUT;
}

static void put_u32(unsigned char *p, uint32_t v)
{
	memcpy(p, &v, 4);
}

/* Every flipped bit and every cut is refused before OpenVDB parses the
 * bytes (before the seal, a flipped bit aborted inside OpenVDB or changed
 * the answers; a cut file allocated gigabytes), and so are lengths and
 * counts that run past the end of the file. */
TEST(damaged_bytes_are_refused_before_openvdb_reads_them)
{
	drape_error e;
	drape_bake *b = bake_corner(0, 2000, &e);
	CHECK(b != NULL);
	if (!b)
		return;
	void *raw = NULL;
	size_t size = 0;
	CHECK(dvdb_encode_bake(b, 0, &raw, &size, &e) == DRAPE_OK);
	drape_bake_free(b);
	if (!raw)
		return;
	unsigned char *bytes = raw, *copy = malloc(size);
	struct drape_bake *ok = calloc(1, sizeof *ok);
	CHECK(dvdb_decode_bake(bytes, size, "t.vdb", ok, &e) == DRAPE_OK);
	drape_bake_free(ok);
	int flips = 0, flips_refused = 0, cuts = 0, cuts_refused = 0;
	for (int k = 0; k < 400; k++) {
		/* spread over the file, the header and metadata densely */
		size_t at = k < 100 ? (size_t)k * 7 % 700
		                    : (size_t)(hash_unit((uint64_t)k) * size);
		memcpy(copy, bytes, size);
		copy[at] ^= (unsigned char)(1u << (k % 8));
		flips++;
		flips_refused += refused(copy, size, &e);
		if (k < 100) {
			size_t cut = (size_t)(hash_unit(~(uint64_t)k) * size);
			cuts++;
			cuts_refused += refused(bytes, cut, &e);
		}
	}
	printf("# %d of %d flipped bits, %d of %d cuts refused\n",
	       flips_refused, flips, cuts_refused, cuts);
	CHECK(flips_refused == flips && cuts_refused == cuts);
	/* lengths and counts forged past the end are named as such, checksum
	 * or not */
	vdb_layout l;
	CHECK(vdb_walk(bytes, size, "t.vdb", &l, &e) == DRAPE_OK);
	memcpy(copy, bytes, size);
	put_u32(copy + l.meta_at - 4, 0xfffffff0u);
	CHECK(refused(copy, size, &e) &&
	      strstr(e.message, "the metadata count exceeds the file"));
	memcpy(copy, bytes, size);
	put_u32(copy + l.meta_at, 0x7ffffff0u);
	CHECK(refused(copy, size, &e) &&
	      strstr(e.message, "a metadata entry runs past the end"));
	memcpy(copy, bytes, size);
	put_u32(copy + l.grids_at, 1u << 30);
	CHECK(refused(copy, size, &e) &&
	      strstr(e.message, "the grid count exceeds the file"));
	free(copy);
	free(raw);
}

int main(void)
{
	RUN(levels_are_poisson_disk_nested_and_cover);
	RUN(same_bytes_for_one_and_two_threads);
	RUN(triangles_from_memory_bake_as_the_same_files_do);
	RUN(bad_triangles_are_refused_with_the_reason);
	RUN(file_round_trip_is_exact);
	RUN(exported_bake_reads_back_within_a_hundredth_of_a_voxel);
	RUN(seed_changes_the_points);
	RUN(options_are_checked_and_cancel_works);
	RUN(reading_bad_files_fails_cleanly);
	RUN(damaged_bytes_are_refused_before_openvdb_reads_them);
	fixture_cleanup();
	return harness_done();
}
