/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview: the GL companion (work in progress).  It renders the
 * meshes lit by a point light with a shadow map, the shadow remapped per
 * pixel through the edit's inverse map; a left drag on a surface drags a
 * shadow (the solve follows each move, warm-started); Ctrl+Z / Ctrl+Shift+Z
 * undo and redo, Ctrl+S saves.  --script replays the same events.
 *
 * Per pixel, the map is evaluated on the CPU from a read-back buffer of
 * surface positions (drape_map_eval_batch, tabulated), and the shading
 * pass looks the light's shadow map up at x = g^-1(y) instead of y.
 */
#include "drape.h"
#include "editor.h"
#include "mesh.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHADOW_SIZE 2048

typedef struct options {
	const char *bake, *edits, *screenshot, *script;
	const char **meshes;
	int mesh_count, width, height, exit_after;
	double light[3], camera[7];
	int has_light, has_camera, stats;
} options;

typedef struct scene {
	float *vertices; /* 7 per vertex: position, normal, object; 3 per triangle */
	size_t vertex_count;
	double lo[3], hi[3];
	drape_bake *bake;
	editor ed;
} scene;

static void usage(FILE *f)
{
	fprintf(f,
	        "usage: drape-preview [options] scene.vdb MESH...\n"
	        "  --edits FILE      the drape { } file to show, edit and save "
	        "(default\n"
	        "                    edits.drape; its first shadow block)\n"
	        "  --light X,Y,Z     the point light (default: above the scene)\n"
	        "  --camera LX,LY,LZ,AX,AY,AZ,ANGLE\n"
	        "                    location, look_at and horizontal angle, as "
	        "POV-Ray's\n"
	        "  --size WxH        the frame (default 1280x720)\n"
	        "  --script FILE     replay events: press X Y, move X Y, release "
	        "X Y,\n"
	        "                    key ctrl+z | ctrl+shift+z | ctrl+s, "
	        "screenshot PNG\n"
	        "  --screenshot PNG  write the first frame as a PNG\n"
	        "  --exit            quit after the first frame (and the script)\n"
	        "  --stats           print each frame's time by stage\n"
	        "mouse: left drag on a surface drags a shadow; keys: Ctrl+Z undo,\n"
	        "Ctrl+Shift+Z redo, Ctrl+S save (the old file kept as FILE.bak)\n");
}

static int parse_args(int argc, char **argv, options *o)
{
	memset(o, 0, sizeof *o);
	o->width = 1280;
	o->height = 720;
	o->meshes = calloc((size_t)argc, sizeof *o->meshes);
	if (!o->meshes)
		return -1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
			usage(stdout);
			exit(0);
		} else if (!strcmp(a, "--edits") && i + 1 < argc) {
			o->edits = argv[++i];
		} else if (!strcmp(a, "--screenshot") && i + 1 < argc) {
			o->screenshot = argv[++i];
		} else if (!strcmp(a, "--script") && i + 1 < argc) {
			o->script = argv[++i];
		} else if (!strcmp(a, "--camera") && i + 1 < argc) {
			double *c = o->camera;
			if (sscanf(argv[++i], "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &c[0], &c[1],
			           &c[2], &c[3], &c[4], &c[5], &c[6]) != 7 ||
			    !(c[6] > 0 && c[6] < 180))
				return -1;
			o->has_camera = 1;
		} else if (!strcmp(a, "--stats")) {
			o->stats = 1;
		} else if (!strcmp(a, "--exit")) {
			o->exit_after = 1;
		} else if (!strcmp(a, "--light") && i + 1 < argc) {
			if (sscanf(argv[++i], "%lf,%lf,%lf", &o->light[0],
			           &o->light[1], &o->light[2]) != 3)
				return -1;
			o->has_light = 1;
		} else if (!strcmp(a, "--size") && i + 1 < argc) {
			if (sscanf(argv[++i], "%dx%d", &o->width, &o->height) != 2 ||
			    o->width < 16 || o->height < 16 || o->width > 8192 ||
			    o->height > 8192)
				return -1;
		} else if (a[0] == '-') {
			return -1;
		} else if (!o->bake) {
			o->bake = a;
		} else {
			o->meshes[o->mesh_count++] = a;
		}
	}
	if (!o->edits)
		o->edits = "edits.drape";
	return o->bake && o->mesh_count ? 0 : -1;
}

/* The meshes as flat-shaded triangles. */
static int load_meshes(const options *o, scene *s)
{
	mesh m;
	mesh_init(&m);
	drape_error e;
	for (int i = 0; i < o->mesh_count; i++)
		if (mesh_read_file(&m, o->meshes[i], (uint32_t)i, NULL, &e)) {
			fprintf(stderr, "drape-preview: %s\n", e.message);
			mesh_free(&m);
			return -1;
		}
	s->vertex_count = 3 * m.triangle_count;
	s->vertices = malloc(7 * s->vertex_count * sizeof *s->vertices);
	if (!s->vertices) {
		mesh_free(&m);
		return -1;
	}
	for (int a = 0; a < 3; a++) {
		s->lo[a] = INFINITY;
		s->hi[a] = -INFINITY;
	}
	for (size_t t = 0; t < m.triangle_count; t++) {
		double n[3];
		mesh_triangle_cross(&m, t, n);
		double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
		for (int c = 0; c < 3; c++) {
			const double *p = m.xyz + 3 * m.tri[3 * t + c];
			float *v = s->vertices + 7 * (3 * t + c);
			v[6] = (float)m.object[t];
			for (int a = 0; a < 3; a++) {
				v[a] = (float)p[a];
				v[3 + a] = len > 0 ? (float)(n[a] / len) : 0;
				s->lo[a] = p[a] < s->lo[a] ? p[a] : s->lo[a];
				s->hi[a] = p[a] > s->hi[a] ? p[a] : s->hi[a];
			}
		}
	}
	mesh_free(&m);
	return 0;
}

static int load_edits(const options *o, scene *s)
{
	drape_error e;
	if (drape_bake_read(o->bake, &s->bake, &e) ||
	    editor_open(&s->ed, s->bake, o->bake, o->edits, &e)) {
		if (e.line)
			fprintf(stderr, "%s:%d:%d: %s\n", e.file[0] ? e.file : o->edits,
			        e.line, e.column, e.message);
		else
			fprintf(stderr, "drape-preview: %s\n", e.message);
		return -1;
	}
	return 0;
}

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

typedef struct renderer {
	int w, h;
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

static int renderer_init(renderer *r, const scene *s, const options *o)
{
	r->w = o->width;
	r->h = o->height;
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
		c[a] = 0.5 * (s->lo[a] + s->hi[a]);
		ext = fmax(ext, s->hi[a] - s->lo[a]);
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
	drape_bake_summary sum;
	drape_bake_summarize(s->bake, &sum);
	r->bias = 2 * sum.voxel_size;

	glGenVertexArrays(1, &r->vao);
	glBindVertexArray(r->vao);
	glGenBuffers(1, &r->vbo);
	glBindBuffer(GL_ARRAY_BUFFER, r->vbo);
	glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(7 * s->vertex_count * sizeof(float)),
	             s->vertices, GL_STATIC_DRAW);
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

static void render(renderer *r, const scene *s)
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
	glDrawArrays(GL_TRIANGLES, 0, (GLsizei)s->vertex_count);
	/* the surfaces the camera sees */
	glBindFramebuffer(GL_FRAMEBUFFER, r->surface_fbo);
	glViewport(0, 0, r->w, r->h);
	glClearColor(0, 0, 0, 0);
	glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
	glUseProgram(r->surface_prog);
	glUniformMatrix4fv(glGetUniformLocation(r->surface_prog, "vp"), 1, GL_FALSE, r->camera_vp);
	glDrawArrays(GL_TRIANGLES, 0, (GLsizei)s->vertex_count);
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
	const drape_map *map = s->ed.map;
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

static int screenshot(const renderer *r, const char *path)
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

/* ---- interaction: the same for the mouse and for a script ------------- */

typedef struct app {
	options o;
	scene s;
	renderer r;
	GLFWwindow *win;
	int pressed, redraw, close_asked;
	double frame_ms;
} app;

/* The surface point under window pixel (x, y), from the last frame. */
static int pick(const app *a, double x, double y, double p[3])
{
	int col = (int)x, row = a->r.h - 1 - (int)y;
	if (col < 0 || row < 0 || col >= a->r.w || row >= a->r.h)
		return 0;
	const float *v = a->r.pos + 4 * ((size_t)row * (size_t)a->r.w + (size_t)col);
	if (v[3] == 0)
		return 0;
	for (int k = 0; k < 3; k++)
		p[k] = v[k];
	return 1;
}

static void report(const drape_error *e)
{
	fprintf(stderr, "drape-preview: %s\n", e->message);
}

static void on_press(app *a, double x, double y)
{
	double p[3];
	drape_error e;
	if (!pick(a, x, y, p))
		return;
	a->pressed = 1;
	if (editor_add_drag(&a->s.ed, p, p, &e))
		report(&e);
	a->redraw = 1;
}

static void on_move(app *a, double x, double y)
{
	double p[3];
	drape_error e;
	if (!a->pressed || !pick(a, x, y, p))
		return;
	if (editor_move_target(&a->s.ed, p, &e))
		report(&e);
	a->redraw = 1;
}

static void on_release(app *a)
{
	a->pressed = 0;
	editor_end_drag(&a->s.ed);
}

static void on_key(app *a, const char *key)
{
	drape_error e;
	drape_status st = DRAPE_OK;
	if (!strcmp(key, "ctrl+z"))
		st = editor_undo(&a->s.ed, &e);
	else if (!strcmp(key, "ctrl+shift+z"))
		st = editor_redo(&a->s.ed, &e);
	else if (!strcmp(key, "ctrl+s")) {
		st = editor_save(&a->s.ed, &e);
		if (!st)
			fprintf(stderr, "drape-preview: saved %s\n", a->s.ed.path);
	}
	if (st)
		report(&e);
	a->redraw = 1;
}

static void frame(app *a)
{
	double t0 = glfwGetTime();
	render(&a->r, &a->s);
	glFinish();
	a->frame_ms = 1e3 * (glfwGetTime() - t0);
	glfwSwapBuffers(a->win);
	char title[200];
	snprintf(title, sizeof title,
	         "drape-preview  %s%s  shadow  %zu drags  frame %.0f ms  solve %.0f ms",
	         a->s.ed.path, a->s.ed.dirty ? " (unsaved)" : "",
	         drape_edit_constraint_count(drape_edit_list_get(a->s.ed.list, a->s.ed.index)),
	         a->frame_ms, a->s.ed.solve_ms);
	glfwSetWindowTitle(a->win, title);
	if (a->o.stats)
		printf("frame %.1f ms: passes %.1f, read-back %.1f, map %.1f, "
		       "shading %.1f; solve %.1f ms\n",
		       a->frame_ms, a->r.stage_ms[0], a->r.stage_ms[1], a->r.stage_ms[2],
		       a->r.stage_ms[3], a->s.ed.solve_ms);
	a->redraw = 0;
}

/* Replays a script; each event sees the frame of the ones before it. */
static int run_script(app *a, const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f) {
		fprintf(stderr, "drape-preview: cannot read %s\n", path);
		return -1;
	}
	char line[4200], word[32], arg[4096];
	int n = 0, rc = 0;
	while (!rc && fgets(line, sizeof line, f)) {
		n++;
		double x, y;
		if (line[0] == '#' || sscanf(line, "%31s", word) != 1)
			continue;
		if (a->redraw)
			frame(a);
		if (!strcmp(word, "press") && sscanf(line, "%*s %lf %lf", &x, &y) == 2)
			on_press(a, x, y);
		else if (!strcmp(word, "move") && sscanf(line, "%*s %lf %lf", &x, &y) == 2)
			on_move(a, x, y);
		else if (!strcmp(word, "release"))
			on_release(a);
		else if (!strcmp(word, "key") && sscanf(line, "%*s %4095s", arg) == 1)
			on_key(a, arg);
		else if (!strcmp(word, "screenshot") && sscanf(line, "%*s %4095s", arg) == 1) {
			frame(a);
			rc = screenshot(&a->r, arg);
		} else {
			fprintf(stderr, "%s:%d: cannot read this event: %s", path, n, line);
			rc = -1;
		}
	}
	fclose(f);
	if (!rc && a->redraw)
		frame(a);
	return rc;
}

static void mouse_button(GLFWwindow *w, int button, int action, int mods)
{
	app *a = glfwGetWindowUserPointer(w);
	(void)mods;
	if (button != GLFW_MOUSE_BUTTON_LEFT)
		return;
	double x, y;
	glfwGetCursorPos(w, &x, &y);
	if (action == GLFW_PRESS)
		on_press(a, x, y);
	else
		on_release(a);
}

static void cursor(GLFWwindow *w, double x, double y)
{
	on_move(glfwGetWindowUserPointer(w), x, y);
}

static void key(GLFWwindow *w, int k, int scancode, int action, int mods)
{
	app *a = glfwGetWindowUserPointer(w);
	(void)scancode;
	if (action != GLFW_PRESS || !(mods & GLFW_MOD_CONTROL))
		return;
	if (k == GLFW_KEY_Z)
		on_key(a, mods & GLFW_MOD_SHIFT ? "ctrl+shift+z" : "ctrl+z");
	else if (k == GLFW_KEY_S)
		on_key(a, "ctrl+s");
}

/* Closing with unsaved edits asks once, in the title: close again to
 * discard them. */
static void close_request(GLFWwindow *w)
{
	app *a = glfwGetWindowUserPointer(w);
	if (a->s.ed.dirty && !a->close_asked) {
		a->close_asked = 1;
		glfwSetWindowShouldClose(w, GLFW_FALSE);
		glfwSetWindowTitle(w, "drape-preview: unsaved edits - Ctrl+S saves, "
		                      "closing again discards them");
	}
}

int main(int argc, char **argv)
{
	static app a;
	if (parse_args(argc, argv, &a.o)) {
		usage(stderr);
		return 1;
	}
	if (load_meshes(&a.o, &a.s) || load_edits(&a.o, &a.s))
		return 1;
	if (!glfwInit()) {
		fprintf(stderr, "drape-preview: no display (GLFW could not start)\n");
		return 1;
	}
	glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
	glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
	glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
	glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
	glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
	a.win = glfwCreateWindow(a.o.width, a.o.height, "drape-preview", NULL, NULL);
	if (!a.win) {
		fprintf(stderr, "drape-preview: cannot open an OpenGL 3.3 window\n");
		glfwTerminate();
		return 1;
	}
	glfwMakeContextCurrent(a.win);
	glfwSetWindowUserPointer(a.win, &a);
	glfwSetMouseButtonCallback(a.win, mouse_button);
	glfwSetCursorPosCallback(a.win, cursor);
	glfwSetKeyCallback(a.win, key);
	glfwSetWindowCloseCallback(a.win, close_request);
	int rc = 0;
	a.r.timed = a.o.stats;
	if (renderer_init(&a.r, &a.s, &a.o)) {
		fprintf(stderr, "drape-preview: OpenGL set-up failed\n");
		rc = 1;
	}
	if (!rc && a.o.stats)
		printf("renderer %s\n", (const char *)glGetString(GL_RENDERER));
	if (!rc) {
		frame(&a);
		if (a.o.screenshot && screenshot(&a.r, a.o.screenshot))
			rc = 1;
	}
	if (!rc && a.o.script && run_script(&a, a.o.script))
		rc = 1;
	while (!rc && !a.o.exit_after && !glfwWindowShouldClose(a.win)) {
		if (a.redraw)
			frame(&a);
		glfwWaitEvents();
	}
	if (a.s.ed.dirty && a.o.exit_after)
		fprintf(stderr, "drape-preview: quitting with unsaved edits (the script "
		                "did not save them)\n");
	glfwDestroyWindow(a.win);
	glfwTerminate();
	editor_close(&a.s.ed);
	drape_bake_free(a.s.bake);
	return rc;
}
