/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The scene's triangles as the bake sees them: one triangle soup over all
 * input files, each triangle tagged with its object (the file's position on
 * the command line) and with which of its edges are open boundaries.
 */
#ifndef DRAPE_MESH_H
#define DRAPE_MESH_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mesh {
	size_t vertex_count, vertex_capacity;
	double *xyz; /* 3 per vertex */
	size_t triangle_count, triangle_capacity;
	uint32_t *tri;        /* 3 vertex indices per triangle */
	uint32_t *object;     /* object id per triangle */
	uint8_t *open_edges;  /* bit k: edge (v_k, v_{k+1 mod 3}) is open; set
	                         by mesh_find_open_edges */
	uint8_t *open_vertex; /* per vertex: lies on an open edge (set by
	                         mesh_find_open_edges) */
	size_t degenerate;    /* faces skipped as degenerate */
} mesh;

/* The public drape_mesh: a mesh and its objects' names. */
struct drape_mesh {
	mesh m;
	size_t count;
	drape_object_info *info; /* names owned */
};

/* What reading one file added. */
typedef struct mesh_file_stats {
	size_t vertices, triangles, degenerate;
	uint64_t checksum; /* FNV-1a 64 of the file's bytes */
} mesh_file_stats;

void mesh_init(mesh *m);
void mesh_free(mesh *m);

/*
 * Appends the triangles of one OBJ, PLY, OFF or STL file (chosen by the
 * name's extension) as object `object`.  Polygons are fan-triangulated;
 * degenerate faces (repeated vertices, zero area) are skipped and counted.
 * Errors name the file and, for text formats, the line.
 */
drape_status mesh_read_file(mesh *m, const char *path, uint32_t object,
                            mesh_file_stats *stats, drape_error *err);

/* Whether a triangle has zero area (its edges' cross product is zero). */
int mesh_triangle_degenerate(const double *a, const double *b, const double *c);

/* Triangle t's normal scaled by twice its area (edge 1 x edge 2). */
void mesh_triangle_cross(const mesh *m, size_t t, double out[3]);

/* canon[i]: the smallest vertex index with the same position as i
 * (malloc'ed; NULL when out of memory). */
uint32_t *mesh_weld(const mesh *m);

/* Fills open_edges and open_vertex: an edge is open when no other triangle
 * of the same object shares it (vertices compared by exact position). */
drape_status mesh_find_open_edges(mesh *m, drape_error *err);

/* ---- used by the per-format readers -------------------------------------- */

typedef struct mesh_source {
	const char *path;
	const char *data; /* NUL-terminated copy of the file */
	size_t size;
	mesh *m;
	uint32_t object;
	size_t first_vertex; /* index of the file's first vertex in m */
	size_t faces;
} mesh_source;

/* Appends a vertex; fails on NaN/inf with the given line (0: none). */
drape_status mesh_add_vertex(mesh_source *src, double x, double y, double z,
                             int line, drape_error *err);

/* Appends a polygon given by indices relative to the file's first vertex;
 * checks that they are in range. */
drape_status mesh_add_polygon(mesh_source *src, const uint32_t *idx, size_t n,
                              int line, drape_error *err);

drape_status mesh_read_obj(mesh_source *src, drape_error *err);
drape_status mesh_read_off(mesh_source *src, drape_error *err);
drape_status mesh_read_ply(mesh_source *src, drape_error *err);
drape_status mesh_read_stl(mesh_source *src, drape_error *err);

/* ---- a cursor over text with line and column ---------------------------- */

typedef struct text_cursor {
	const char *p, *end;
	int line;
	const char *line_start;
} text_cursor;

void text_init(text_cursor *c, const char *data, size_t size);
int text_column(const text_cursor *c);
/* Skips blanks (not newlines) and a '#' comment up to the newline. */
void text_skip_blanks(text_cursor *c);
/* Skips blanks, comments and newlines. */
void text_skip_space(text_cursor *c);
/* Moves past the next newline (or to the end). */
void text_next_line(text_cursor *c);
int text_at_line_end(const text_cursor *c);
/* Reads a token of non-space characters into buf (truncated); 0 if none. */
size_t text_word(text_cursor *c, char *buf, size_t size);
/* Parses a number; returns 0 and leaves c when none is there. */
int text_double(text_cursor *c, double *out);
int text_ulong(text_cursor *c, unsigned long *out);

#ifdef __cplusplus
}
#endif

#endif
