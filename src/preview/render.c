/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-preview's frame (render.h). */
#include "render.h"

#include "shader.h"

#include <GLFW/glfw3.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHADOW_SIZE 2048

/* ---- shaders --------------------------------------------------------------- */

/* keep: 1 the named meshes' triangles only, 0 the others only, -1 all;
 * the others are moved out of the clip volume */
static const char *depth_vs =
    "#version 330 core\n"
    "layout(location = 0) in vec3 p;\n"
    "layout(location = 2) in float object;\n"
    "uniform mat4 vp;\n"
    "uniform uint named_lo, named_hi;\n"
    "uniform int keep;\n"
    "void main() {\n"
    "  int i = int(object < 0 ? -1 - object : object);\n"
    "  uint bits = i < 32 ? named_lo : named_hi;\n"
    "  int named = i < 64 && ((bits >> uint(i & 31)) & 1u) != 0u ? 1 : 0;\n"
    "  gl_Position = keep < 0 || keep == named ? vp * vec4(p, 1) : vec4(0, 0, 2, 1);\n"
    "}\n";
static const char *depth_fs = "#version 330 core\n"
                              "void main() {}\n";

/* the surface buffer: world position (w = 0 off every surface) and
 * normal, with the mesh's number */
static const char *surface_vs =
    "#version 330 core\n"
    "layout(location = 0) in vec3 p;\n"
    "layout(location = 1) in vec3 n;\n"
    "layout(location = 2) in float object;\n"
    "uniform mat4 vp;\n"
    "out vec3 wp; out vec3 wn; flat out float obj;\n"
    "void main() { wp = p; wn = n; obj = object; gl_Position = vp * vec4(p, 1); }\n";
static const char *surface_fs =
    "#version 330 core\n"
    "in vec3 wp; in vec3 wn; flat in float obj;\n"
    "layout(location = 0) out vec4 pos;\n"
    "layout(location = 1) out vec4 nrm;\n"
    "/* pos.w: 1 on a baked mesh, 2 on one no edit reaches */\n"
    "void main() { pos = vec4(wp, obj < 0 ? 2 : 1); nrm = vec4(normalize(wn), obj < 0 ? -1 - obj : obj); }\n";

/* shading: diffuse at y, the shadow looked up at the shadow edit's x, the
 * solid texture at the texture edit's x; the region's ring and the
 * deformation lines on top */
static const char *shade_fs =
    "#version 330 core\n"
    "in vec2 uv;\n"
    "uniform sampler2D pos, nrm, src, tsrc;\n"
    "uniform sampler2DShadow depth, depth_rest;\n"
    "uniform int split; /* depth: the named casters, depth_rest the others */\n"
    "uniform float bias;\n"
    "uniform mat4 light_vp;\n"
    "uniform vec3 light, eye;\n"
    "uniform int show_texture, show_lines, lines_of_texture, has_region;\n"
    "uniform vec4 region;\n"
    "uniform float cell;\n"
    "out vec4 colour;\n"
    "float grid_line(vec3 x, vec3 n, float spacing) {\n"
    "  /* lines of constant x across the surface: the two axes least\n"
    "   * aligned with the normal, a pixel and a half wide */\n"
    "  vec3 g = x / spacing, w = max(fwidth(g), vec3(1e-6));\n"
    "  vec3 d = abs(fract(g - 0.5) - 0.5) / w;\n"
    "  vec3 an = abs(n);\n"
    "  if (an.x >= an.y && an.x >= an.z) d.x = 1e9;\n"
    "  else if (an.y >= an.z) d.y = 1e9; else d.z = 1e9;\n"
    "  return 1 - clamp(min(d.x, min(d.y, d.z)) - 0.25, 0, 1);\n"
    "}\n"
    "void main() {\n"
    "  vec4 y = texture(pos, uv);\n"
    "  if (y.w == 0) { colour = vec4(0.62, 0.68, 0.78, 1); return; }\n"
    "  vec4 nm = texture(nrm, uv);\n"
    "  vec3 n = normalize(nm.xyz);\n"
    "  if (dot(n, eye - y.xyz) < 0) n = -n;\n"
    "  vec3 x = texture(src, uv).xyz, xt = texture(tsrc, uv).xyz;\n"
    "  vec3 l = normalize(light - y.xyz);\n"
    "  float diffuse = max(dot(n, l), 0);\n"
    "  vec4 ls = light_vp * vec4(x, 1);\n"
    "  vec3 sc = ls.xyz / ls.w * 0.5 + 0.5;\n"
    "  float lit = 0;\n"
    "  /* four bilinear comparisons a texel and a half apart: a 4x4\n"
    "   * texel filter, for half the cost of nine taps */\n"
    "  for (int i = 0; i < 4; i++)\n"
    "    lit += texture(depth, vec3(sc.xy + (vec2(i & 1, i >> 1) - 0.5) * 1.5 / 2048.0, sc.z));\n"
    "  lit /= 4;\n"
    "  if (split != 0) {\n"
    "    /* the other casters' shadow stays at y */\n"
    "    vec4 lr = light_vp * vec4(y.xyz + bias * n, 1);\n"
    "    vec3 sr = lr.xyz / lr.w * 0.5 + 0.5;\n"
    "    float rest = 0;\n"
    "    for (int i = 0; i < 4; i++)\n"
    "      rest += texture(depth_rest, vec3(sr.xy + (vec2(i & 1, i >> 1) - 0.5) * 1.5 / 2048.0, sr.z));\n"
    "    lit *= rest / 4;\n"
    "  }\n"
    "  /* the first mesh (the receiver) light grey, the others warm */\n"
    "  vec3 albedo = nm.w < 0.5 ? vec3(0.82, 0.8, 0.76) : vec3(0.75, 0.3, 0.18);\n"
    "  if (show_texture != 0) {\n"
    "    /* off the grid's planes, where a floor at y = 0 would flicker */\n"
    "    vec3 k = floor(xt / (2 * cell) + vec3(0.37, 0.61, 0.23));\n"
    "    float odd = mod(k.x + k.y + k.z, 2);\n"
    "    albedo *= mix(vec3(1.05, 0.98, 0.8), vec3(0.45, 0.6, 0.9), odd);\n"
    "  }\n"
    "  vec3 c = albedo * (0.22 + 0.78 * diffuse * lit);\n"
    "  if (show_lines != 0)\n"
    "    c = mix(c, vec3(0.05, 0.25, 0.7), 0.8 * grid_line(lines_of_texture != 0 ? xt : x, n, cell));\n"
    "  if (has_region != 0) {\n"
    "    float d = length(y.xyz - region.xyz) - region.w;\n"
    "    float ring = 1 - clamp(abs(d) / max(fwidth(d), 1e-6) - 1, 0, 1);\n"
    "    c = mix(c, vec3(1, 0.85, 0.1), ring);\n"
    "  }\n"
    "  colour = vec4(pow(c, vec3(1 / 2.2)), 1);\n"
    "}\n";

/* handles: round dots with a dark rim, drawn over everything; strokes */
static const char *mark_vs =
    "#version 330 core\n"
    "layout(location = 0) in vec3 p;\n"
    "layout(location = 1) in vec3 rgb;\n"
    "uniform mat4 vp;\n"
    "uniform float size;\n"
    "out vec3 c;\n"
    "void main() { c = rgb; gl_Position = vp * vec4(p, 1); gl_PointSize = size; }\n";
static const char *mark_fs = "#version 330 core\n"
                             "in vec3 c;\n"

                             "out vec4 colour;\n"
                             "void main() {\n"
                             "  float r = length(gl_PointCoord - 0.5) * 2;\n"
                             "  if (r > 1) discard;\n"
                             "  colour = vec4(r > 0.7 ? vec3(0.05) : c, 1);\n"
                             "}\n";

/* strokes: each segment widened to a quad a few pixels across (core
 * profile GL draws wide lines one pixel wide) */
static const char *stroke_gs =
    "#version 330 core\n"
    "layout(lines) in;\n"
    "layout(triangle_strip, max_vertices = 4) out;\n"
    "in vec3 c[];\n"
    "out vec3 gc;\n"
    "uniform vec2 viewport;\n"
    "uniform float width; /* half, in pixels */\n"
    "void main() {\n"
    "  vec4 a = gl_in[0].gl_Position, b = gl_in[1].gl_Position;\n"
    "  if (a.w <= 0 || b.w <= 0) return;\n"
    "  vec2 d = (b.xy / b.w - a.xy / a.w) * viewport;\n"
    "  vec2 n = length(d) > 0 ? normalize(vec2(-d.y, d.x)) * 2 * width / viewport : vec2(0);\n"
    "  gc = c[0]; gl_Position = vec4(a.xy + n * a.w, a.zw); EmitVertex();\n"
    "  gc = c[0]; gl_Position = vec4(a.xy - n * a.w, a.zw); EmitVertex();\n"
    "  gc = c[1]; gl_Position = vec4(b.xy + n * b.w, b.zw); EmitVertex();\n"
    "  gc = c[1]; gl_Position = vec4(b.xy - n * b.w, b.zw); EmitVertex();\n"
    "  EndPrimitive();\n"
    "}\n";
static const char *stroke_fs = "#version 330 core\n"
                               "in vec3 gc;\n"
                               "out vec4 colour;\n"
                               "void main() { colour = vec4(gc, 1); }\n";

static const char *hud_fs = "#version 330 core\n"
                            "in vec2 uv;\n"
                            "uniform sampler2D text;\n"
                            "out vec4 colour;\n"
                            "void main() { colour = texture(text, vec2(uv.x, 1 - uv.y)); }\n";

static GLuint texture2d(GLint internal, int w, int h, GLenum format, GLenum type)
{
	GLuint t;
	glGenTextures(1, &t);
	glBindTexture(GL_TEXTURE_2D, t);
	glTexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, NULL);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
	return t;
}

/* ---- set-up ---------------------------------------------------------------- */

static void place_camera(renderer *r, const render_view *o)
{
	camera *c = &r->cam;
	double centre[3], ext = 0;
	for (int a = 0; a < 3; a++) {
		centre[a] = 0.5 * (r->lo[a] + r->hi[a]);
		ext = fmax(ext, r->hi[a] - r->lo[a]);
	}
	c->width = r->w;
	c->height = r->h;
	c->znear = 0.01 * ext;
	c->zfar = 10 * ext;
	if (o->has_camera) {
		memcpy(c->eye, o->camera, sizeof c->eye);
		memcpy(c->at, o->camera + 3, sizeof c->at);
		c->hfov = o->camera[6];
		return;
	}
	/* in front of the scene, a little above, looking at it */
	memcpy(c->at, centre, sizeof c->at);
	c->eye[0] = centre[0] + 0.55 * ext;
	c->eye[1] = centre[1] + 0.75 * ext;
	c->eye[2] = centre[2] - 1.1 * ext;
	c->hfov = 60;
}

static void place_light(renderer *r, const render_view *o)
{
	double c[3], ext = 0;
	for (int a = 0; a < 3; a++) {
		c[a] = 0.5 * (r->lo[a] + r->hi[a]);
		ext = fmax(ext, r->hi[a] - r->lo[a]);
	}
	for (int a = 0; a < 3; a++)
		r->light[a] = o->has_light ? o->light[a] : c[a];
	if (!o->has_light) {
		r->light[1] += 1.2 * ext;
		r->light[2] -= 0.8 * ext;
	}
	float view[16], proj[16];
	camera_look(r->light, c, view);
	double dl = sqrt((r->light[0] - c[0]) * (r->light[0] - c[0]) +
	                 (r->light[1] - c[1]) * (r->light[1] - c[1]) +
	                 (r->light[2] - c[2]) * (r->light[2] - c[2]));
	camera_perspective(2 * atan(0.9 * ext / dl), 1, 0.05 * dl, dl + 2 * ext, proj);
	camera_multiply(proj, view, r->light_vp);
	/* the solid texture's and the deformation lines' spacing */
	r->cell = ext / 24;
}

/* A light's depth map, filtered and compared as a shadow sampler, and
 * the framebuffer that draws into it. */
static void depth_target(GLuint *tex, GLuint *fbo)
{
	*tex =
	    texture2d(GL_DEPTH_COMPONENT24, SHADOW_SIZE, SHADOW_SIZE, GL_DEPTH_COMPONENT, GL_FLOAT);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
	glGenFramebuffers(1, fbo);
	glBindFramebuffer(GL_FRAMEBUFFER, *fbo);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, *tex, 0);
	glDrawBuffer(GL_NONE);
	glReadBuffer(GL_NONE);
}

int renderer_init(renderer *r, const float *vertices, size_t vertex_count, const double lo[3],
                  const double hi[3], const drape_bake *bake, const render_view *o)
{
	r->w = o->width;
	r->h = o->height;
	r->vertex_count = vertex_count;
	memcpy(r->lo, lo, sizeof r->lo);
	memcpy(r->hi, hi, sizeof r->hi);
	size_t n = (size_t)r->w * (size_t)r->h;
	r->pos = malloc(4 * n * sizeof *r->pos);
	r->nrm = malloc(4 * n * sizeof *r->nrm);
	r->x = malloc(3 * n * sizeof *r->x);
	r->q = malloc(4 * n * sizeof *r->q);
	r->src = malloc(3 * n * sizeof *r->src);
	if (!r->pos || !r->nrm || !r->x || !r->q || !r->src || screen_map_init(&r->sm, r->w, r->h))
		return -1;
	place_camera(r, o);
	place_light(r, o);
	drape_bake_summary sum;
	drape_bake_summarize(bake, &sum);
	r->bias = 2 * sum.voxel_size;

	glGenVertexArrays(1, &r->vao);
	glBindVertexArray(r->vao);
	glGenBuffers(1, &r->vbo);
	glBindBuffer(GL_ARRAY_BUFFER, r->vbo);
	glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(7 * vertex_count * sizeof(float)), vertices,
	             GL_STATIC_DRAW);
	glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), (void *)0);
	glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
	                      (void *)(3 * sizeof(float)));
	glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
	                      (void *)(6 * sizeof(float)));
	glEnableVertexAttribArray(0);
	glEnableVertexAttribArray(1);
	glEnableVertexAttribArray(2);
	glGenVertexArrays(1, &r->empty_vao);
	glGenVertexArrays(1, &r->mark_vao);
	glBindVertexArray(r->mark_vao);
	glGenBuffers(1, &r->mark_vbo);
	glBindBuffer(GL_ARRAY_BUFFER, r->mark_vbo);
	glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)0);
	glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
	                      (void *)(3 * sizeof(float)));
	glEnableVertexAttribArray(0);
	glEnableVertexAttribArray(1);

	r->depth_prog = shader_program(depth_vs, NULL, depth_fs);
	r->surface_prog = shader_program(surface_vs, NULL, surface_fs);
	r->shade_prog = shader_program(shader_fullscreen_vs, NULL, shade_fs);
	r->mark_prog = shader_program(mark_vs, NULL, mark_fs);
	r->stroke_prog = shader_program(mark_vs, stroke_gs, stroke_fs);
	r->hud_prog = shader_program(shader_fullscreen_vs, NULL, hud_fs);
	if (!r->depth_prog || !r->surface_prog || !r->shade_prog || !r->mark_prog ||
	    !r->stroke_prog || !r->hud_prog)
		return -1;

	depth_target(&r->shadow_tex, &r->shadow_fbo);
	depth_target(&r->rest_tex, &r->rest_fbo);

	r->pos_tex = texture2d(GL_RGBA32F, r->w, r->h, GL_RGBA, GL_FLOAT);
	r->nrm_tex = texture2d(GL_RGBA16F, r->w, r->h, GL_RGBA, GL_FLOAT);
	r->surface_depth =
	    texture2d(GL_DEPTH_COMPONENT24, r->w, r->h, GL_DEPTH_COMPONENT, GL_FLOAT);
	glGenFramebuffers(1, &r->surface_fbo);
	glBindFramebuffer(GL_FRAMEBUFFER, r->surface_fbo);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->pos_tex, 0);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->nrm_tex, 0);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r->surface_depth,
	                       0);
	const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
	glDrawBuffers(2, bufs);

	/* four channels: the GPU map renders into them */
	r->src_tex = texture2d(GL_RGBA32F, r->w, r->h, GL_RGBA, GL_FLOAT);
	r->texture_src_tex = texture2d(GL_RGBA32F, r->w, r->h, GL_RGBA, GL_FLOAT);
	glGenFramebuffers(1, &r->map_fbo);
	if (r->gpu) {
		r->map_prog = gpu_map_program();
		if (!r->map_prog || gpu_grid_init(&r->grid, bake)) {
			fprintf(stderr, "drape-preview: no map on the GPU (see above, or it cannot "
			                "hold the grid); "
			                "evaluating it on the CPU\n");
			r->gpu = 0;
		}
		gpu_points_init(&r->points[0]);
		gpu_points_init(&r->points[1]);
		/* no map uploaded yet: a first frame's generation 0 must upload */
		r->points[0].generation = r->points[1].generation = (unsigned long)-1;
	}
	r->hud_tex = texture2d(GL_RGBA8, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE);
	r->final_tex = texture2d(GL_RGBA8, r->w, r->h, GL_RGBA, GL_UNSIGNED_BYTE);
	glGenFramebuffers(1, &r->final_fbo);
	glBindFramebuffer(GL_FRAMEBUFFER, r->final_fbo);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->final_tex,
	                       0);
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	return glGetError() == GL_NO_ERROR ? 0 : -1;
}

/* ---- the frame ----------------------------------------------------------- */

static double mark(const renderer *r, double *t)
{
	if (r->timed)
		glFinish();
	double now = 1e3 * glfwGetTime(), d = now - *t;
	*t = now;
	return d;
}

/* The shadow is looked up a little off x's surface, along y's normal
 * (facing the eye) turned into x's frame by the map's rotation, so that
 * x's own surface does not shadow it. */
static void lift(renderer *r)
{
	size_t n = (size_t)r->w * (size_t)r->h;
	const double *eye = r->cam.eye;
	const float bias = (float)r->bias;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++) {
		const float *y = r->pos + 4 * i, *q = r->q + 4 * i;
		float nv[3] = {r->nrm[4 * i], r->nrm[4 * i + 1], r->nrm[4 * i + 2]};
		float to_eye = (float)(eye[0] - y[0]) * nv[0] + (float)(eye[1] - y[1]) * nv[1] +
		               (float)(eye[2] - y[2]) * nv[2];
		if (to_eye < 0)
			for (int a = 0; a < 3; a++)
				nv[a] = -nv[a];
		/* v' = v + 2w (u x v) + 2 u x (u x v), q = (u, w) */
		float c[3] = {q[1] * nv[2] - q[2] * nv[1], q[2] * nv[0] - q[0] * nv[2],
		              q[0] * nv[1] - q[1] * nv[0]};
		float cc[3] = {q[1] * c[2] - q[2] * c[1], q[2] * c[0] - q[0] * c[2],
		               q[0] * c[1] - q[1] * c[0]};
		for (int a = 0; a < 3; a++)
			r->src[3 * i + a] =
			    r->x[3 * i + a] + bias * (nv[a] + 2 * q[3] * c[a] + 2 * cc[a]);
	}
}

static void upload(GLuint tex, int w, int h, const float *rgb)
{
	glBindTexture(GL_TEXTURE_2D, tex);
	glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGB, GL_FLOAT, rgb);
}

/* How many pixels across may share a CPU query: as many as span half the
 * map's sigma at the centre of interest's depth (the scale on which its
 * displacement changes), from one to four.  Three on shadow-wall at
 * 1280x720, where 4986 of 921 600 pixels differ from a query per pixel
 * (mean 0.045 of 255; tests/preview). */
static int block_size(const renderer *r, const drape_map *map)
{
	if (r->map_every_pixel || !map)
		return 1;
	double d = 0;
	for (int a = 0; a < 3; a++)
		d += (r->cam.eye[a] - r->cam.at[a]) * (r->cam.eye[a] - r->cam.at[a]);
	double pixel = 2 * sqrt(d) * tan(r->cam.hfov * 3.14159265358979323846 / 360) / r->w;
	int b = (int)(drape_map_sigma(map) / (2 * pixel));
	return b < 1 ? 1 : b > 4 ? 4 : b;
}

/* The map per fragment, into the shadow's and the texture's source
 * buffers.  -1 when a map does not fit the GL's buffers. */
static int gpu_map_passes(renderer *r, const render_scene *s, int want_texture)
{
	const drape_map *maps[2] = {s->shadow, s->texture};
	const unsigned long gens[2] = {s->shadow_generation, s->texture_generation};
	const GLuint out[2] = {r->src_tex, r->texture_src_tex};
	glBindFramebuffer(GL_FRAMEBUFFER, r->map_fbo);
	glViewport(0, 0, r->w, r->h);
	glDisable(GL_DEPTH_TEST);
	for (int c = 0; c < 2; c++) {
		if (c == 1 && !want_texture)
			break;
		if (r->points[c].generation != gens[c]) {
			if (gpu_points_upload(&r->points[c], maps[c])) {
				fprintf(stderr,
				        "drape-preview: the GPU cannot hold the map's points; "
				        "evaluating it on the CPU\n");
				glEnable(GL_DEPTH_TEST);
				return -1;
			}
			r->points[c].generation = gens[c];
		}
		glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, out[c],
		                       0);
		glUseProgram(r->map_prog);
		glActiveTexture(GL_TEXTURE0);
		glBindTexture(GL_TEXTURE_2D, r->pos_tex);
		glUniform1i(glGetUniformLocation(r->map_prog, "pos"), 0);
		glActiveTexture(GL_TEXTURE1);
		glBindTexture(GL_TEXTURE_2D, r->nrm_tex);
		glUniform1i(glGetUniformLocation(r->map_prog, "nrm"), 1);
		gpu_map_bind(r->map_prog, &r->grid, &r->points[c], c == 0 ? (float)r->bias : 0,
		             r->cam.eye);
		glBindVertexArray(r->empty_vao);
		glDrawArrays(GL_TRIANGLES, 0, 3);
	}
	glEnable(GL_DEPTH_TEST);
	return 0;
}

int renderer_pick(const renderer *r, double x, double y, double p[3])
{
	int col = (int)x, row = r->h - 1 - (int)y;
	if (col < 0 || row < 0 || col >= r->w || row >= r->h)
		return 0;
	float v[4];
	glBindFramebuffer(GL_READ_FRAMEBUFFER, r->surface_fbo);
	glReadBuffer(GL_COLOR_ATTACHMENT0);
	glReadPixels(col, row, 1, 1, GL_RGBA, GL_FLOAT, v);
	glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
	if (v[3] == 0)
		return 0;
	for (int k = 0; k < 3; k++)
		p[k] = v[k];
	return 1;
}

static void draw_marks(renderer *r, const render_scene *s, const float *vp)
{
	if (!s->mark_count && !s->stroke_count)
		return;
	glBindVertexArray(r->mark_vao);
	glBindBuffer(GL_ARRAY_BUFFER, r->mark_vbo);
	if (s->stroke_count) {
		GLuint p = r->stroke_prog;
		glUseProgram(p);
		glUniformMatrix4fv(glGetUniformLocation(p, "vp"), 1, GL_FALSE, vp);
		glUniform2f(glGetUniformLocation(p, "viewport"), (float)r->w, (float)r->h);
		glUniform1f(glGetUniformLocation(p, "width"), 2.0f);
		glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(12 * s->stroke_count * sizeof(float)),
		             s->strokes, GL_STREAM_DRAW);
		glDrawArrays(GL_LINES, 0, (GLsizei)(2 * s->stroke_count));
	}
	glUseProgram(r->mark_prog);
	glUniformMatrix4fv(glGetUniformLocation(r->mark_prog, "vp"), 1, GL_FALSE, vp);
	if (s->mark_count) {
		glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(6 * s->mark_count * sizeof(float)),
		             s->marks, GL_STREAM_DRAW);
		glEnable(GL_PROGRAM_POINT_SIZE);
		glUniform1f(glGetUniformLocation(r->mark_prog, "size"), 13);
		glDrawArrays(GL_POINTS, 0, (GLsizei)s->mark_count);
	}
}

/* A text box at (x, y) from the top left, blended over the frame. */
static void draw_text(renderer *r, const hud_image *img, int x, int y)
{
	glBindTexture(GL_TEXTURE_2D, r->hud_tex);
	glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
	glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, img->w, img->h, 0, GL_RGBA, GL_UNSIGNED_BYTE,
	             img->rgba);
	glViewport(x, r->h - y - img->h, img->w, img->h);
	glUseProgram(r->hud_prog);
	glUniform1i(glGetUniformLocation(r->hud_prog, "text"), 0);
	glEnable(GL_BLEND);
	glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
	glBindVertexArray(r->empty_vao);
	glDrawArrays(GL_TRIANGLES, 0, 3);
	glDisable(GL_BLEND);
	glViewport(0, 0, r->w, r->h);
}

void render(renderer *r, const render_scene *s)
{
	double t = 1e3 * glfwGetTime();
	float vp[16];
	camera_matrix(&r->cam, vp);
	glEnable(GL_DEPTH_TEST);
	/* the light's depth: of every caster, or of the named ones and,
	 * apart, of the others (a per-object shadow edit) */
	const int split = s->shadow_objects != 0;
	glUseProgram(r->depth_prog);
	glUniformMatrix4fv(glGetUniformLocation(r->depth_prog, "vp"), 1, GL_FALSE, r->light_vp);
	glUniform1ui(glGetUniformLocation(r->depth_prog, "named_lo"),
	             (GLuint)(s->shadow_objects & 0xffffffffu));
	glUniform1ui(glGetUniformLocation(r->depth_prog, "named_hi"),
	             (GLuint)(s->shadow_objects >> 32));
	glBindVertexArray(r->vao);
	glViewport(0, 0, SHADOW_SIZE, SHADOW_SIZE);
	for (int pass = 0; pass < (split ? 2 : 1); pass++) {
		glBindFramebuffer(GL_FRAMEBUFFER, pass ? r->rest_fbo : r->shadow_fbo);
		glClear(GL_DEPTH_BUFFER_BIT);
		glUniform1i(glGetUniformLocation(r->depth_prog, "keep"), split ? 1 - pass : -1);
		glDrawArrays(GL_TRIANGLES, 0, (GLsizei)r->vertex_count);
	}
	/* the surfaces the camera sees */
	glBindFramebuffer(GL_FRAMEBUFFER, r->surface_fbo);
	glViewport(0, 0, r->w, r->h);
	glClearColor(0, 0, 0, 0);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	glUseProgram(r->surface_prog);
	glUniformMatrix4fv(glGetUniformLocation(r->surface_prog, "vp"), 1, GL_FALSE, vp);
	glDrawArrays(GL_TRIANGLES, 0, (GLsizei)r->vertex_count);
	r->stage_ms[0] = mark(r, &t);
	int want_texture = s->show_texture || (s->show_lines && s->lines_of_texture);
	if (r->gpu && gpu_map_passes(r, s, want_texture))
		r->gpu = 0;
	if (r->gpu) {
		r->stage_ms[1] = 0;
	} else {
		glReadBuffer(GL_COLOR_ATTACHMENT0);
		glReadPixels(0, 0, r->w, r->h, GL_RGBA, GL_FLOAT, r->pos);
		glReadBuffer(GL_COLOR_ATTACHMENT1);
		glReadPixels(0, 0, r->w, r->h, GL_RGBA, GL_FLOAT, r->nrm);
		r->stage_ms[1] = mark(r, &t);
		/* where each pixel takes its shadow and its texture from */
		const float far = (float)(2 * r->bias);
		screen_map_eval(&r->sm, s->shadow, r->pos, r->nrm, block_size(r, s->shadow), far,
		                r->x, r->q);
		lift(r);
		upload(r->src_tex, r->w, r->h, r->src);
		if (want_texture) {
			screen_map_eval(&r->sm, s->texture, r->pos, r->nrm,
			                block_size(r, s->texture), far, r->x, r->q);
			upload(r->texture_src_tex, r->w, r->h, r->x);
		}
	}
	r->stage_ms[2] = mark(r, &t);
	/* shading */
	glDisable(GL_DEPTH_TEST);
	glBindFramebuffer(GL_FRAMEBUFFER, r->final_fbo);
	GLuint p = r->shade_prog;
	glUseProgram(p);
	const GLuint tex[6] = {r->pos_tex,         r->nrm_tex,    r->src_tex,
	                       r->texture_src_tex, r->shadow_tex, r->rest_tex};
	const char *names[6] = {"pos", "nrm", "src", "tsrc", "depth", "depth_rest"};
	for (int i = 0; i < 6; i++) {
		glActiveTexture(GL_TEXTURE0 + (GLenum)i);
		glBindTexture(GL_TEXTURE_2D, tex[i]);
		glUniform1i(glGetUniformLocation(p, names[i]), i);
	}
	glActiveTexture(GL_TEXTURE0);
	glUniformMatrix4fv(glGetUniformLocation(p, "light_vp"), 1, GL_FALSE, r->light_vp);
	glUniform3f(glGetUniformLocation(p, "light"), (float)r->light[0], (float)r->light[1],
	            (float)r->light[2]);
	glUniform3f(glGetUniformLocation(p, "eye"), (float)r->cam.eye[0], (float)r->cam.eye[1],
	            (float)r->cam.eye[2]);
	glUniform1i(glGetUniformLocation(p, "show_texture"), s->show_texture);
	glUniform1i(glGetUniformLocation(p, "show_lines"), s->show_lines);
	glUniform1i(glGetUniformLocation(p, "lines_of_texture"), s->lines_of_texture);
	glUniform1i(glGetUniformLocation(p, "has_region"), s->has_region);
	glUniform4f(glGetUniformLocation(p, "region"), s->region_centre[0], s->region_centre[1],
	            s->region_centre[2], s->region_radius);
	glUniform1f(glGetUniformLocation(p, "cell"), (float)r->cell);
	glUniform1i(glGetUniformLocation(p, "split"), split);
	glUniform1f(glGetUniformLocation(p, "bias"), (float)r->bias);
	glBindVertexArray(r->empty_vao);
	glDrawArrays(GL_TRIANGLES, 0, 3);
	draw_marks(r, s, vp);
	if (s->hud)
		draw_text(r, s->hud, 8, 8);
	if (s->help) {
		/* centred, below the HUD where the frame leaves room */
		int top = (r->h - s->help->h) / 2, below = s->hud ? 8 + s->hud->h + 8 : 0;
		if (top < below && below + s->help->h <= r->h)
			top = below;
		draw_text(r, s->help, (r->w - s->help->w) / 2, top);
	}
	/* onto the window */
	glBindFramebuffer(GL_READ_FRAMEBUFFER, r->final_fbo);
	glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
	int ow = r->window_w > 0 ? r->window_w : r->w, oh = r->window_h > 0 ? r->window_h : r->h;
	glBlitFramebuffer(0, 0, r->w, r->h, 0, 0, ow, oh, GL_COLOR_BUFFER_BIT,
	                  ow == r->w && oh == r->h ? GL_NEAREST : GL_LINEAR);
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	r->stage_ms[3] = mark(r, &t);
}

int screenshot(const renderer *r, const char *path)
{
	size_t row = 3 * (size_t)r->w;
	unsigned char *rgb = malloc(row * (size_t)r->h), *flip = malloc(row * (size_t)r->h);
	if (!rgb || !flip) {
		free(rgb);
		free(flip);
		return -1;
	}
	glBindFramebuffer(GL_READ_FRAMEBUFFER, r->final_fbo);
	glPixelStorei(GL_PACK_ALIGNMENT, 1);
	glReadPixels(0, 0, r->w, r->h, GL_RGB, GL_UNSIGNED_BYTE, rgb);
	for (int y = 0; y < r->h; y++)
		memcpy(flip + row * (size_t)y, rgb + row * (size_t)(r->h - 1 - y), row);
	drape_error e;
	int rc = drape_png_write(path, flip, r->w, r->h, &e) ? -1 : 0;
	if (rc)
		fprintf(stderr, "drape-preview: %s\n", e.message);
	free(rgb);
	free(flip);
	return rc;
}
