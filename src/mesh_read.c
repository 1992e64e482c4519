/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Reads one mesh file: the format by its extension, the file whole. */
#include "mesh.h"

#include "atomic_file.h"
#include "error_internal.h"
#include "hash.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
drape_status mesh_read_file(mesh *m, const char *path, uint32_t object,
                            mesh_file_stats *stats, drape_error *err)
{
	const char *dot = strrchr(path, '.');
	const char *slash = strrchr(path, '/');
	if (dot && slash && dot < slash)
		dot = NULL;
	drape_status (*reader)(mesh_source *, drape_error *) = NULL;
	if (dot && strcasecmp(dot, ".obj") == 0)
		reader = mesh_read_obj;
	else if (dot && strcasecmp(dot, ".off") == 0)
		reader = mesh_read_off;
	else if (dot && strcasecmp(dot, ".ply") == 0)
		reader = mesh_read_ply;
	else if (dot && strcasecmp(dot, ".stl") == 0)
		reader = mesh_read_stl;
	else
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "unknown mesh format '%s' (expected .obj, "
		                   ".ply, .off or .stl)",
		                   dot ? dot : "(no extension)");

	mesh_source src = {.path = path, .m = m, .object = object};
	char *data = NULL;
	drape_status st = file_read_all(path, &data, &src.size, err);
	if (st)
		return st;
	src.data = data;
	src.first_vertex = m->vertex_count;
	size_t first_triangle = m->triangle_count, degenerate = m->degenerate;

	if (src.size == 0)
		st = err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                 "the file is empty");
	else
		st = reader(&src, err);
	if (!st && m->triangle_count == first_triangle)
		st = err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                 "no triangles (%zu faces read, %zu "
		                 "degenerate)",
		                 src.faces, m->degenerate - degenerate);
	if (!st && stats) {
		stats->vertices = m->vertex_count - src.first_vertex;
		stats->triangles = m->triangle_count - first_triangle;
		stats->degenerate = m->degenerate - degenerate;
		stats->checksum = hash_fnv1a64(data, src.size);
	}
	if (st) { /* leave m as it was before this file */
		m->vertex_count = src.first_vertex;
		m->triangle_count = first_triangle;
		m->degenerate = degenerate;
	}
	free(data);
	return st;
}
