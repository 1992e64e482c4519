/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The inverse map evaluated per fragment on the GPU: the same blend of the
 * solution's points as the library's exact map (map.c), over the same
 * cells, followed by the same projection onto the surface through the
 * offset grid (grid.c), whose packed bricks are uploaded as they are
 * (buffer textures of codes, masks and residuals; a 3D brick index).  The
 * points and cells are uploaded after each solve; the grid once.
 *
 * Where the blend leaves the narrow band (between floor and wall at a
 * crease) the library slides it back along the solver's surface step;
 * here it stays unprojected, a lift of a voxel or so off the surface that
 * the shadow lookup's own lift covers.
 */
#ifndef DRAPE_PREVIEW_GPU_MAP_H
#define DRAPE_PREVIEW_GPU_MAP_H

#include "drape.h"

#include <epoxy/gl.h>

typedef struct gpu_grid {
	GLuint bricks;         /* 3D texture: brick index */
	GLuint buf[3], tex[3]; /* buffer textures: codes, bits, residuals */
	int brick_lo[3], brick_dim[3];
	float voxel;
} gpu_grid;

typedef struct gpu_points {
	GLuint start_buf, start_tex, near_buf, near_tex, point_buf, point_tex;
	int present; /* a map is uploaded */
	int dim[3];
	float origin[3], inv_cell, inv_r2;
	unsigned long generation; /* of the map uploaded */
} gpu_points;

/* 0, or -1 when the GL cannot hold the grid (then the CPU map is used). */
int gpu_grid_init(gpu_grid *g, const drape_bake *bake);
void gpu_points_init(gpu_points *p);
/* map may be NULL (the identity).  0, or -1 when the GL cannot hold it
 * (then the renderer turns to the CPU map). */
int gpu_points_upload(gpu_points *p, const drape_map *map);

/* The program's source and its binding of the uniforms. */
GLuint gpu_map_program(void);
/* Binds everything the program reads (textures from unit 2 on).  lift: the
 * shadow's lift along the turned normal, 0 for none. */
void gpu_map_bind(GLuint program, const gpu_grid *g, const gpu_points *p, float lift,
                  const double eye[3]);

#endif
