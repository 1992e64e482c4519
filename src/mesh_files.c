/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Mesh files as triangles in memory (drape_mesh): the file readers' side
 * of the bake's one way in, drape_bake_triangles.  Object i is file i,
 * named by its path, checksummed by its bytes; the faces a reader left
 * out as degenerate travel with it, so that a bake of the files and a bake
 * of this mesh's triangles are the same bake, byte for byte.
 */
#include "error_internal.h"
#include "mesh.h"

#include <stdlib.h>
#include <string.h>

void drape_mesh_free(drape_mesh *mesh)
{
	if (!mesh)
		return;
	for (size_t i = 0; i < mesh->count; i++)
		free((char *)mesh->info[i].name);
	free(mesh->info);
	mesh_free(&mesh->m);
	free(mesh);
}

drape_status drape_mesh_read(const char *const *paths, size_t count,
                             const drape_progress *progress, drape_mesh **out,
                             drape_error *err)
{
	drape_error_clear(err);
	if (!paths || count == 0 || count > UINT32_MAX || !out)
		return err_fail(err, DRAPE_E_INVALID, "no meshes to read");
	*out = NULL;
	drape_mesh *d = calloc(1, sizeof *d);
	if (!d || !(d->info = calloc(count, sizeof *d->info))) {
		free(d);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	mesh_init(&d->m);
	drape_status st = DRAPE_OK;
	for (size_t i = 0; i < count && !st; i++) {
		if (progress_report(progress, "read", i, count)) {
			st = err_fail(err, DRAPE_E_CANCELLED, "cancelled");
			break;
		}
		mesh_file_stats fs;
		st = mesh_read_file(&d->m, paths[i], (uint32_t)i, &fs, err);
		if (st)
			break;
		if (!(d->info[i].name = strdup(paths[i]))) {
			st = err_fail(err, DRAPE_E_NOMEM, "out of memory");
			break;
		}
		d->count = i + 1;
		d->info[i].checksum = fs.checksum;
		d->info[i].degenerate = fs.degenerate;
	}
	if (st) {
		drape_mesh_free(d);
		return st;
	}
	progress_report(progress, "read", count, count);
	*out = d;
	return DRAPE_OK;
}

void drape_mesh_triangles(const drape_mesh *mesh, drape_triangles *out)
{
	memset(out, 0, sizeof *out);
	out->positions = mesh->m.xyz;
	out->position_stride = 3 * sizeof(double);
	out->vertex_count = mesh->m.vertex_count;
	out->indices = mesh->m.tri;
	out->triangle_count = mesh->m.triangle_count;
	out->objects = mesh->m.object;
	out->object_count = mesh->count;
	out->info = mesh->info;
}
