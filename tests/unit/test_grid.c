/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The offset grid: exact closest points, the open-boundary rule, sampling. */
#include "harness.h"
#include "mesh_fixture.h"

#include "bake_internal.h"
#include "hash.h"
#include "mesh.h"

#include <string.h>

typedef struct v3 {
	double x, y, z;
} v3;
static v3 sub(v3 a, v3 b)
{
	return (v3){a.x - b.x, a.y - b.y, a.z - b.z};
}
static v3 add(v3 a, v3 b)
{
	return (v3){a.x + b.x, a.y + b.y, a.z + b.z};
}
static v3 mul(v3 a, double s)
{
	return (v3){a.x * s, a.y * s, a.z * s};
}
static double dot(v3 a, v3 b)
{
	return a.x * b.x + a.y * b.y + a.z * b.z;
}

/* Closest point on triangle abc to p (the Voronoi-region method). */
static v3 closest_on_triangle(v3 p, v3 a, v3 b, v3 c)
{
	v3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
	double d1 = dot(ab, ap), d2 = dot(ac, ap);
	if (d1 <= 0 && d2 <= 0)
		return a;
	v3 bp = sub(p, b);
	double d3 = dot(ab, bp), d4 = dot(ac, bp);
	if (d3 >= 0 && d4 <= d3)
		return b;
	double vc = d1 * d4 - d3 * d2;
	if (vc <= 0 && d1 >= 0 && d3 <= 0)
		return add(a, mul(ab, d1 / (d1 - d3)));
	v3 cp = sub(p, c);
	double d5 = dot(ab, cp), d6 = dot(ac, cp);
	if (d6 >= 0 && d5 <= d6)
		return c;
	double vb = d5 * d2 - d1 * d6;
	if (vb <= 0 && d2 >= 0 && d6 <= 0)
		return add(a, mul(ac, d2 / (d2 - d6)));
	double va = d3 * d6 - d5 * d4;
	if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
		return add(b,
		           mul(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
	double den = 1 / (va + vb + vc);
	return add(a, add(mul(ab, vb * den), mul(ac, vc * den)));
}

static v3 brute_closest(const mesh *m, v3 p)
{
	v3 best = {0, 0, 0};
	double bd = 1e300;
	for (size_t t = 0; t < m->triangle_count; t++) {
		const double *a = m->xyz + 3 * m->tri[3 * t];
		const double *b = m->xyz + 3 * m->tri[3 * t + 1];
		const double *c = m->xyz + 3 * m->tri[3 * t + 2];
		v3 q = closest_on_triangle(p, (v3){a[0], a[1], a[2]},
		                           (v3){b[0], b[1], b[2]},
		                           (v3){c[0], c[1], c[2]});
		double d = dot(sub(q, p), sub(q, p));
		if (d < bd) {
			bd = d;
			best = q;
		}
	}
	return best;
}

static drape_bake *bake_files(const char **paths, size_t n, int resolution)
{
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = resolution;
	o.points = 500;
	drape_bake *b = NULL;
	drape_error e;
	if (drape_bake_meshes(paths, n, &o, NULL, &b, &e)) {
		printf("# bake failed: %s\n", e.message);
		return NULL;
	}
	return b;
}

TEST(stored_points_are_exact_closest_points)
{
	/* closed shapes only, so no open-edge rule applies */
	const char *paths[2] = {fixture("sphere", 12, ".obj"),
	                        fixture("box", 3, ".off")};
	drape_bake *b = bake_files(paths, 2, 48);
	CHECK(b != NULL);
	if (!b)
		return;
	mesh m;
	mesh_init(&m);
	drape_error e;
	CHECK(mesh_read_file(&m, paths[0], 0, NULL, &e) == DRAPE_OK);
	CHECK(mesh_read_file(&m, paths[1], 1, NULL, &e) == DRAPE_OK);
	const offset_grid *g = &b->grid;
	double worst = 0;
	size_t tested = 0;
	for (size_t k = 0; k < 3000; k++) {
		size_t brick = (size_t)(hash_mix64(k) % g->brick_count);
		unsigned off = (unsigned)(hash_mix64(k ^ 77) % 512);
		if (!grid_voxel_active(g->mask + 8 * brick, off))
			continue;
		const int32_t *o = g->origin + 3 * brick;
		v3 p = {((double)o[0] + (off >> 6)) * g->voxel_size,
		        ((double)o[1] + (off >> 3 & 7)) * g->voxel_size,
		        ((double)o[2] + (off & 7)) * g->voxel_size};
		/* "a" closest point: where several are equally close (voxels
		 * on a box's diagonal planes) any of them is right, so compare
		 * distances and check that the stored point is on a surface */
		v3 want = brute_closest(&m, p);
		float gf[3];
		grid_voxel_point(g, brick, off, gf);
		v3 got = {gf[0], gf[1], gf[2]};
		double d_want = sqrt(dot(sub(want, p), sub(want, p)));
		double d_got = sqrt(dot(sub(got, p), sub(got, p)));
		v3 on = brute_closest(&m, got);
		double off_surface = sqrt(dot(sub(on, got), sub(on, got)));
		double d = fabs(d_got - d_want) + off_surface;
		worst = worse(worst, d);
		tested++;
	}
	printf("# %zu voxels, worst |stored - brute force| = %.3g\n", tested,
	       worst);
	CHECK(tested > 300);
	/* the packed offsets: within 0.01 voxel each of distance and of
	 * the surface */
	CHECK(worst <= 0.02 * g->voxel_size);
	mesh_free(&m);
	drape_bake_free(b);
}

TEST(band_is_active_only_near_surfaces)
{
	const char *paths[1] = {fixture("sphere", 12, ".obj")};
	drape_bake *b = bake_files(paths, 1, 40);
	CHECK(b != NULL);
	if (!b)
		return;
	const offset_grid *g = &b->grid;
	double vs = g->voxel_size, band = b->band * vs;
	size_t far = 0, active = 0;
	for (size_t brick = 0; brick < g->brick_count; brick++)
		for (unsigned off = 0; off < 512; off++) {
			if (!grid_voxel_active(g->mask + 8 * brick, off))
				continue;
			const int32_t *o = g->origin + 3 * brick;
			double x = ((double)o[0] + (off >> 6)) * vs,
			       y = ((double)o[1] + (off >> 3 & 7)) * vs,
			       z = ((double)o[2] + (off & 7)) * vs;
			/* the tessellated sphere lies within [cos(pi/12), 1] */
			double r = sqrt(x * x + y * y + z * z);
			if (r > 1 + band + vs || r < 0.96 - band - vs)
				far++;
			active++;
		}
	CHECK(active > 1000);
	CHECK(far == 0);
	drape_bake_free(b);
}

TEST(open_edge_extends_the_plane)
{
	const char *paths[1] = {fixture("quad", 1, ".obj")};
	drape_bake *b = bake_files(paths, 1, 32);
	CHECK(b != NULL);
	if (!b)
		return;
	const offset_grid *g = &b->grid;
	size_t outside = 0;
	double worst = 0;
	for (size_t brick = 0; brick < g->brick_count; brick++)
		for (unsigned off = 0; off < 512; off++) {
			if (!grid_voxel_active(g->mask + 8 * brick, off))
				continue;
			const int32_t *o = g->origin + 3 * brick;
			double x = ((double)o[0] + (off >> 6)) * g->voxel_size,
			       y = ((double)o[1] + (off >> 3 & 7)) *
			           g->voxel_size;
			float v[3];
			grid_voxel_point(g, brick, off, v);
			/* every voxel maps to the plane z = 0 straight below
			 * it, also past the quad's open edges */
			double d = fabs(v[0] - x) + fabs(v[1] - y) + fabs(v[2]);
			worst = worse(worst, d);
			if (x < 0 || x > 1 || y < 0 || y > 1)
				outside++;
		}
	CHECK(outside > 100);
	/* a plane's offsets are affine: the brick's fit takes them nearly
	 * whole, and what is left rounds to well under a thousandth of a
	 * voxel */
	CHECK(worst <= 1e-3 * g->voxel_size);
	drape_bake_free(b);
}

TEST(closed_edge_keeps_the_edge_point)
{
	/* on a closed box, a voxel beyond an edge maps onto the edge */
	const char *paths[1] = {fixture("box", 2, ".obj")};
	drape_bake *b = bake_files(paths, 1, 32);
	CHECK(b != NULL);
	if (!b)
		return;
	float p[3] = {1.02f, 0.5f, 1.02f}, q[3];
	CHECK(grid_closest(&b->grid, p, q));
	CHECK_NEAR(q[0], 1.0, 1e-4);
	CHECK_NEAR(q[1], 0.5, 1e-4);
	CHECK_NEAR(q[2], 1.0, 1e-4);
	drape_bake_free(b);
}

TEST(trilinear_lookup_projects_onto_a_plane)
{
	const char *paths[1] = {fixture("plane", 4, ".ply")};
	drape_bake *b = bake_files(paths, 1, 64);
	CHECK(b != NULL);
	if (!b)
		return;
	for (int k = 0; k < 200; k++) {
		float p[3] = {(float)hash_unit(3 * (uint64_t)k),
		              (float)hash_unit(3 * (uint64_t)k + 1),
		              (float)(0.04 *
		                      (hash_unit(3 * (uint64_t)k + 2) - 0.5))},
		      q[3];
		CHECK(drape_bake_closest(b, p, q));
		CHECK_NEAR(q[0], p[0], 1e-6);
		CHECK_NEAR(q[1], p[1], 1e-6);
		CHECK_NEAR(q[2], 0.0, 1e-7);
	}
	float far[3] = {0.5f, 0.5f, 0.5f}, q[3];
	CHECK(!drape_bake_closest(b, far, q));
	drape_bake_free(b);
}

/* The surface of the packed-grid test: a ball of 30 voxels sunk into a
 * plane 20 voxels below its centre (a smooth sheet, a curve and a crease),
 * away from the origin as a scene's objects are. */
static const double packed_voxel = 0.01, packed_at[3] = {1.3, -2.1, 0.7};

static v3 packed_closest(v3 q)
{
	const double r = 30 * packed_voxel, floor_z = -20 * packed_voxel;
	v3 c = {packed_at[0], packed_at[1], packed_at[2]};
	v3 d = sub(q, c);
	double l = sqrt(dot(d, d));
	v3 on_ball = add(c, mul(d, r / l));
	v3 on_floor = {q.x, q.y, c.z + floor_z};
	double db = fabs(l - r), df = fabs(q.z - on_floor.z);
	return db < df ? on_ball : on_floor;
}

/* The lookup as it was with a float per component: the eight corners'
 * offsets, trilinear, inactive corners left out. */
static int float_lookup(const offset_grid *g, const float *value,
                        const float p[3], double out[3])
{
	double u[3] = {p[0] / g->voxel_size, p[1] / g->voxel_size,
	               p[2] / g->voxel_size};
	int32_t base[3];
	double f[3];
	for (int a = 0; a < 3; a++) {
		base[a] = (int32_t)floor(u[a]);
		f[a] = u[a] - floor(u[a]);
	}
	double acc[3] = {0, 0, 0}, wsum = 0;
	for (int c = 0; c < 8; c++) {
		int32_t ijk[3] = {base[0] + (c >> 2 & 1),
		                  base[1] + (c >> 1 & 1), base[2] + (c & 1)};
		long b = grid_find_brick(g, ijk[0], ijk[1], ijk[2]);
		unsigned v = (unsigned)((ijk[0] & 7) << 6 | (ijk[1] & 7) << 3 |
		                        (ijk[2] & 7));
		if (b < 0 || !grid_voxel_active(g->mask + 8 * (size_t)b, v))
			continue;
		double w = ((c >> 2 & 1) ? f[0] : 1 - f[0]) *
		           ((c >> 1 & 1) ? f[1] : 1 - f[1]) *
		           ((c & 1) ? f[2] : 1 - f[2]);
		const float *pt = value + 3 * (512 * (size_t)b + v);
		for (int a = 0; a < 3; a++)
			acc[a] += w * (pt[a] - ijk[a] * g->voxel_size);
		wsum += w;
	}
	if (!(wsum > 0))
		return 0;
	for (int a = 0; a < 3; a++)
		out[a] = p[a] + acc[a] / wsum;
	return 1;
}

/* The packed grid's test surface voxelised into bricks, staged (packed,
 * not yet joined); value, where given, receives every brick's closest
 * points as floats (3 * 512 a brick, malloc'ed). */
static int packed_test_grid(offset_grid *g, float **value)
{
	const double h = packed_voxel;
	int32_t lo[3], hi[3];
	for (int a = 0; a < 3; a++) {
		lo[a] = ((int32_t)floor(packed_at[a] / h) - 40) & ~7;
		hi[a] = (int32_t)floor(packed_at[a] / h) + 40;
	}
	size_t n = 0;
	for (int32_t i = lo[0]; i <= hi[0]; i += 8)
		for (int32_t j = lo[1]; j <= hi[1]; j += 8)
			for (int32_t k = lo[2]; k <= hi[2]; k += 8)
				n++;
	grid_init(g);
	drape_error err;
	float *all = calloc(3 * 512 * n, sizeof *all);
	if (!all || grid_alloc(g, n, 1, &err) != DRAPE_OK) {
		free(all);
		return 0;
	}
	g->voxel_size = h;
	size_t b = 0;
	for (int32_t i = lo[0]; i <= hi[0]; i += 8)
		for (int32_t j = lo[1]; j <= hi[1]; j += 8)
			for (int32_t k = lo[2]; k <= hi[2]; k += 8) {
				int32_t *o = g->origin + 3 * b;
				uint64_t *mask = g->mask + 8 * b;
				float *out = all + 3 * 512 * b;
				o[0] = i, o[1] = j, o[2] = k;
				for (unsigned v = 0; v < 512; v++) {
					v3 q = {(i + (int32_t)(v >> 6)) * h,
					        (j + (int32_t)(v >> 3 & 7)) * h,
					        (k + (int32_t)(v & 7)) * h};
					v3 c = packed_closest(q);
					if (sqrt(dot(sub(c, q), sub(c, q))) >
					    3 * h)
						continue;
					mask[v / 64] |= UINT64_C(1) << (v % 64);
					out[3 * v] = (float)c.x;
					out[3 * v + 1] = (float)c.y;
					out[3 * v + 2] = (float)c.z;
				}
				uint64_t any = 0;
				for (int w = 0; w < 8; w++)
					any |= mask[w];
				if (!any)
					continue; /* the next brick takes its
					             place */
				if (grid_stage_brick(g, b, out) != DRAPE_OK) {
					free(all);
					return 0;
				}
				b++;
			}
	g->brick_count = b;
	if (value)
		*value = all;
	else
		free(all);
	return 1;
}

TEST(packed_offsets_answer_as_floats_did)
{
	offset_grid g;
	drape_error err;
	float *value = NULL;
	CHECK(packed_test_grid(&g, &value));
	if (!value)
		return;
	const double h = packed_voxel;
	CHECK(grid_index(&g, &err) == DRAPE_OK);
	CHECK(g.active_count > 100000);
	/* a million points about the band: random voxels, random offsets */
	double worst = 0;
	size_t looked = 0, outside_differs = 0;
	for (uint64_t t = 0; looked < 1000000; t++) {
		size_t br = (size_t)(hash_mix64(t) % g.brick_count);
		unsigned v = (unsigned)(hash_mix64(t ^ 0x5bd1e995u) % 512);
		if (!grid_voxel_active(g.mask + 8 * br, v))
			continue;
		uint64_t r = hash_mix64(t * 3 + 1);
		float p[3];
		for (int a = 0; a < 3; a++) {
			int32_t c = g.origin[3 * br + a] +
			            (int32_t)(a == 0   ? v >> 6
			                      : a == 1 ? v >> 3 & 7
			                               : v & 7);
			double d = (double)(r >> (21 * a) & 0x1fffff) /
			               (double)0x200000 * 2 -
			           1;
			p[a] = (float)((c + d) * h);
		}
		double want[3];
		float got[3];
		int had = float_lookup(&g, value, p, want);
		int has = grid_closest(&g, p, got) != GRID_OUTSIDE;
		outside_differs += had != has;
		if (had && has) {
			double e[3] = {got[0] - want[0], got[1] - want[1],
			               got[2] - want[2]};
			worst = worse(
			    worst,
			    sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / h);
		}
		looked++;
	}
	printf("# %zu active voxels in %zu bricks, %.2f bytes each; "
	       "worst of 1e6 lookups %.5f voxel from the floats'\n",
	       g.active_count, g.brick_count,
	       (double)g.data_bytes / (double)g.active_count, worst);
	CHECK(outside_differs == 0);
	CHECK(worst <= 0.01);
	/* 3 bytes a voxel on the smooth sheets, 6 across the crease and
	 * where the ball curves most within a brick: 3.73 measured */
	CHECK(g.data_bytes <= 4 * g.active_count);
	free(value);
	grid_free(&g);
}

/* A copy of g's bricks (origins, masks) in the order order[], unpacked. */
static int band_copy(const offset_grid *g, const uint32_t *order,
                     offset_grid *out)
{
	drape_error err;
	grid_init(out);
	if (grid_alloc(out, g->brick_count, 0, &err) != DRAPE_OK)
		return 0;
	out->voxel_size = g->voxel_size;
	for (size_t i = 0; i < g->brick_count; i++) {
		const size_t b = order ? order[i] : i;
		memcpy(out->origin + 3 * i, g->origin + 3 * b, 12);
		memcpy(out->mask + 8 * i, g->mask + 8 * b, 64);
	}
	return 1;
}

TEST(packed_file_form_reads_back_exactly_and_refuses_damage)
{
	offset_grid g, r;
	drape_error err;
	CHECK(packed_test_grid(&g, NULL));
	CHECK(grid_index(&g, &err) == DRAPE_OK);
	/* bricks written in reverse, as a file whose tree orders them so */
	uint32_t *order = malloc(g.brick_count * sizeof *order);
	CHECK(order != NULL);
	if (!order)
		return;
	for (size_t i = 0; i < g.brick_count; i++)
		order[i] = (uint32_t)(g.brick_count - 1 - i);
	uint8_t *bytes = NULL;
	size_t size = 0;
	CHECK(grid_encode(&g, order, &bytes, &size, &err) == DRAPE_OK);
	CHECK(band_copy(&g, order, &r));
	CHECK(grid_decode(&r, bytes, size, &err) == DRAPE_OK);
	int same = r.data_bytes == g.data_bytes;
	for (size_t i = 0; same && i < g.brick_count; i++) {
		const grid_code *a = g.code + order[i], *b = r.code + i;
		const size_t n =
		    (size_t)b->rank[7] + grid_popcount64(r.mask[8 * i + 7]);
		const size_t w = (a->start & GRID_WIDE_START) ? 6 : 3;
		same =
		    memcmp(a->model, b->model, sizeof a->model) == 0 &&
		    a->unit == b->unit &&
		    (a->start & GRID_WIDE_START) ==
		        (b->start & GRID_WIDE_START) &&
		    memcmp(a->rank, b->rank, sizeof a->rank) == 0 &&
		    memcmp(g.data + (a->start & ~GRID_WIDE_START),
		           r.data + (b->start & ~GRID_WIDE_START), n * w) == 0;
	}
	CHECK(same);
	printf("# %zu active voxels stored in %zu bytes, %.2f a voxel "
	       "(%.2f in memory)\n",
	       g.active_count, size, (double)size / (double)g.active_count,
	       (double)g.data_bytes / (double)g.active_count);
	CHECK(size < g.data_bytes);
	grid_free(&r);
	/* cuts and flipped bytes: refused with a reason, or read as numbers
	 * a lookup can use; never a crash or a read out of bounds */
	uint8_t *copy = malloc(size);
	CHECK(copy != NULL);
	int cuts_refused = 0, flips_read = 0;
	for (int k = 0; copy && k < 300; k++) {
		memcpy(copy, bytes, size);
		size_t len = size;
		if (k < 40) {
			len = (size_t)(hash_unit((uint64_t)k + 99) * size);
		} else {
			size_t at =
			    k < 100 ? (size_t)k % 40
			            : (size_t)(hash_unit((uint64_t)k) * size);
			copy[at] ^= (uint8_t)(1u << (k % 8));
		}
		CHECK(band_copy(&g, order, &r));
		drape_status st = grid_decode(&r, copy, len, &err);
		if (k < 40)
			cuts_refused += st == DRAPE_E_INPUT;
		else if (st == DRAPE_OK) {
			flips_read++;
			CHECK(grid_index(&r, &err) == DRAPE_OK);
			float p[3] = {(float)packed_at[0], (float)packed_at[1],
			              (float)packed_at[2]},
			      q[3];
			if (grid_closest(&r, p, q))
				CHECK(isfinite(q[0]) && isfinite(q[1]) &&
				      isfinite(q[2]));
		} else {
			CHECK(st == DRAPE_E_INPUT);
		}
		grid_free(&r);
	}
	printf("# 40 cuts refused: %d; 260 flipped bits read: %d\n",
	       cuts_refused, flips_read);
	CHECK(cuts_refused == 40);
	/* the header names what it holds */
	CHECK(band_copy(&g, order, &r));
	r.brick_count--;
	CHECK(grid_decode(&r, bytes, size, &err) == DRAPE_E_INPUT);
	CHECK(strstr(err.message, "brick count") != NULL);
	r.brick_count++;
	memcpy(copy, bytes, size);
	copy[4] = 9;
	CHECK(grid_decode(&r, copy, size, &err) == DRAPE_E_INPUT);
	CHECK(strstr(err.message, "layout 9, this drape reads 1") != NULL);
	grid_free(&r);
	free(copy);
	free(bytes);
	free(order);
	grid_free(&g);
}

int main(void)
{
	RUN(stored_points_are_exact_closest_points);
	RUN(band_is_active_only_near_surfaces);
	RUN(open_edge_extends_the_plane);
	RUN(closed_edge_keeps_the_edge_point);
	RUN(trilinear_lookup_projects_onto_a_plane);
	RUN(packed_offsets_answer_as_floats_did);
	RUN(packed_file_form_reads_back_exactly_and_refuses_damage);
	fixture_cleanup();
	return harness_done();
}
