/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A bake's data and its lifetime, in one place: the bake (bake.c), the
 * sampler (sample.c) and the file reader (vdb/vdb_file.cpp) fill it; this
 * file allocates and frees it.
 */
#include "bake_internal.h"

#include "error_internal.h"

#include "hash.h"

#include <stdlib.h>

drape_status bake_alloc_points(struct drape_bake *b, size_t n, drape_error *err)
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
		return err_fail(err, DRAPE_E_NOMEM,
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

void bake_set_identity(struct drape_bake *b)
{
	uint64_t h = HASH_FNV1A64_START;
	const float *arrays[] = {b->px, b->py, b->pz, b->nx, b->ny, b->nz};
	for (size_t a = 0; a < sizeof arrays / sizeof *arrays; a++)
		if (arrays[a])
			h = hash_fnv1a64_update(h, arrays[a],
			                        b->point_count * sizeof(float));
	if (b->object)
		h = hash_fnv1a64_update(h, b->object,
		                        b->point_count * sizeof *b->object);
	uint64_t counts[2] = {b->seed, (uint64_t)b->levels};
	h = hash_fnv1a64_update(h, counts, sizeof counts);
	for (int j = 0; j < b->levels && j < DRAPE_MAX_LEVELS; j++) {
		uint64_t e = b->level_end[j];
		h = hash_fnv1a64_update(h, &e, sizeof e);
	}
	h = hash_fnv1a64_update(h, &b->grid.voxel_size,
	                        sizeof b->grid.voxel_size);
	/* 0 stands for "not recorded" in a solution: never a bake's own */
	b->identity = h ? h : 1;
}
