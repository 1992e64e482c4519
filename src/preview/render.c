/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-preview's frame (render.h). */
#include "render.h"

#include <GLFW/glfw3.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHADOW_SIZE 2048

/* ---- matrices (column-major, as GL takes them) --------------------------- */

static void look_at(const double eye[3], const double at[3], float m[16])
{
	double f[3], u[3] = {0, 1, 0}, s[3], t[3];
	for (int a = 0; a < 3; a++)
		f[a] = at[a] - eye[a];
	double lf = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
	for (int a = 0; a < 3; a++)
		f[a] /= lf;
	if (fabs(f[1]) > 0.99) {
		u[1] = 0;
		u[2] = 1;
	}
	/* POV-Ray's handedness: right = sky x direction, so that the preview
	 * shows what povray-drape renders from the same camera */
	s[0] = u[1] * f[2] - u[2] * f[1];
	s[1] = u[2] * f[0] - u[0] * f[2];
	s[2] = u[0] * f[1] - u[1] * f[0];
	double ls = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
	for (int a = 0; a < 3; a++)
		s[a] /= ls;
	t[0] = f[1] * s[2] - f[2] * s[1];
	t[1] = f[2] * s[0] - f[0] * s[2];
	t[2] = f[0] * s[1] - f[1] * s[0];
	memset(m, 0, 16 * sizeof *m);
	for (int a = 0; a < 3; a++) {
		m[4 * a + 0] = (float)s[a];
		m[4 * a + 1] = (float)t[a];
		m[4 * a + 2] = (float)-f[a];
	}
	m[12] = (float)-(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
	m[13] = (float)-(t[0] * eye[0] + t[1] * eye[1] + t[2] * eye[2]);
	m[14] = (float)(f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
	m[15] = 1;
}

static void perspective(double fovy, double aspect, double znear, double zfar,
                        float m[16])
{
	double f = 1 / tan(fovy / 2);
	memset(m, 0, 16 * sizeof *m);
	m[0] = (float)(f / aspect);
	m[5] = (float)f;
	m[10] = (float)((zfar + znear) / (znear - zfar));
	m[11] = -1;
	m[14] = (float)(2 * zfar * znear / (znear - zfar));
}

static void multiply(const float a[16], const float b[16], float out[16])
{
	for (int c = 0; c < 4; c++)
		for (int r = 0; r < 4; r++) {
			float v = 0;
			for (int k = 0; k < 4; k++)
				v += a[4 * k + r] * b[4 * c + k];
			out[4 * c + r] = v;
		}
}

/* ---- shaders --------------------------------------------------------------- */

static const char *depth_vs =
    "#version 330 core\n"
    "layout(location = 0) in vec3 p;\n"
    "uniform mat4 vp;\n"
    "void main() { gl_Position = vp * vec4(p, 1); }\n";
static const char *depth_fs =
    "#version 330 core\n"
    "void main() {}\n";

/* the surface buffer: world position (w = 1 on a surface) and normal */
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
    "void main() { pos = vec4(wp, 1); nrm = vec4(normalize(wn), obj); }\n";

/* shading: diffuse at y, the shadow looked up at x (the remapped point) */
static const char *shade_vs =
    "#version 330 core\n"
    "out vec2 uv;\n"
    "void main() {\n"
    "  vec2 c = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);\n"
    "  uv = c; gl_Position = vec4(2 * c - 1, 0, 1);\n"
    "}\n";
static const char *shade_fs =
    "#version 330 core\n"
    "in vec2 uv;\n"
    "uniform sampler2D pos, nrm, src;\n"
    "uniform sampler2DShadow depth;\n"
    "uniform mat4 light_vp;\n"
    "uniform vec3 light, eye;\n"

    "out vec4 colour;\n"
    "void main() {\n"
    "  vec4 y = texture(pos, uv);\n"
    "  if (y.w == 0) { colour = vec4(0.62, 0.68, 0.78, 1); return; }\n"
    "  vec4 nm = texture(nrm, uv);\n"
    "  vec3 n = normalize(nm.xyz);\n"
    "  if (dot(n, eye - y.xyz) < 0) n = -n;\n"
    "  vec3 x = texture(src, uv).xyz;\n"
    "  vec3 l = normalize(light - y.xyz);\n"
    "  float diffuse = max(dot(n, l), 0);\n"
    "  vec4 ls = light_vp * vec4(x, 1);\n"
    "  vec3 sc = ls.xyz / ls.w * 0.5 + 0.5;\n"
    "  float lit = 0;\n"
    "  for (int i = -1; i <= 1; i++) for (int j = -1; j <= 1; j++)\n"
    "    lit += texture(depth, vec3(sc.xy + vec2(i, j) / 2048.0, sc.z));\n"
    "  lit /= 9;\n"
    "  /* the first mesh (the receiver) light grey, the others warm */\n"
    "  vec3 albedo = nm.w < 0.5 ? vec3(0.82, 0.8, 0.76) : vec3(0.75, 0.3, 0.18);\n"
    "  colour = vec4(pow(albedo * (0.22 + 0.78 * diffuse * lit), vec3(1 / 2.2)), 1);\n"
    "}\n";

static GLuint compile(GLenum kind, const char *text)
{
	GLuint s = glCreateShader(kind);
	glShaderSource(s, 1, &text, NULL);
	glCompileShader(s);
	GLint ok;
	glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
	if (!ok) {
		char log[2000];
		glGetShaderInfoLog(s, sizeof log, NULL, log);
		fprintf(stderr, "drape-preview: shader: %s\n", log);
	}
	return s;
}

static GLuint program(const char *vs, const char *fs)
{
	GLuint p = glCreateProgram();
	GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
	glAttachShader(p, v);
	glAttachShader(p, f);
	glLinkProgram(p);
	glDeleteShader(v);
	glDeleteShader(f);
	return p;
}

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

/* ---- the frame ----------------------------------------------------------- */


int renderer_init(renderer *r, const float *vertices, size_t vertex_count,
                  const double lo[3], const double hi[3], double voxel,
                  const render_view *o)
{
	r->w = o->width;
	r->h = o->height;
	r->vertex_count = vertex_count;
	size_t n = (size_t)r->w * (size_t)r->h;
	r->pos = malloc(4 * n * sizeof *r->pos);
	r->nrm = malloc(4 * n * sizeof *r->nrm);
	r->sx = malloc(3 * n * sizeof *r->sx);
	r->q = malloc(4 * n * sizeof *r->q);
	r->src = malloc(3 * n * sizeof *r->src);
	if (!r->pos || !r->nrm || !r->sx || !r->q || !r->src)
		return -1;
	r->sy = r->sx + n;
	r->sz = r->sx + 2 * n;
	double c[3], ext = 0;
	for (int a = 0; a < 3; a++) {
		c[a] = 0.5 * (lo[a] + hi[a]);
		ext = fmax(ext, hi[a] - lo[a]);
	}
	/* the camera: in front of the scene, a little above, looking at it */
	double at[3], hfov = 60;
	for (int a = 0; a < 3; a++) {
		r->eye[a] = o->has_camera ? o->camera[a] : c[a];
		at[a] = o->has_camera ? o->camera[3 + a] : c[a];
	}
	if (o->has_camera) {
		hfov = o->camera[6];
	} else {
		r->eye[0] += 0.55 * ext;
		r->eye[1] += 0.75 * ext;
		r->eye[2] -= 1.1 * ext;
	}
	for (int a = 0; a < 3; a++)
		r->light[a] = o->has_light ? o->light[a] : c[a];
	if (!o->has_light) {
		r->light[1] += 1.2 * ext;
		r->light[2] -= 0.8 * ext;
	}
	float view[16], proj[16];
	look_at(r->eye, at, view);
	double fovy = 2 * atan(tan(hfov * 3.14159265358979323846 / 360) * r->h / r->w);
	perspective(fovy, (double)r->w / r->h, 0.01 * ext, 10 * ext, proj);
	multiply(proj, view, r->camera_vp);
	look_at(r->light, c, view);
	double dl = sqrt((r->light[0] - c[0]) * (r->light[0] - c[0]) +
	                 (r->light[1] - c[1]) * (r->light[1] - c[1]) +
	                 (r->light[2] - c[2]) * (r->light[2] - c[2]));
	double fov = 2 * atan(0.9 * ext / dl);
	perspective(fov, 1, 0.05 * dl, dl + 2 * ext, proj);
	multiply(proj, view, r->light_vp);
	r->bias = 2 * voxel;

	glGenVertexArrays(1, &r->vao);
	glBindVertexArray(r->vao);
	glGenBuffers(1, &r->vbo);
	glBindBuffer(GL_ARRAY_BUFFER, r->vbo);
	glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(7 * vertex_count * sizeof(float)),
	             vertices, GL_STATIC_DRAW);
	glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), (void *)0);
	glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
	                      (void *)(3 * sizeof(float)));
	glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
	                      (void *)(6 * sizeof(float)));
	glEnableVertexAttribArray(0);
	glEnableVertexAttribArray(1);
	glEnableVertexAttribArray(2);
	glGenVertexArrays(1, &r->empty_vao);

	r->depth_prog = program(depth_vs, depth_fs);
	r->surface_prog = program(surface_vs, surface_fs);
	r->shade_prog = program(shade_vs, shade_fs);

	r->shadow_tex = texture2d(GL_DEPTH_COMPONENT24, SHADOW_SIZE, SHADOW_SIZE,
	                          GL_DEPTH_COMPONENT, GL_FLOAT);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
	glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
	glGenFramebuffers(1, &r->shadow_fbo);
	glBindFramebuffer(GL_FRAMEBUFFER, r->shadow_fbo);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r->shadow_tex, 0);
	glDrawBuffer(GL_NONE);
	glReadBuffer(GL_NONE);

	r->pos_tex = texture2d(GL_RGBA32F, r->w, r->h, GL_RGBA, GL_FLOAT);
	r->nrm_tex = texture2d(GL_RGBA16F, r->w, r->h, GL_RGBA, GL_FLOAT);
	r->surface_depth = texture2d(GL_DEPTH_COMPONENT24, r->w, r->h, GL_DEPTH_COMPONENT, GL_FLOAT);
	glGenFramebuffers(1, &r->surface_fbo);
	glBindFramebuffer(GL_FRAMEBUFFER, r->surface_fbo);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->pos_tex, 0);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, r->nrm_tex, 0);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, r->surface_depth, 0);
	const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
	glDrawBuffers(2, bufs);

	r->src_tex = texture2d(GL_RGB32F, r->w, r->h, GL_RGB, GL_FLOAT);
	r->final_tex = texture2d(GL_RGBA8, r->w, r->h, GL_RGBA, GL_UNSIGNED_BYTE);
	glGenFramebuffers(1, &r->final_fbo);
	glBindFramebuffer(GL_FRAMEBUFFER, r->final_fbo);
	glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, r->final_tex, 0);
	glBindFramebuffer(GL_FRAMEBUFFER, 0);
	return glGetError() == GL_NO_ERROR ? 0 : -1;
}

static double mark(const renderer *r, double *t)
{
	if (r->timed)
		glFinish();
	double now = 1e3 * glfwGetTime(), d = now - *t;
	*t = now;
	return d;
}

void render(renderer *r, const drape_map *map)
{
	double t = 1e3 * glfwGetTime();
	glEnable(GL_DEPTH_TEST);
	/* the light's depth */
	glBindFramebuffer(GL_FRAMEBUFFER, r->shadow_fbo);
	glViewport(0, 0, SHADOW_SIZE, SHADOW_SIZE);
	glClear(GL_DEPTH_BUFFER_BIT);
	glUseProgram(r->depth_prog);
	glUniformMatrix4fv(glGetUniformLocation(r->depth_prog, "vp"), 1, GL_FALSE, r->light_vp);
	glBindVertexArray(r->vao);
	glDrawArrays(GL_TRIANGLES, 0, (GLsizei)r->vertex_count);
	/* the surfaces the camera sees */
	glBindFramebuffer(GL_FRAMEBUFFER, r->surface_fbo);
	glViewport(0, 0, r->w, r->h);
	glClearColor(0, 0, 0, 0);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	glUseProgram(r->surface_prog);
	glUniformMatrix4fv(glGetUniformLocation(r->surface_prog, "vp"), 1, GL_FALSE, r->camera_vp);
	glDrawArrays(GL_TRIANGLES, 0, (GLsizei)r->vertex_count);
	r->stage_ms[0] = mark(r, &t);
	/* where each pixel takes its shadow from: the inverse map */
	size_t n = (size_t)r->w * (size_t)r->h;
	glReadBuffer(GL_COLOR_ATTACHMENT0);
	glReadPixels(0, 0, r->w, r->h, GL_RGBA, GL_FLOAT, r->pos);
	for (size_t i = 0; i < n; i++) {
		r->sx[i] = r->pos[4 * i];
		r->sy[i] = r->pos[4 * i + 1];
		r->sz[i] = r->pos[4 * i + 2];
	}
	glReadBuffer(GL_COLOR_ATTACHMENT1);
	glReadPixels(0, 0, r->w, r->h, GL_RGBA, GL_FLOAT, r->nrm);
	r->stage_ms[1] = mark(r, &t);
	if (map)
		drape_map_eval_batch(map, n, r->sx, r->sy, r->sz, r->sx, r->sy, r->sz, r->q, 0);
	/* the shadow is looked up a little off x's surface, along y's normal
	 * (facing the eye) turned into x's frame by the map's rotation */
	for (size_t i = 0; i < n; i++) {
		const float *y = r->pos + 4 * i;
		float nv[3] = {r->nrm[4 * i], r->nrm[4 * i + 1], r->nrm[4 * i + 2]};
		float to_eye = (float)(r->eye[0] - y[0]) * nv[0] + (float)(r->eye[1] - y[1]) * nv[1] +
		               (float)(r->eye[2] - y[2]) * nv[2];
		if (to_eye < 0)
			for (int a = 0; a < 3; a++)
				nv[a] = -nv[a];
		if (map) {
			/* v' = v + 2w (u x v) + 2 u x (u x v), q = (u, w) */
			const float *q = r->q + 4 * i;
			float c[3] = {q[1] * nv[2] - q[2] * nv[1], q[2] * nv[0] - q[0] * nv[2],
			              q[0] * nv[1] - q[1] * nv[0]};
			float cc[3] = {q[1] * c[2] - q[2] * c[1], q[2] * c[0] - q[0] * c[2],
			               q[0] * c[1] - q[1] * c[0]};
			for (int a = 0; a < 3; a++)
				nv[a] += 2 * q[3] * c[a] + 2 * cc[a];
		}
		r->src[3 * i] = r->sx[i] + (float)r->bias * nv[0];
		r->src[3 * i + 1] = r->sy[i] + (float)r->bias * nv[1];
		r->src[3 * i + 2] = r->sz[i] + (float)r->bias * nv[2];
	}
	r->stage_ms[2] = mark(r, &t);
	glBindTexture(GL_TEXTURE_2D, r->src_tex);
	glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, r->w, r->h, GL_RGB, GL_FLOAT, r->src);
	/* shading */
	glDisable(GL_DEPTH_TEST);
	glBindFramebuffer(GL_FRAMEBUFFER, r->final_fbo);
	glUseProgram(r->shade_prog);
	GLuint p = r->shade_prog;
	const GLuint tex[4] = {r->pos_tex, r->nrm_tex, r->src_tex, r->shadow_tex};
	const char *names[4] = {"pos", "nrm", "src", "depth"};
	for (int i = 0; i < 4; i++) {
		glActiveTexture(GL_TEXTURE0 + (GLenum)i);
		glBindTexture(GL_TEXTURE_2D, tex[i]);
		glUniform1i(glGetUniformLocation(p, names[i]), i);
	}
	glActiveTexture(GL_TEXTURE0);
	glUniformMatrix4fv(glGetUniformLocation(p, "light_vp"), 1, GL_FALSE, r->light_vp);
	glUniform3f(glGetUniformLocation(p, "light"), (float)r->light[0], (float)r->light[1], (float)r->light[2]);
	glUniform3f(glGetUniformLocation(p, "eye"), (float)r->eye[0], (float)r->eye[1], (float)r->eye[2]);
	glBindVertexArray(r->empty_vao);
	glDrawArrays(GL_TRIANGLES, 0, 3);
	/* onto the window */
	glBindFramebuffer(GL_READ_FRAMEBUFFER, r->final_fbo);
	glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
	glBlitFramebuffer(0, 0, r->w, r->h, 0, 0, r->w, r->h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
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

