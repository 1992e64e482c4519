/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape bake: meshes -> offset grid + deformation point hierarchy. */
#include "bake_internal.h"

#include "../vdb/drape_vdb.h"
#include "atomic_file.h"
#include "error_internal.h"
#include "hash.h"
#include "memory_budget.h"
#include "mesh.h"
#include "sample.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DEFAULT_LEVELS 5
#define DEFAULT_R0_FRACTION 0.05

void drape_bake_options_init(drape_bake_options *opt)
{
	memset(opt, 0, sizeof *opt);
	opt->resolution = 256;
	opt->band = 3.0;
	opt->seed = 1;
}

drape_status bake_check_options(const drape_bake_options *o, drape_error *err)
{
	if (o->resolution < DRAPE_RESOLUTION_MIN ||
	    o->resolution > DRAPE_RESOLUTION_MAX)
		return err_fail(
		    err, DRAPE_E_INVALID, "resolution %d: must be in %d..%d",
		    o->resolution, DRAPE_RESOLUTION_MIN, DRAPE_RESOLUTION_MAX);
	if (!(o->band >= DRAPE_BAND_MIN && o->band <= DRAPE_BAND_MAX))
		return err_fail(err, DRAPE_E_INVALID,
		                "band %g: must be in %d..%d voxels", o->band,
		                DRAPE_BAND_MIN, DRAPE_BAND_MAX);
	if (!(o->r0 >= 0 && isfinite(o->r0)))
		return err_fail(err, DRAPE_E_INVALID, "r0 %g: must be positive",
		                o->r0);
	if (o->levels < 0 || o->levels > DRAPE_MAX_LEVELS)
		return err_fail(err, DRAPE_E_INVALID,
		                "levels %d: must be in 1..%d", o->levels,
		                DRAPE_MAX_LEVELS);
	if (o->points && o->r0 > 0 && o->levels > 0)
		return err_fail(err, DRAPE_E_INVALID,
		                "give at most two of r0, levels and points");
	return DRAPE_OK;
}

/* Chooses r0 and the level count from the options (see drape(1)). */
drape_status bake_choose_spacing(const drape_bake_options *o, double area,
                                 double diagonal, double *r0_out,
                                 int *levels_out, drape_error *err)
{
	double r0 = o->r0 > 0 ? o->r0 : DEFAULT_R0_FRACTION * diagonal;
	int levels = o->levels > 0 ? o->levels : DEFAULT_LEVELS;
	if (o->points) {
		double rM = sqrt(SAMPLE_DENSITY * area / (double)o->points);
		if (o->levels <= 0) {
			/* keep r0 near the wanted value, as rM * 2^k */
			double k = round(log2(r0 / rM));
			levels = (int)(k < 0 ? 0 : k) + 1;
			if (levels > DRAPE_MAX_LEVELS)
				levels = DRAPE_MAX_LEVELS;
		}
		r0 = rM * (double)(1u << (levels - 1));
	}
	if (!(r0 > 0) || !isfinite(r0))
		return err_fail(err, DRAPE_E_INPUT,
		                "cannot choose a point spacing for this scene");
	*r0_out = r0;
	*levels_out = levels;
	return DRAPE_OK;
}

static drape_status choose_spacing(struct drape_bake *b,
                                   const drape_bake_options *o, double area,
                                   double diagonal, drape_error *err)
{
	drape_status st =
	    bake_choose_spacing(o, area, diagonal, &b->r0, &b->levels, err);
	if (!st)
		b->rM = bake_level_radius(b, b->levels - 1);
	return st;
}

/* ---- triangles in, copied into the bake's mesh --------------------------- */

static drape_status copy_vertices(const drape_triangles *t, mesh *m,
                                  drape_error *err)
{
	size_t stride =
	    t->position_stride ? t->position_stride : 3 * sizeof(double);
	if (stride < 3 * sizeof(double))
		return err_fail(err, DRAPE_E_INVALID,
		                "a position stride of %zu bytes: at least %zu",
		                stride, 3 * sizeof(double));
	if (t->vertex_count >= UINT32_MAX)
		return err_fail(err, DRAPE_E_INPUT, "more than 2^32 vertices");
	m->xyz = malloc((t->vertex_count ? t->vertex_count : 1) * 3 *
	                sizeof(double));
	if (!m->xyz)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for %zu vertices",
		                t->vertex_count);
	m->vertex_capacity = m->vertex_count = t->vertex_count;
	const char *p = (const char *)t->positions;
	for (size_t i = 0; i < t->vertex_count; i++) {
		double *v = m->xyz + 3 * i;
		memcpy(v, p + i * stride, 3 * sizeof(double));
		if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
			return err_fail(err, DRAPE_E_INPUT,
			                "vertex %zu has a NaN or infinite "
			                "coordinate",
			                i + 1);
	}
	return DRAPE_OK;
}

/* The kept triangles, and each object's triangle and degenerate count. */
static drape_status copy_triangles(const drape_triangles *t, size_t objects,
                                   mesh *m, bake_mesh_info *info,
                                   drape_error *err)
{
	size_t n = t->triangle_count ? t->triangle_count : 1;
	m->tri = malloc(3 * n * sizeof(uint32_t));
	m->object = malloc(n * sizeof(uint32_t));
	if (!m->tri || !m->object)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for %zu triangles",
		                t->triangle_count);
	m->triangle_capacity = n;
	for (size_t i = 0; i < t->triangle_count; i++) {
		const uint32_t *v = t->indices + 3 * i;
		uint32_t o = t->objects ? t->objects[i] : 0;
		for (int k = 0; k < 3; k++)
			if (v[k] >= t->vertex_count)
				return err_fail(
				    err, DRAPE_E_INPUT,
				    "triangle %zu refers to vertex %u, "
				    "beyond the %zu vertices",
				    i + 1, v[k], t->vertex_count);
		if (o >= objects)
			return err_fail(
			    err, DRAPE_E_INPUT,
			    "triangle %zu belongs to object %u of %zu", i + 1,
			    o, objects);
		if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] ||
		    mesh_triangle_degenerate(m->xyz + 3 * v[0],
		                             m->xyz + 3 * v[1],
		                             m->xyz + 3 * v[2])) {
			info[o].degenerate++;
			m->degenerate++;
			continue;
		}
		memcpy(m->tri + 3 * m->triangle_count, v, 3 * sizeof *v);
		m->object[m->triangle_count++] = o;
		info[o].triangles++;
	}
	return DRAPE_OK;
}

/* FNV-1a 64 of an object's triangles, their vertices' positions in order. */
static uint64_t object_checksum(const mesh *m, uint32_t object)
{
	uint64_t h = HASH_FNV1A64_START;
	for (size_t i = 0; i < m->triangle_count; i++)
		if (m->object[i] == object)
			for (int k = 0; k < 3; k++)
				h = hash_fnv1a64_update(
				    h, m->xyz + 3 * m->tri[3 * i + k],
				    3 * sizeof(double));
	return h;
}

static drape_status name_objects(const drape_triangles *t, size_t objects,
                                 const mesh *m, bake_mesh_info *info,
                                 drape_error *err)
{
	for (size_t i = 0; i < objects; i++) {
		const drape_object_info *given = t->info ? &t->info[i] : NULL;
		char fallback[32];
		snprintf(fallback, sizeof fallback, "object %zu", i);
		info[i].name =
		    strdup(given && given->name ? given->name : fallback);
		if (!info[i].name)
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		info[i].checksum = given && given->checksum
		                       ? given->checksum
		                       : object_checksum(m, (uint32_t)i);
		if (given)
			info[i].degenerate += given->degenerate;
	}
	return DRAPE_OK;
}

/* ---- the bake proper ----------------------------------------------------- */

/* Bounds over the vertices of kept triangles, the voxel and the spacing. */
static drape_status measure(struct drape_bake *b, const mesh *m,
                            const drape_bake_options *opt, double *voxel,
                            double *area, drape_error *err)
{
	for (int a = 0; a < 3; a++) {
		b->bounds_min[a] = INFINITY;
		b->bounds_max[a] = -INFINITY;
	}
	for (size_t t = 0; t < 3 * m->triangle_count; t++)
		for (int a = 0; a < 3; a++) {
			double v = m->xyz[3 * m->tri[t] + a];
			if (v < b->bounds_min[a])
				b->bounds_min[a] = v;
			if (v > b->bounds_max[a])
				b->bounds_max[a] = v;
		}
	double longest = 0, diag2 = 0;
	for (int a = 0; a < 3; a++) {
		double e = b->bounds_max[a] - b->bounds_min[a];
		longest = e > longest ? e : longest;
		diag2 += e * e;
	}
	if (!(longest > 0) || !isfinite(longest))
		return err_fail(err, DRAPE_E_INPUT,
		                "the scene has no extent (all vertices in one "
		                "point)");
	*voxel = longest / opt->resolution;
	*area = sample_surface_area(m);
	return choose_spacing(b, opt, *area, sqrt(diag2), err);
}

/* A resolution whose grid would not fit in memory is refused before any
 * work, with the estimate: the band holds about area / h^2 * (2 band + 1)
 * voxels. */
static drape_status check_grid_memory(double area, double voxel, double band,
                                      drape_error *err)
{
	double voxels = memory_band_voxels(area, voxel, band);
	char what[96];
	snprintf(what, sizeof what,
	         "this resolution's grid (%.3g voxels in the band)", voxels);
	return memory_budget_check(voxels * BUDGET_BYTES_PER_BAND_VOXEL, what,
	                           "lower --resolution or --band", err);
}

static drape_status cancelled(const drape_progress *progress, const char *phase,
                              drape_error *err)
{
	if (progress_report(progress, phase, 0, 1))
		return err_fail(err, DRAPE_E_CANCELLED, "cancelled");
	return DRAPE_OK;
}

/* The surfaces of m into b: the closest-point grid and the points.  The
 * steps a surface source must serve: its extent and area (measure), its
 * open edges, a closest-point grid, and samples on it. */
static drape_status bake_surfaces(struct drape_bake *b, mesh *m,
                                  const drape_bake_options *opt,
                                  const drape_progress *progress,
                                  drape_error *err)
{
	double voxel = 0;
	double area = 0;
	drape_status st = measure(b, m, opt, &voxel, &area, err);
	if (!st)
		st = check_grid_memory(area, voxel, opt->band, err);
	if (!st)
		st = cancelled(progress, "topology", err);
	if (!st)
		st = mesh_find_open_edges(m, err);
	if (!st)
		st = cancelled(progress, "grid", err);
	if (!st)
		st = dvdb_build_closest_grid(m, voxel, opt->band, opt->threads,
		                             &b->grid, err);
	if (st)
		return st;
	progress_report(progress, "grid", 1, 1);
	return sample_hierarchy(m, b, opt->threads, progress, err);
}

drape_status drape_bake_triangles(const drape_triangles *tri,
                                  const drape_bake_options *opt,
                                  const drape_progress *progress,
                                  drape_bake **out, drape_error *err)
{
	drape_error_clear(err);
	if (!tri || !out || (tri->triangle_count && !tri->indices) ||
	    (tri->vertex_count && !tri->positions))
		return err_fail(err, DRAPE_E_INVALID, "no triangles to bake");
	*out = NULL;
	drape_bake_options defaults;
	if (!opt) {
		drape_bake_options_init(&defaults);
		opt = &defaults;
	}
	drape_status st = bake_check_options(opt, err);
	if (st)
		return st;
	size_t objects = tri->object_count ? tri->object_count : 1;
	struct drape_bake *b = calloc(1, sizeof *b);
	if (!b || !(b->meshes = calloc(objects, sizeof *b->meshes))) {
		free(b);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	b->mesh_count = objects;
	b->resolution = opt->resolution;
	b->band = opt->band;
	b->seed = opt->seed;
	mesh m;
	mesh_init(&m);
	st = copy_vertices(tri, &m, err);
	if (!st)
		st = copy_triangles(tri, objects, &m, b->meshes, err);
	if (!st)
		st = name_objects(tri, objects, &m, b->meshes, err);
	if (!st && m.triangle_count == 0)
		st = err_fail(err, DRAPE_E_INPUT,
		              "no triangles (%zu given, all degenerate)",
		              tri->triangle_count);
	if (!st)
		st = bake_surfaces(b, &m, opt, progress, err);
	mesh_free(&m);
	if (st) {
		drape_bake_free(b);
		return st;
	}
	bake_set_identity(b);
	*out = b;
	return DRAPE_OK;
}

drape_status drape_bake_meshes(const char *const *paths, size_t count,
                               const drape_bake_options *opt,
                               const drape_progress *progress, drape_bake **out,
                               drape_error *err)
{
	drape_error_clear(err);
	if (!paths || count == 0 || !out)
		return err_fail(err, DRAPE_E_INVALID, "no meshes to bake");
	*out = NULL;
	drape_status st = opt ? bake_check_options(opt, err) : DRAPE_OK;
	if (st)
		return st;
	drape_mesh *mesh = NULL;
	st = drape_mesh_read(paths, count, progress, &mesh, err);
	if (st)
		return st;
	drape_triangles tri;
	drape_mesh_triangles(mesh, &tri);
	st = drape_bake_triangles(&tri, opt, progress, out, err);
	drape_mesh_free(mesh);
	return st;
}

static drape_status write_bake(const drape_bake *b, const char *path,
                               int float_grid, drape_error *err)
{
	drape_error_clear(err);
	if (!b || !path)
		return err_fail(err, DRAPE_E_INVALID, "no bake or path");
	void *bytes = NULL;
	size_t size = 0;
	drape_status st = dvdb_encode_bake(b, float_grid, &bytes, &size, err);
	if (!st)
		st = file_write_atomic(path, bytes, size, err);
	free(bytes);
	return st;
}

drape_status drape_bake_write(const drape_bake *b, const char *path,
                              drape_error *err)
{
	return write_bake(b, path, 0, err);
}

drape_status drape_bake_export(const drape_bake *b, const char *path,
                               drape_error *err)
{
	return write_bake(b, path, 1, err);
}

drape_status drape_bake_read(const char *path, drape_bake **out,
                             drape_error *err)
{
	drape_error_clear(err);
	if (!path || !out)
		return err_fail(err, DRAPE_E_INVALID, "no path");
	*out = NULL;
	struct drape_bake *b = calloc(1, sizeof *b);
	if (!b)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	file_view file;
	drape_status st = file_map(path, &file, err);
	if (!st) {
		st = dvdb_decode_bake(file.bytes, file.size, path, b, err);
		file_unmap(&file);
	}
	if (st) {
		drape_bake_free(b);
		return st;
	}
	bake_set_identity(b);
	*out = b;
	return DRAPE_OK;
}

void drape_bake_summarize(const drape_bake *b, drape_bake_summary *s)
{
	memset(s, 0, sizeof *s);
	s->resolution = b->resolution;
	s->voxel_size = b->grid.voxel_size;
	s->band = b->band;
	s->r0 = b->r0;
	s->rM = b->rM;
	s->levels = b->levels;
	s->seed = b->seed;
	memcpy(s->bounds_min, b->bounds_min, sizeof s->bounds_min);
	memcpy(s->bounds_max, b->bounds_max, sizeof s->bounds_max);
	s->points = b->point_count;
	for (int j = 0; j < b->levels && j < 16; j++) {
		s->level_points[j] = b->level_end[j];
		s->level_radius[j] = bake_level_radius(b, j);
	}
	s->bricks = b->grid.brick_count;
	s->active_voxels = grid_active_voxels(&b->grid);
	s->memory_bytes =
	    b->grid.brick_count * (3 * sizeof(int32_t) + 8 * sizeof(uint64_t) +
	                           sizeof(grid_code)) +
	    b->grid.data_bytes + b->grid.table_size * sizeof(grid_slot) +
	    b->point_count * (6 * sizeof(float) + sizeof(int32_t));
	s->mesh_count = b->mesh_count;
	s->identity = b->identity;
}

drape_status drape_bake_object_info(const drape_bake *b, size_t i,
                                    const char **name, uint64_t *checksum,
                                    uint64_t *triangles, uint64_t *degenerate,
                                    drape_error *err)
{
	if (!b || i >= b->mesh_count)
		return err_fail(err, DRAPE_E_INVALID, "no object %zu", i);
	if (name)
		*name = b->meshes[i].name;
	if (checksum)
		*checksum = b->meshes[i].checksum;
	if (triangles)
		*triangles = b->meshes[i].triangles;
	if (degenerate)
		*degenerate = b->meshes[i].degenerate;
	return DRAPE_OK;
}

uint64_t drape_bake_object_samples(const drape_bake *b, size_t i)
{
	return b && i < b->mesh_count ? b->meshes[i].samples : 0;
}

drape_status drape_bake_min_distance(const drape_bake *b, int level,
                                     double *out, drape_error *err)
{
	if (!b || level < 0 || level >= b->levels)
		return err_fail(err, DRAPE_E_INVALID, "no level %d", level);
	double d = sample_min_distance(b, level, err);
	if (isnan(d))
		return err ? err->code : DRAPE_E_NOMEM;
	*out = d;
	return DRAPE_OK;
}

int drape_bake_closest(const drape_bake *b, const float p[3], float out[3])
{
	return grid_closest(&b->grid, p, out);
}

int drape_grid_voxel_closest(const drape_grid_view *g, size_t b, unsigned v,
                             double out[3])
{
	if (!g || b >= g->brick_count || v >= GRID_BRICK_VOXELS ||
	    !grid_voxel_active(g->mask + 8 * b, v))
		return 0;
	float d[3];
	grid_brick_offset(g->mask + 8 * b, g->code + b, g->data, v, d);
	const int32_t *o = g->origin + 3 * b;
	const int32_t c[3] = {o[0] + (int32_t)(v >> 6),
	                      o[1] + (int32_t)(v >> 3 & 7),
	                      o[2] + (int32_t)(v & 7)};
	for (int a = 0; a < 3; a++)
		out[a] = ((double)c[a] + (double)d[a]) * g->voxel_size;
	return 1;
}

void drape_bake_grid(const drape_bake *b, drape_grid_view *out)
{
	out->voxel_size = b->grid.voxel_size;
	out->brick_count = b->grid.brick_count;
	out->origin = b->grid.origin;
	out->mask = b->grid.mask;
	out->code = b->grid.code;
	out->data = b->grid.data;
	out->data_bytes = b->grid.data_bytes;
}
