/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's frame: the light's depth map, the surfaces the camera
 * sees (read back for picking and for the map), the inverse map over them
 * on the CPU, and the shading pass that looks each pixel's shadow up at
 * x = g^-1(y).
 */
#ifndef DRAPE_PREVIEW_RENDER_H
#define DRAPE_PREVIEW_RENDER_H

#include "drape.h"

#include <epoxy/gl.h>
#include <stddef.h>

/* The camera and the light: automatic, or as given. */
typedef struct render_view {
	int width, height;
	int has_camera, has_light;
	double camera[7]; /* POV-Ray's location, look_at, horizontal angle */
	double light[3];
} render_view;

typedef struct renderer {
	int w, h;
	size_t vertex_count;
	GLuint vao, vbo, empty_vao;
	GLuint depth_prog, surface_prog, shade_prog;
	GLuint shadow_fbo, shadow_tex;
	GLuint surface_fbo, pos_tex, nrm_tex, surface_depth;
	GLuint src_tex, final_fbo, final_tex;
	float *pos, *nrm, *sx, *sy, *sz, *q, *src; /* read back; the map's in- and output */
	float camera_vp[16], light_vp[16];
	double eye[3], light[3], bias;
	int timed;         /* finish each stage to time it (--stats) */
	double stage_ms[4]; /* GL passes, read-back, map, shading */
} renderer;

/* vertices: 7 floats each (position, normal, object), 3 per triangle;
 * lo, hi: their bounds; voxel: the bake's voxel size. */
int renderer_init(renderer *r, const float *vertices, size_t vertex_count,
                  const double lo[3], const double hi[3], double voxel,
                  const render_view *view);

/* One frame; map: the shadow edit's inverse map, or NULL. */
void render(renderer *r, const drape_map *map);

/* The last frame as a PNG, written atomically. */
int screenshot(const renderer *r, const char *path);

#endif
