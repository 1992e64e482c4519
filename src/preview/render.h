/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's frame: the light's depth map, the surfaces the camera
 * sees (read back for picking and for the map), the inverse map over them
 * on the CPU (screen_map.c), and the shading pass that looks each pixel's
 * shadow up at x = g^-1(y) of the shadow edit and its solid texture at x
 * of the texture edit; then the overlays: the region's ring and the
 * deformation lines (drawn in the shading pass), the handles, the sketch
 * strokes and the text.
 */
#ifndef DRAPE_PREVIEW_RENDER_H
#define DRAPE_PREVIEW_RENDER_H

#include "camera.h"
#include "drape.h"
#include "gpu_map.h"
#include "hud.h"
#include "screen_map.h"

#include <epoxy/gl.h>
#include <stddef.h>

/* The camera and the light: automatic, or as given. */
typedef struct render_view {
	int width, height;
	int has_camera, has_light;
	double camera[7]; /* POV-Ray's location, look_at, horizontal angle */
	double light[3];
} render_view;

/* What a frame shows besides the meshes. */
typedef struct render_scene {
	const drape_map *shadow, *texture;                   /* either may be NULL */
	unsigned long shadow_generation, texture_generation; /* change with them */
	/* a per-object shadow edit: bit i for mesh i, whose shadow moves;
	 * the others' shadows stay (0: the whole shadow moves) */
	unsigned long long shadow_objects;
	int show_texture;     /* the procedural solid texture on every surface */
	int show_lines;       /* the deformation lines (paper Fig. 2) ... */
	int lines_of_texture; /* ... of the texture edit, else the shadow's */
	const float *marks;   /* 6 floats each: position, colour */
	size_t mark_count;
	const float *strokes; /* line segments: 2 vertices of 6 floats each */
	size_t stroke_count;
	int has_region;
	float region_centre[3], region_radius;
	const hud_image *hud;  /* top left, or NULL */
	const hud_image *help; /* centred, or NULL */
} render_scene;

typedef struct renderer {
	int w, h;
	size_t vertex_count;
	camera cam;
	double lo[3], hi[3]; /* the meshes' bounds */
	GLuint vao, vbo, empty_vao, mark_vao, mark_vbo;
	GLuint depth_prog, surface_prog, shade_prog, mark_prog, stroke_prog, hud_prog;
	GLuint shadow_fbo, shadow_tex, rest_fbo, rest_tex; /* rest: the unnamed casters */
	GLuint surface_fbo, pos_tex, nrm_tex, surface_depth;
	GLuint src_tex, texture_src_tex, hud_tex, final_fbo, final_tex, map_fbo;
	float *pos, *nrm, *src, *x, *q; /* read back; the map's output */
	screen_map sm;
	float light_vp[16];
	double light[3], bias, cell;
	int timed; /* finish each stage to time it (--stats) */
	/* set before renderer_init: */
	int map_every_pixel;    /* the CPU map: a query per pixel */
	int window_w, window_h; /* the window's framebuffer, in pixels */
	int gpu;                /* 1: the map per fragment on the GPU, else CPU;
	                           renderer_init may turn it off */
	gpu_grid grid;
	gpu_points points[2]; /* shadow, texture */
	GLuint map_prog;
	double stage_ms[4]; /* GL passes, read-back, map, shading + overlays */
} renderer;

/* vertices: 7 floats each (position, normal, object), 3 per triangle;
 * lo, hi: their bounds. */
int renderer_init(renderer *r, const float *vertices, size_t vertex_count, const double lo[3],
                  const double hi[3], const drape_bake *bake, const render_view *view);

void render(renderer *r, const render_scene *scene);

/* The surface point under window pixel (x, y) (top-left origin) in the
 * last frame: 0 when there is none. */
int renderer_pick(const renderer *r, double x, double y, double p[3]);

/* The last frame as a PNG, written atomically. */
int screenshot(const renderer *r, const char *path);

#endif
