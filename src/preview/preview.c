/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview: the GL companion (work in progress).  This first slice
 * renders the meshes lit by a point light with a shadow map, the edits'
 * shadow component remapped per pixel through the inverse map, and can
 * write the frame as a PNG (--screenshot) and quit (--exit).
 *
 * Per pixel, the map is evaluated on the CPU from a read-back buffer of
 * surface positions (drape_map_eval_batch, tabulated), and the shading
 * pass looks the light's shadow map up at x = g^-1(y) instead of y.
 */
#include "drape.h"
#include "mesh.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHADOW_SIZE 2048

typedef struct options {
	const char *bake, *edits, *screenshot;
	const char **meshes;
	int mesh_count, width, height, exit_after;
	double light[3];
	int has_light;
} options;

typedef struct scene {
	float *vertices; /* 6 per vertex: position, normal; 3 per triangle */
	size_t vertex_count;
	double lo[3], hi[3];
	drape_bake *bake;
	drape_map *map; /* the shadow edit's, or NULL */
} scene;

static void usage(FILE *f)
{
	fprintf(f,
	        "usage: drape-preview [options] scene.vdb MESH...\n"
	        "  --edits FILE      the drape { } blocks to show (the first "
	        "shadow edit)\n"
	        "  --light X,Y,Z     the point light (default: above the scene)\n"
	        "  --size WxH        the frame (default 1280x720)\n"
	        "  --screenshot PNG  write the first frame as a PNG\n"
	        "  --exit            quit after the first frame\n");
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
	s->vertices = malloc(6 * s->vertex_count * sizeof *s->vertices);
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
			float *v = s->vertices + 6 * (3 * t + c);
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

static char *read_text(const char *path, size_t *size)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	char *text = NULL;
	size_t cap = 0, n = 0, got;
	do {
		if (n + 4096 > cap) {
			char *t = realloc(text, cap = 2 * cap + 4096);
			if (!t) {
				free(text);
				fclose(f);
				return NULL;
			}
			text = t;
		}
		got = fread(text + n, 1, 4096, f);
		n += got;
	} while (got);
	fclose(f);
	*size = n;
	return text;
}

/* The first edit that moves shadows, solved, as a tabulated map. */
static int load_edits(const options *o, scene *s)
{
	drape_error e;
	if (drape_bake_read(o->bake, &s->bake, &e)) {
		fprintf(stderr, "drape-preview: %s\n", e.message);
		return -1;
	}
	if (!o->edits)
		return 0;
	size_t size;
	char *text = read_text(o->edits, &size);
	if (!text) {
		fprintf(stderr, "drape-preview: cannot read %s\n", o->edits);
		return -1;
	}
	drape_edit_list *list = NULL;
	drape_solver *sv = NULL;
	drape_solution *sol = NULL;
	int rc = -1;
	if (drape_edits_parse(text, size, o->edits, &list, &e) ||
	    drape_solver_new(s->bake, 0, &sv, &e))
		goto done;
	for (size_t i = 0; i < drape_edit_list_count(list); i++) {
		drape_edit *ed = drape_edit_list_get(list, i);
		if (!(drape_edit_components(ed) & DRAPE_SHADOW))
			continue;
		drape_solve_options so;
		drape_solve_options_init(&so);
		drape_map_options mo;
		drape_map_options_init(&mo);
		mo.tabulate = 1;
		if (drape_solve(sv, ed, o->edits, NULL, &so, &sol, NULL, &e) ||
		    drape_map_new(s->bake, sol, &mo, &s->map, &e))
			goto done;
		break;
	}
	rc = 0;
done:
	if (rc)
		fprintf(stderr, "%s:%d:%d: %s\n", e.file[0] ? e.file : o->edits,
		        e.line, e.column, e.message);
	/* the map keeps pointing into the solution: it lives as long */
	(void)sol;
	drape_solver_free(sv);
	drape_edit_list_free(list);
	free(text);
	return rc;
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
	s[0] = f[1] * u[2] - f[2] * u[1];
	s[1] = f[2] * u[0] - f[0] * u[2];
	s[2] = f[0] * u[1] - f[1] * u[0];
	double ls = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
	for (int a = 0; a < 3; a++)
		s[a] /= ls;
	t[0] = s[1] * f[2] - s[2] * f[1];
	t[1] = s[2] * f[0] - s[0] * f[2];
	t[2] = s[0] * f[1] - s[1] * f[0];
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
    "uniform mat4 vp;\n"
    "out vec3 wp; out vec3 wn;\n"
    "void main() { wp = p; wn = n; gl_Position = vp * vec4(p, 1); }\n";
static const char *surface_fs =
    "#version 330 core\n"
    "in vec3 wp; in vec3 wn;\n"
    "layout(location = 0) out vec4 pos;\n"
    "layout(location = 1) out vec4 nrm;\n"
    "void main() { pos = vec4(wp, 1); nrm = vec4(normalize(wn), 0); }\n";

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
    "  vec3 n = normalize(texture(nrm, uv).xyz);\n"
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
    "  vec3 albedo = vec3(0.82, 0.8, 0.76);\n"
    "  colour = vec4(albedo * (0.22 + 0.78 * diffuse * lit), 1);\n"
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
	r->eye[0] = c[0] + 0.55 * ext;
	r->eye[1] = c[1] + 0.75 * ext;
	r->eye[2] = c[2] - 1.1 * ext;
	for (int a = 0; a < 3; a++)
		r->light[a] = o->has_light ? o->light[a] : c[a];
	if (!o->has_light) {
		r->light[1] += 1.2 * ext;
		r->light[2] -= 0.8 * ext;
	}
	float view[16], proj[16];
	look_at(r->eye, c, view);
	perspective(50 * 3.14159265358979323846 / 180, (double)r->w / r->h, 0.01 * ext, 10 * ext, proj);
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
	glBufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(6 * s->vertex_count * sizeof(float)),
	             s->vertices, GL_STATIC_DRAW);
	glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (void *)0);
	glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
	                      (void *)(3 * sizeof(float)));
	glEnableVertexAttribArray(0);
	glEnableVertexAttribArray(1);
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

static void render(renderer *r, const scene *s)
{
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
	if (s->map)
		drape_map_eval_batch(s->map, n, r->sx, r->sy, r->sz, r->sx, r->sy, r->sz, r->q, 0);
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
		if (s->map) {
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

int main(int argc, char **argv)
{
	options o;
	if (parse_args(argc, argv, &o)) {
		usage(stderr);
		return 1;
	}
	scene s;
	memset(&s, 0, sizeof s);
	if (load_meshes(&o, &s) || load_edits(&o, &s))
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
	GLFWwindow *win = glfwCreateWindow(o.width, o.height, "drape-preview", NULL, NULL);
	if (!win) {
		fprintf(stderr, "drape-preview: cannot open an OpenGL 3.3 window\n");
		glfwTerminate();
		return 1;
	}
	glfwMakeContextCurrent(win);
	renderer r;
	memset(&r, 0, sizeof r);
	int rc = 0;
	if (renderer_init(&r, &s, &o)) {
		fprintf(stderr, "drape-preview: OpenGL set-up failed\n");
		rc = 1;
	}
	int first = 1;
	while (!rc && !glfwWindowShouldClose(win)) {
		render(&r, &s);
		glfwSwapBuffers(win);
		if (first && o.screenshot && screenshot(&r, o.screenshot))
			rc = 1;
		first = 0;
		if (o.exit_after)
			break;
		glfwWaitEvents();
	}
	glfwDestroyWindow(win);
	glfwTerminate();
	return rc;
}
