/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape_bake_scan: a scene's sampled surfaces -> offset grid + points. */
#include "bake_internal.h"

#include "error_internal.h"
#include "hash.h"
#include "scan.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Each object's name, its samples' checksum and count. */
static drape_status name_objects(const struct drape_scan *sc,
                                 struct drape_bake *b, drape_error *err)
{
	uint64_t *sum = malloc((sc->object_count + 1) * sizeof *sum);
	if (!sum)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	for (size_t i = 0; i < sc->object_count; i++)
		sum[i] = HASH_FNV1A64_START;
	for (size_t k = 0; k < sc->grid.count; k++) {
		const double p[3] = {sc->grid.x[k], sc->grid.y[k],
		                     sc->grid.z[k]};
		sum[sc->grid.object[k]] =
		    hash_fnv1a64_update(sum[sc->grid.object[k]], p, sizeof p);
	}
	for (size_t i = 0; i < sc->object_count; i++) {
		const char *given = sc->surfaces->objects[i].name;
		char fallback[32];
		snprintf(fallback, sizeof fallback, "object %zu", i);
		b->meshes[i].name = strdup(given ? given : fallback);
		b->meshes[i].checksum = sum[i];
		b->meshes[i].samples = sc->object_samples[i];
		if (!b->meshes[i].name) {
			free(sum);
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		}
	}
	free(sum);
	return DRAPE_OK;
}

static void sample_bounds(const struct drape_scan *sc, double lo[3],
                          double hi[3])
{
	for (int a = 0; a < 3; a++) {
		lo[a] = INFINITY;
		hi[a] = -INFINITY;
	}
	for (size_t k = 0; k < sc->grid.count; k++) {
		const double p[3] = {sc->grid.x[k], sc->grid.y[k],
		                     sc->grid.z[k]};
		for (int a = 0; a < 3; a++) {
			lo[a] = fmin(lo[a], p[a]);
			hi[a] = fmax(hi[a], p[a]);
		}
	}
}

drape_status drape_bake_scan(const drape_scan *sc,
                             const drape_progress *progress, drape_bake **out,
                             drape_error *err)
{
	drape_error_clear(err);
	if (!sc || !out)
		return err_fail(err, DRAPE_E_INVALID, "no scan to bake");
	*out = NULL;
	struct drape_bake *b = calloc(1, sizeof *b);
	if (!b ||
	    !(b->meshes = calloc(sc->object_count + 1, sizeof *b->meshes))) {
		free(b);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	b->mesh_count = sc->object_count;
	b->resolution = sc->opt.resolution;
	b->band = sc->opt.band;
	b->seed = sc->opt.seed;
	b->r0 = sc->r0;
	b->levels = sc->levels;
	b->rM = bake_level_radius(b, b->levels - 1);
	sample_bounds(sc, b->bounds_min, b->bounds_max);
	drape_status st = name_objects(sc, b, err);
	if (!st && progress_report(progress, "grid", 0, 1))
		st = err_fail(err, DRAPE_E_CANCELLED, "cancelled");
	if (!st)
		st = scan_build_grid(sc, sc->opt.threads, &b->grid, err);
	sample_candidates c;
	memset(&c, 0, sizeof c);
	if (!st) {
		progress_report(progress, "grid", 1, 1);
		st = scan_candidates(sc, b->seed, &c, err);
	}
	if (!st)
		st = sample_hierarchy_of(&c, b->bounds_min, b->bounds_max, b,
		                         progress, err);
	sample_candidates_free(&c);
	if (st) {
		drape_bake_free(b);
		return st;
	}
	bake_set_identity(b);
	*out = b;
	return DRAPE_OK;
}
