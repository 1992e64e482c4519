/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape_bake_tessellate: a drawable mesh of a bake's surfaces. */
#include "bake_internal.h"

#include "error_internal.h"
#include "knn.h"
#include "mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The six tetrahedra of a cube around its diagonal 0-7 (corner bits x, y,
 * z as 4, 2, 1): every face of the cube is split the same way from both
 * sides, so the triangles of neighbouring cubes meet. */
static const int kTets[6][4] = {{0, 4, 6, 7}, {0, 6, 2, 7}, {0, 2, 3, 7},
                                {0, 3, 1, 7}, {0, 1, 5, 7}, {0, 5, 4, 7}};

typedef struct tess {
	const struct drape_bake *b;
	knn_index points;
	float *sd; /* signed distance per voxel of each brick; NAN: none */
	mesh *m;
	drape_error *err;
	drape_status st;
} tess;

/* The nearest deformation point to p. */
static uint32_t nearest_point(const tess *t, const double p[3])
{
	uint32_t id = 0;
	double d2;
	if (!knn_query(&t->points, p, 1, UINT32_MAX, -1, &id, &d2))
		return UINT32_MAX;
	return id;
}

static float signed_distance(const tess *t, const float q[3], const float c[3])
{
	double p[3] = {c[0], c[1], c[2]};
	uint32_t id = nearest_point(t, p);
	double d[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
	double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
	if (id == UINT32_MAX)
		return (float)len;
	double side =
	    d[0] * t->b->nx[id] + d[1] * t->b->ny[id] + d[2] * t->b->nz[id];
	return (float)(side < 0 ? -len : len);
}

/* The signed distance at voxel (i, j, k), NAN where it is not active. */
static float sd_at(const tess *t, int32_t i, int32_t j, int32_t k)
{
	const offset_grid *g = &t->b->grid;
	long b = grid_find_brick(g, i, j, k);
	if (b < 0)
		return NAN;
	unsigned o = (unsigned)((i & 7) * 64 + (j & 7) * 8 + (k & 7));
	return t->sd[(size_t)b * GRID_BRICK_VOXELS + o];
}

static void add_triangle(tess *t, double p[3][3], const double toward[3])
{
	if (t->st)
		return;
	/* on the surface, and facing the positive side */
	double v = t->b->grid.voxel_size;
	for (int c = 0; c < 3; c++) {
		float q[3] = {(float)p[c][0], (float)p[c][1], (float)p[c][2]},
		      s[3];
		if (grid_project(&t->b->grid, q, s))
			for (int a = 0; a < 3; a++)
				if (fabsf(s[a] - q[a]) < (float)v)
					p[c][a] = s[a];
	}
	double u[3], w[3], n[3];
	for (int a = 0; a < 3; a++) {
		u[a] = p[1][a] - p[0][a];
		w[a] = p[2][a] - p[0][a];
	}
	n[0] = u[1] * w[2] - u[2] * w[1];
	n[1] = u[2] * w[0] - u[0] * w[2];
	n[2] = u[0] * w[1] - u[1] * w[0];
	if (n[0] * toward[0] + n[1] * toward[1] + n[2] * toward[2] < 0) {
		for (int a = 0; a < 3; a++) {
			double x = p[1][a];
			p[1][a] = p[2][a];
			p[2][a] = x;
		}
	}
	if (mesh_triangle_degenerate(p[0], p[1], p[2]))
		return;
	mesh *m = t->m;
	if (m->vertex_count + 3 > m->vertex_capacity) {
		size_t cap = m->vertex_capacity ? 2 * m->vertex_capacity : 4096;
		double *x = realloc(m->xyz, 3 * cap * sizeof *x);
		if (!x) {
			t->st =
			    err_fail(t->err, DRAPE_E_NOMEM, "out of memory");
			return;
		}
		m->xyz = x;
		m->vertex_capacity = cap;
	}
	if (m->triangle_count + 1 > m->triangle_capacity) {
		size_t cap =
		    m->triangle_capacity ? 2 * m->triangle_capacity : 4096;
		uint32_t *tr = realloc(m->tri, 3 * cap * sizeof *tr);
		if (tr)
			m->tri = tr;
		uint32_t *ob = realloc(m->object, cap * sizeof *ob);
		if (ob)
			m->object = ob;
		if (!tr || !ob) {
			t->st =
			    err_fail(t->err, DRAPE_E_NOMEM, "out of memory");
			return;
		}
		m->triangle_capacity = cap;
	}
	double mid[3];
	for (int a = 0; a < 3; a++)
		mid[a] = (p[0][a] + p[1][a] + p[2][a]) / 3;
	uint32_t id = nearest_point(t, mid);
	for (int c = 0; c < 3; c++) {
		memcpy(m->xyz + 3 * (m->vertex_count + (size_t)c), p[c],
		       3 * sizeof(double));
		m->tri[3 * m->triangle_count + (size_t)c] =
		    (uint32_t)(m->vertex_count + (size_t)c);
	}
	m->object[m->triangle_count++] =
	    id == UINT32_MAX ? 0 : (uint32_t)t->b->object[id];
	m->vertex_count += 3;
}

/* The zero of the signed distance on edge (a, b). */
static void crossing(const double pa[3], float da, const double pb[3], float db,
                     double out[3])
{
	double f = (double)da / ((double)da - (double)db);
	for (int k = 0; k < 3; k++)
		out[k] = pa[k] + f * (pb[k] - pa[k]);
}

static void march_tet(tess *t, double p[4][3], const float d[4])
{
	int in[4], out[4], ni = 0, no = 0;
	for (int k = 0; k < 4; k++) {
		if (d[k] < 0)
			in[ni++] = k;
		else
			out[no++] = k;
	}
	if (ni == 0 || no == 0)
		return;
	double tri[3][3], toward[3] = {0, 0, 0};
	/* toward the positive side: from the negative corners to the others */
	for (int k = 0; k < 3; k++) {
		for (int a = 0; a < ni; a++)
			toward[k] -= p[in[a]][k] / ni;
		for (int a = 0; a < no; a++)
			toward[k] += p[out[a]][k] / no;
	}
	if (ni == 1 || no == 1) {
		int lone = ni == 1 ? in[0] : out[0];
		const int *rest = ni == 1 ? out : in;
		for (int c = 0; c < 3; c++)
			crossing(p[lone], d[lone], p[rest[c]], d[rest[c]],
			         tri[c]);
		add_triangle(t, tri, toward);
		return;
	}
	/* two and two: a quad, two triangles */
	double q[4][3];
	crossing(p[in[0]], d[in[0]], p[out[0]], d[out[0]], q[0]);
	crossing(p[in[0]], d[in[0]], p[out[1]], d[out[1]], q[1]);
	crossing(p[in[1]], d[in[1]], p[out[1]], d[out[1]], q[2]);
	crossing(p[in[1]], d[in[1]], p[out[0]], d[out[0]], q[3]);
	memcpy(tri[0], q[0], sizeof q[0]);
	memcpy(tri[1], q[1], sizeof q[1]);
	memcpy(tri[2], q[2], sizeof q[2]);
	add_triangle(t, tri, toward);
	memcpy(tri[0], q[0], sizeof q[0]);
	memcpy(tri[1], q[2], sizeof q[2]);
	memcpy(tri[2], q[3], sizeof q[3]);
	add_triangle(t, tri, toward);
}

static void march_cube(tess *t, int32_t i, int32_t j, int32_t k)
{
	const double v = t->b->grid.voxel_size;
	double p[8][3];
	float d[8];
	for (int c = 0; c < 8; c++) {
		int32_t ci = i + (c >> 2 & 1), cj = j + (c >> 1 & 1),
		        ck = k + (c & 1);
		d[c] = sd_at(t, ci, cj, ck);
		if (isnan(d[c]))
			return;
		p[c][0] = ci * v;
		p[c][1] = cj * v;
		p[c][2] = ck * v;
	}
	for (int n = 0; n < 6; n++) {
		double tp[4][3];
		float td[4];
		for (int c = 0; c < 4; c++) {
			memcpy(tp[c], p[kTets[n][c]], sizeof tp[c]);
			td[c] = d[kTets[n][c]];
		}
		march_tet(t, tp, td);
	}
}

drape_status drape_bake_tessellate(const drape_bake *bake, drape_mesh **out,
                                   drape_error *err)
{
	drape_error_clear(err);
	if (!bake || !out)
		return err_fail(err, DRAPE_E_INVALID, "no bake to tessellate");
	*out = NULL;
	const struct drape_bake *b = bake;
	const offset_grid *g = &b->grid;
	tess t;
	memset(&t, 0, sizeof t);
	t.b = b;
	t.err = err;
	struct drape_mesh *dm = calloc(1, sizeof *dm);
	t.sd = malloc((g->brick_count + 1) * GRID_BRICK_VOXELS * sizeof *t.sd);
	if (!dm || !t.sd) {
		free(dm);
		free(t.sd);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	mesh_init(&dm->m);
	t.m = &dm->m;
	t.st = knn_build(&t.points, b->px, b->py, b->pz, NULL, b->point_count,
	                 bake_level_radius(b, b->levels - 1), err);
	for (size_t br = 0; !t.st && br < g->brick_count; br++)
		for (unsigned o = 0; o < GRID_BRICK_VOXELS; o++) {
			size_t at = br * GRID_BRICK_VOXELS + o;
			if (!grid_voxel_active(g->mask + 8 * br, o)) {
				t.sd[at] = NAN;
				continue;
			}
			const int32_t *org = g->origin + 3 * br;
			float q[3] = {(float)((org[0] + (int32_t)(o >> 6)) *
			                      g->voxel_size),
			              (float)((org[1] + (int32_t)(o >> 3 & 7)) *
			                      g->voxel_size),
			              (float)((org[2] + (int32_t)(o & 7)) *
			                      g->voxel_size)};
			float c[3];
			grid_voxel_point(g, br, o, c);
			t.sd[at] = signed_distance(&t, q, c);
		}
	for (size_t br = 0; !t.st && br < g->brick_count; br++)
		for (unsigned o = 0; o < GRID_BRICK_VOXELS && !t.st; o++)
			if (grid_voxel_active(g->mask + 8 * br, o)) {
				const int32_t *org = g->origin + 3 * br;
				march_cube(&t, org[0] + (int32_t)(o >> 6),
				           org[1] + (int32_t)(o >> 3 & 7),
				           org[2] + (int32_t)(o & 7));
			}
	knn_free(&t.points);
	free(t.sd);
	if (!t.st) {
		dm->info = calloc(b->mesh_count + 1, sizeof *dm->info);
		if (!dm->info)
			t.st = err_fail(err, DRAPE_E_NOMEM, "out of memory");
		else
			dm->count = b->mesh_count;
		for (size_t i = 0; !t.st && i < b->mesh_count; i++) {
			dm->info[i].name = strdup(b->meshes[i].name);
			dm->info[i].checksum = b->meshes[i].checksum;
			if (!dm->info[i].name)
				t.st = err_fail(err, DRAPE_E_NOMEM,
				                "out of memory");
		}
	}
	if (t.st) {
		drape_mesh_free(dm);
		return t.st;
	}
	*out = dm;
	return DRAPE_OK;
}
