/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape bake: meshes -> offset grid + deformation point hierarchy. */
#include "bake_internal.h"

#include "../vdb/drape_vdb.h"
#include "atomic_file.h"
#include "error_internal.h"
#include "mesh.h"
#include "sample.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_LEVELS 5
#define DEFAULT_R0_FRACTION 0.05

void drape_bake_options_init(drape_bake_options *opt)
{
	memset(opt, 0, sizeof *opt);
	opt->resolution = 256;
	opt->band = 3.0;
	opt->seed = 1;
}

drape_status bake_alloc_points(struct drape_bake *b, size_t n,
                               drape_error *err)
{
	size_t m = n ? n : 1;
	b->px = malloc(m * sizeof(float));
	b->py = malloc(m * sizeof(float));
	b->pz = malloc(m * sizeof(float));
	b->nx = malloc(m * sizeof(float));
	b->ny = malloc(m * sizeof(float));
	b->nz = malloc(m * sizeof(float));
	b->object = malloc(m * sizeof(int32_t));
	if (!b->px || !b->py || !b->pz || !b->nx || !b->ny || !b->nz ||
	    !b->object)
		return drape_fail(err, DRAPE_E_NOMEM,
		                  "out of memory for %zu points", n);
	b->point_count = n;
	return DRAPE_OK;
}

double bake_level_radius(const struct drape_bake *b, int level)
{
	return b->r0 / (double)(1u << level);
}

void drape_bake_free(drape_bake *b)
{
	if (!b)
		return;
	for (size_t i = 0; i < b->mesh_count; i++)
		free(b->meshes[i].name);
	free(b->meshes);
	free(b->px);
	free(b->py);
	free(b->pz);
	free(b->nx);
	free(b->ny);
	free(b->nz);
	free(b->object);
	grid_free(&b->grid);
	free(b);
}

static drape_status check_options(const drape_bake_options *o,
                                  drape_error *err)
{
	if (o->resolution < 8 || o->resolution > 16384)
		return drape_fail(err, DRAPE_E_INVALID,
		                  "resolution %d: must be in 8..16384",
		                  o->resolution);
	if (!(o->band >= 1 && o->band <= 64))
		return drape_fail(err, DRAPE_E_INVALID,
		                  "band %g: must be in 1..64 voxels", o->band);
	if (!(o->r0 >= 0 && isfinite(o->r0)))
		return drape_fail(err, DRAPE_E_INVALID,
		                  "r0 %g: must be positive", o->r0);
	if (o->levels < 0 || o->levels > DRAPE_MAX_LEVELS)
		return drape_fail(err, DRAPE_E_INVALID,
		                  "levels %d: must be in 1..%d", o->levels,
		                  DRAPE_MAX_LEVELS);
	if (o->points && o->r0 > 0 && o->levels > 0)
		return drape_fail(err, DRAPE_E_INVALID,
		                  "give at most two of r0, levels and points");
	return DRAPE_OK;
}

/* Chooses r0, rM and the level count from the options (see drape(1)). */
static drape_status choose_spacing(struct drape_bake *b,
                                   const drape_bake_options *o, double area,
                                   double diagonal, drape_error *err)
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
		return drape_fail(err, DRAPE_E_INPUT,
		                  "cannot choose a point spacing for this scene");
	b->r0 = r0;
	b->levels = levels;
	b->rM = bake_level_radius(b, levels - 1);
	return DRAPE_OK;
}

drape_status drape_bake_meshes(const char *const *paths, size_t count,
                               const drape_bake_options *opt,
                               const drape_progress *progress,
                               drape_bake **out, drape_error *err)
{
	drape_error_clear(err);
	if (!paths || count == 0 || !out)
		return drape_fail(err, DRAPE_E_INVALID, "no meshes to bake");
	*out = NULL;
	drape_bake_options defaults;
	if (!opt) {
		drape_bake_options_init(&defaults);
		opt = &defaults;
	}
	drape_status st = check_options(opt, err);
	if (st)
		return st;

	struct drape_bake *b = calloc(1, sizeof *b);
	mesh m;
	mesh_init(&m);
	if (!b || !(b->meshes = calloc(count, sizeof *b->meshes))) {
		free(b);
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	b->resolution = opt->resolution;
	b->band = opt->band;
	b->seed = opt->seed;

	for (size_t i = 0; i < count && !st; i++) {
		if (drape_report(progress, "read", i, count)) {
			st = drape_fail(err, DRAPE_E_CANCELLED, "cancelled");
			break;
		}
		mesh_file_stats fs;
		st = mesh_read_file(&m, paths[i], (uint32_t)i, &fs, err);
		if (st)
			break;
		b->meshes[i].name = strdup(paths[i]);
		if (!b->meshes[i].name) {
			st = drape_fail(err, DRAPE_E_NOMEM, "out of memory");
			break;
		}
		b->mesh_count = i + 1;
		b->meshes[i].checksum = fs.checksum;
		b->meshes[i].triangles = fs.triangles;
		b->meshes[i].degenerate = fs.degenerate;
	}
	if (st)
		goto fail;
	drape_report(progress, "read", count, count);

	/* bounds over the vertices of kept triangles */
	for (int a = 0; a < 3; a++) {
		b->bounds_min[a] = INFINITY;
		b->bounds_max[a] = -INFINITY;
	}
	for (size_t t = 0; t < 3 * m.triangle_count; t++)
		for (int a = 0; a < 3; a++) {
			double v = m.xyz[3 * m.tri[t] + a];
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
	if (!(longest > 0) || !isfinite(longest)) {
		st = drape_fail(err, DRAPE_E_INPUT,
		                "the scene has no extent (all vertices in one "
		                "point)");
		goto fail;
	}
	double voxel = longest / opt->resolution;

	st = choose_spacing(b, opt, sample_surface_area(&m), sqrt(diag2), err);
	if (st)
		goto fail;

	if (drape_report(progress, "topology", 0, 1)) {
		st = drape_fail(err, DRAPE_E_CANCELLED, "cancelled");
		goto fail;
	}
	st = mesh_find_open_edges(&m, err);
	if (st)
		goto fail;

	if (drape_report(progress, "grid", 0, 1)) {
		st = drape_fail(err, DRAPE_E_CANCELLED, "cancelled");
		goto fail;
	}
	st = dvdb_build_closest_grid(&m, voxel, opt->band, opt->threads,
	                             &b->grid, err);
	if (st)
		goto fail;
	drape_report(progress, "grid", 1, 1);

	st = sample_hierarchy(&m, b, opt->threads, progress, err);
	if (st)
		goto fail;
	mesh_free(&m);
	*out = b;
	return DRAPE_OK;
fail:
	mesh_free(&m);
	drape_bake_free(b);
	return st;
}

drape_status drape_bake_write(const drape_bake *b, const char *path,
                              drape_error *err)
{
	drape_error_clear(err);
	if (!b || !path)
		return drape_fail(err, DRAPE_E_INVALID, "no bake or path");
	void *bytes = NULL;
	size_t size = 0;
	drape_status st = dvdb_encode_bake(b, &bytes, &size, err);
	if (!st)
		st = drape_write_file_atomic(path, bytes, size, err);
	free(bytes);
	return st;
}

drape_status drape_bake_read(const char *path, drape_bake **out,
                             drape_error *err)
{
	drape_error_clear(err);
	if (!path || !out)
		return drape_fail(err, DRAPE_E_INVALID, "no path");
	*out = NULL;
	struct drape_bake *b = calloc(1, sizeof *b);
	if (!b)
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory");
	drape_status st = dvdb_decode_bake(path, b, err);
	if (st) {
		drape_bake_free(b);
		return st;
	}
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
	                           3 * GRID_BRICK_VOXELS * sizeof(float)) +
	    b->grid.table_size * sizeof(uint32_t) +
	    b->point_count * (6 * sizeof(float) + sizeof(int32_t));
	s->mesh_count = b->mesh_count;
}

drape_status drape_bake_mesh(const drape_bake *b, size_t i, const char **name,
                             uint64_t *checksum, uint64_t *triangles,
                             uint64_t *degenerate, drape_error *err)
{
	if (!b || i >= b->mesh_count)
		return drape_fail(err, DRAPE_E_INVALID, "no mesh %zu", i);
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

drape_status drape_bake_min_distance(const drape_bake *b, int level,
                                     double *out, drape_error *err)
{
	if (!b || level < 0 || level >= b->levels)
		return drape_fail(err, DRAPE_E_INVALID, "no level %d", level);
	double d = sample_min_distance(b, level, err);
	if (isnan(d))
		return err ? err->code : DRAPE_E_NOMEM;
	*out = d;
	return DRAPE_OK;
}

void drape_bake_get_points(const drape_bake *b, drape_bake_points *out)
{
	out->count = b->point_count;
	out->x = b->px;
	out->y = b->py;
	out->z = b->pz;
	out->nx = b->nx;
	out->ny = b->ny;
	out->nz = b->nz;
	out->object = b->object;
}

int drape_bake_closest(const drape_bake *b, const float p[3], float out[3])
{
	return grid_closest(&b->grid, p, out);
}
