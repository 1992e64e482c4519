/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The inverse map on the GPU (gpu_map.h). */
#include "gpu_map.h"

#include "shader.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

/* Per point, six texels: (g~, moved), (g - g~), the three rows of
 * R^T - I, and R^-1 as a quaternion. */
#define POINT_TEXELS 6

/* in parts: ISO C promises string literals up to 4095 characters only */
static const char *map_fs_head =
    "#version 330 core\n"
    "in vec2 uv;\n"
    "uniform sampler2D pos, nrm;\n"
    "uniform usamplerBuffer start, near;\n"
    "uniform samplerBuffer points;\n"
    "uniform isampler3D bricks;\n"
    "uniform samplerBuffer codes;\n"
    "uniform usamplerBuffer bits, data;\n"
    "uniform int present;\n"
    "uniform ivec3 dim, brick_lo, brick_dim;\n"
    "uniform vec3 origin, eye;\n"
    "uniform float inv_cell, inv_r2, voxel, lift;\n"
    "layout(location = 0) out vec4 result;\n"
    "int cell(ivec3 c) { return (c.x * dim.y + c.y) * dim.z + c.z; }\n";
static const char *map_fs_grid =
    "uint ones(uint x) {\n"
    "  x -= (x >> 1) & 0x55555555u;\n"
    "  x = (x & 0x33333333u) + ((x >> 2) & 0x33333333u);\n"
    "  return (((x + (x >> 4)) & 0x0f0f0f0fu) * 0x01010101u) >> 24;\n"
    "}\n"
    "/* a voxel's offset to its closest point, w = 1 when active: the\n"
    "   packed bricks as drape_grid_view lays them out (drape.h) */\n"
    "vec4 offset_at(ivec3 v) {\n"
    "  ivec3 b = (v >> 3) - brick_lo;\n"
    "  if (any(lessThan(b, ivec3(0))) || any(greaterThanEqual(b, brick_dim))) return vec4(0);\n"
    "  int k = texelFetch(bricks, b, 0).r;\n"
    "  if (k < 0) return vec4(0);\n"
    "  ivec3 l = v & 7;\n"
    "  int word = l.x, bit = l.y * 8 + l.z;\n"
    "  uvec4 m = texelFetch(bits, 6 * k + (word >> 1));\n"
    "  uint lo = (word & 1) == 0 ? m.x : m.z, hi = (word & 1) == 0 ? m.y : m.w;\n"
    "  uint on = bit < 32 ? lo >> bit & 1u : hi >> (bit - 32) & 1u;\n"
    "  if (on == 0u) return vec4(0);\n"
    "  uint below = bit < 32 ? ones(lo & ((1u << bit) - 1u))\n"
    "                        : ones(lo) + ones(hi & ((1u << (bit - 32)) - 1u));\n"
    "  uvec4 rk = texelFetch(bits, 6 * k + 4), st = texelFetch(bits, 6 * k + 5);\n"
    "  uint r = (rk[word >> 1] >> (16 * (word & 1)) & 0xffffu) + below;\n"
    "  vec3 q;\n"
    "  for (int a = 0; a < 3; a++) {\n"
    "    int s;\n"
    "    if (st.y != 0u) {\n"
    "      int at = int(st.x + 6u * r) + 2 * a;\n"
    "      s = int(texelFetch(data, at).r | texelFetch(data, at + 1).r << 8);\n"
    "      if (s >= 32768) s -= 65536;\n"
    "    } else {\n"
    "      s = int(texelFetch(data, int(st.x + 3u * r) + a).r);\n"
    "      if (s >= 128) s -= 256;\n"
    "    }\n"
    "    q[a] = float(s);\n"
    "  }\n"
    "  vec4 c0 = texelFetch(codes, 4 * k), c1 = texelFetch(codes, 4 * k + 1),\n"
    "       c2 = texelFetch(codes, 4 * k + 2);\n"
    "  vec3 x = vec3(l) - 3.5;\n"
    "  vec3 d = vec3(dot(c0.xyz, x) + c0.w, dot(c1.xyz, x) + c1.w, dot(c2.xyz, x) + c2.w) +\n"
    "           texelFetch(codes, 4 * k + 3).x * q;\n"
    "  return vec4(d * voxel, 1);\n"
    "}\n"
    "/* grid_closest: 0 outside the band, 1 one smooth sheet, 2 a crease */\n"
    "int closest(vec3 p, out vec3 on) {\n"
    "  vec3 u = p / voxel, fl = floor(u), f = u - fl;\n"
    "  ivec3 base = ivec3(fl);\n"
    "  vec3 acc = vec3(0), lo = vec3(1e30), hi = vec3(-1e30);\n"
    "  float ws = 0; int corners = 0;\n"
    "  for (int c = 0; c < 8; c++) {\n"
    "    ivec3 d = ivec3(c >> 2 & 1, c >> 1 & 1, c & 1);\n"
    "    vec4 o = offset_at(base + d);\n"
    "    if (o.w == 0) continue;\n"
    "    vec3 t = mix(1 - f, f, vec3(d));\n"
    "    float w = t.x * t.y * t.z;\n"
    "    vec3 cp = vec3(base + d) * voxel + o.xyz;\n"
    "    acc += w * o.xyz; ws += w; lo = min(lo, cp); hi = max(hi, cp); corners++;\n"
    "  }\n"
    "  on = p;\n"
    "  if (!(ws > 0)) return 0;\n"
    "  on = p + acc / ws;\n"
    "  vec3 spread = hi - lo;\n"
    "  /* as grid.c: a cell across a brick's seam is not known smooth */\n"
    "  return corners < 8 || any(equal(base & 7, ivec3(7))) ||\n"
    "         max(spread.x, max(spread.y, spread.z)) > 2 * voxel ? 2 : 1;\n"
    "}\n";
static const char *map_fs_main =
    "void main() {\n"
    "  vec4 y = texture(pos, uv);\n"
    "  vec3 x = y.xyz;\n"
    "  vec4 q = vec4(0, 0, 0, 1);\n"
    "  vec3 u = (y.xyz - origin) * inv_cell;\n"
    "  if (present != 0 && y.w == 1 && all(greaterThanEqual(u, vec3(1))) &&\n"
    "      all(lessThan(u, vec3(dim - 1)))) {\n"
    "    ivec3 c = ivec3(u);\n"
    "    if (texelFetch(near, cell(c)).r != 0u) {\n"
    "      float W = 0, WM = 0; vec3 D = vec3(0); vec4 Q = vec4(0);\n"
    "      for (int i = c.x - 1; i <= c.x + 1; i++)\n"
    "        for (int j = c.y - 1; j <= c.y + 1; j++) {\n"
    "          int a = int(texelFetch(start, cell(ivec3(i, j, c.z - 1))).r);\n"
    "          int b = int(texelFetch(start, cell(ivec3(i, j, c.z + 2))).r);\n"
    "          for (int k = a; k < b; k++) {\n"
    "            vec4 g = texelFetch(points, 6 * k);\n"
    "            vec3 e = y.xyz - g.xyz;\n"
    "            float t = dot(e, e) * inv_r2;\n"
    "            if (t >= 1) continue;\n"
    "            float w = (1 - t) * (1 - t); w *= w;\n"
    "            W += w; WM += w * g.w;\n"
    "            vec3 r0 = texelFetch(points, 6 * k + 2).xyz, r1 = texelFetch(points, 6 * k + 3).xyz,\n"
    "                 r2 = texelFetch(points, 6 * k + 4).xyz;\n"
    "            D += w * (texelFetch(points, 6 * k + 1).xyz + vec3(dot(r0, e), dot(r1, e), dot(r2, e)));\n"
    "            Q += w * texelFetch(points, 6 * k + 5);\n"
    "          }\n"
    "        }\n"
    "      if (WM > 0) {\n"
    "        vec3 blend = y.xyz + D / W, on, again;\n"
    "        int found = closest(blend, on);\n"
    "        if (found == 2 && closest(on, again) != 0) on = again;\n"
    "        x = found != 0 ? on : blend;\n"
    "        q = normalize(Q / W);\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "  if (lift > 0 && y.w != 0) {\n"
    "    /* along y's normal facing the eye, turned into x's frame */\n"
    "    vec3 n = normalize(texture(nrm, uv).xyz);\n"
    "    if (dot(n, eye - y.xyz) < 0) n = -n;\n"
    "    vec3 cn = cross(q.xyz, n);\n"
    "    x += lift * (n + 2 * q.w * cn + 2 * cross(q.xyz, cn));\n"
    "  }\n"
    "  result = vec4(x, 1);\n"
    "}\n";

GLuint gpu_map_program(void)
{
	size_t a = strlen(map_fs_head), b = strlen(map_fs_grid), c = strlen(map_fs_main);
	char *fs = malloc(a + b + c + 1);
	if (!fs)
		return 0;
	memcpy(fs, map_fs_head, a);
	memcpy(fs + a, map_fs_grid, b);
	memcpy(fs + a + b, map_fs_main, c + 1);
	GLuint prog = shader_program(shader_fullscreen_vs, NULL, fs);
	free(fs);
	return prog;
}

static void buffer_texture(GLuint buf, GLuint tex, GLenum format, const void *data, size_t bytes)
{
	glBindBuffer(GL_TEXTURE_BUFFER, buf);
	glBufferData(GL_TEXTURE_BUFFER, (GLsizeiptr)bytes, data, GL_DYNAMIC_DRAW);
	glBindTexture(GL_TEXTURE_BUFFER, tex);
	glTexBuffer(GL_TEXTURE_BUFFER, format, buf);
}

int gpu_grid_init(gpu_grid *g, const drape_bake *bake)
{
	drape_grid_view og;
	drape_bake_grid(bake, &og);
	memset(g, 0, sizeof *g);
	while (glGetError() != GL_NO_ERROR)
		; /* an earlier call's error is not this one's */
	g->voxel = (float)og.voxel_size;
	size_t n = og.brick_count;
	int lo[3] = {INT_MAX, INT_MAX, INT_MAX}, hi[3] = {INT_MIN, INT_MIN, INT_MIN};
	for (size_t b = 0; b < n; b++)
		for (int a = 0; a < 3; a++) {
			int c =
			    og.origin[3 * b + a] / DRAPE_BRICK_DIM; /* origins are multiples of 8 */
			lo[a] = c < lo[a] ? c : lo[a];
			hi[a] = c > hi[a] ? c : hi[a];
		}
	if (!n)
		lo[0] = lo[1] = lo[2] = hi[0] = hi[1] = hi[2] = 0;
	GLint max3d;
	glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
	size_t cells = 1;
	for (int a = 0; a < 3; a++) {
		g->brick_lo[a] = lo[a];
		g->brick_dim[a] = hi[a] - lo[a] + 1;
		cells *= (size_t)g->brick_dim[a];
		if (g->brick_dim[a] > max3d)
			return -1;
	}
	/* the packed bricks as they are: per brick 4 texels of code (the
	 * fit's rows, then the step) and 6 of bits (the mask's 16 words, the
	 * ranks two to a word, the start and whether 16 bits); the
	 * residuals byte by byte */
	GLint max_texels;
	glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
	size_t m = n ? n : 1;
	if (6 * m > (size_t)max_texels || og.data_bytes + 1 > (size_t)max_texels)
		return -1;
	int32_t *index = malloc(cells * sizeof *index);
	float *codes = calloc(16 * m, sizeof *codes);
	uint32_t *bits = calloc(24 * m, sizeof *bits);
	if (!index || !codes || !bits) {
		free(index);
		free(codes);
		free(bits);
		return -1;
	}
	for (size_t c = 0; c < cells; c++)
		index[c] = -1;
	for (size_t b = 0; b < n; b++) {
		const int32_t *o = og.origin + 3 * b;
		int c[3];
		for (int a = 0; a < 3; a++)
			c[a] = o[a] / DRAPE_BRICK_DIM - lo[a];
		/* GL's 3D texel (x, y, z) sits at x + w (y + h z) */
		index[((size_t)c[2] * (size_t)g->brick_dim[1] + (size_t)c[1]) *
		          (size_t)g->brick_dim[0] +
		      (size_t)c[0]] = (int32_t)b;
		const drape_grid_code *code = og.code + b;
		memcpy(codes + 16 * b, code->model, sizeof code->model);
		codes[16 * b + 12] = code->unit;
		uint32_t *t = bits + 24 * b;
		for (int w = 0; w < 8; w++) {
			t[2 * w] = (uint32_t)og.mask[8 * b + (size_t)w];
			t[2 * w + 1] = (uint32_t)(og.mask[8 * b + (size_t)w] >> 32);
		}
		for (int w = 0; w < 8; w++)
			t[16 + w / 2] |= (uint32_t)code->rank[w] << (16 * (w & 1));
		t[20] = code->start & 0x7fffffffu;
		t[21] = code->start >> 31;
	}
	glGenTextures(1, &g->bricks);
	glBindTexture(GL_TEXTURE_3D, g->bricks);
	glTexImage3D(GL_TEXTURE_3D, 0, GL_R32I, g->brick_dim[0], g->brick_dim[1], g->brick_dim[2],
	             0, GL_RED_INTEGER, GL_INT, index);
	glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
	glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
	glGenBuffers(3, g->buf);
	glGenTextures(3, g->tex);
	buffer_texture(g->buf[0], g->tex[0], GL_RGBA32F, codes, 16 * m * sizeof *codes);
	buffer_texture(g->buf[1], g->tex[1], GL_RGBA32UI, bits, 24 * m * sizeof *bits);
	static const uint8_t none = 0;
	buffer_texture(g->buf[2], g->tex[2], GL_R8UI, og.data_bytes ? og.data : &none,
	               og.data_bytes ? og.data_bytes : 1);
	free(index);
	free(codes);
	free(bits);
	if (glGetError() != GL_NO_ERROR) {
		glDeleteTextures(1, &g->bricks);
		glDeleteTextures(3, g->tex);
		glDeleteBuffers(3, g->buf);
		g->bricks = 0;
		memset(g->tex, 0, sizeof g->tex);
		memset(g->buf, 0, sizeof g->buf);
		return -1;
	}
	return 0;
}

void gpu_points_init(gpu_points *p)
{
	memset(p, 0, sizeof *p);
	glGenBuffers(1, &p->start_buf);
	glGenBuffers(1, &p->near_buf);
	glGenBuffers(1, &p->point_buf);
	glGenTextures(1, &p->start_tex);
	glGenTextures(1, &p->near_tex);
	glGenTextures(1, &p->point_tex);
}

int gpu_points_upload(gpu_points *p, const drape_map *map)
{
	p->present = 0;
	while (glGetError() != GL_NO_ERROR)
		;
	if (!map)
		return 0;
	drape_map_view view, *m = &view;
	drape_map_get_view(map, &view);
	size_t cells = (size_t)m->dim[0] * (size_t)m->dim[1] * (size_t)m->dim[2];
	GLint max;
	glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max);
	if (cells + 1 > (size_t)max || POINT_TEXELS * m->count > (size_t)max)
		return -1;
	float *pt = malloc((m->count ? m->count : 1) * POINT_TEXELS * 4 * sizeof *pt);
	uint8_t *near = malloc(cells);
	if (!pt || !near) {
		free(pt);
		free(near);
		return -1;
	}
	for (size_t k = 0; k < m->count; k++) {
		float *t = pt + 4 * POINT_TEXELS * k;
		const float v[4 * POINT_TEXELS] = {
		    m->g[0][k], m->g[1][k], m->g[2][k], m->moved[k], m->t[0][k], m->t[1][k],
		    m->t[2][k], 0,          m->m[0][k], m->m[1][k],  m->m[2][k], 0,
		    m->m[3][k], m->m[4][k], m->m[5][k], 0,           m->m[6][k], m->m[7][k],
		    m->m[8][k], 0,          m->q[0][k], m->q[1][k],  m->q[2][k], m->q[3][k]};
		memcpy(t, v, sizeof v);
	}
	for (size_t c = 0; c < cells; c++)
		near[c] = m->near_moved[c] != 0;
	buffer_texture(p->start_buf, p->start_tex, GL_R32UI, m->start,
	               (cells + 1) * sizeof *m->start);
	buffer_texture(p->near_buf, p->near_tex, GL_R8UI, near, cells);
	buffer_texture(p->point_buf, p->point_tex, GL_RGBA32F, pt,
	               (m->count ? m->count : 1) * POINT_TEXELS * 4 * sizeof *pt);
	free(pt);
	free(near);
	for (int a = 0; a < 3; a++) {
		p->dim[a] = m->dim[a];
		p->origin[a] = (float)m->origin[a];
	}
	p->inv_cell = (float)m->inv_cell;
	p->inv_r2 = m->inv_r2;
	p->present = glGetError() == GL_NO_ERROR;
	return p->present ? 0 : -1;
}

void gpu_map_bind(GLuint prog, const gpu_grid *g, const gpu_points *p, float lift,
                  const double eye[3])
{
	const struct {
		const char *name;
		GLenum target;
		GLuint tex;
	} t[] = {
	    {"start", GL_TEXTURE_BUFFER, p->start_tex},  {"near", GL_TEXTURE_BUFFER, p->near_tex},
	    {"points", GL_TEXTURE_BUFFER, p->point_tex}, {"bricks", GL_TEXTURE_3D, g->bricks},
	    {"codes", GL_TEXTURE_BUFFER, g->tex[0]},     {"bits", GL_TEXTURE_BUFFER, g->tex[1]},
	    {"data", GL_TEXTURE_BUFFER, g->tex[2]}};
	for (int i = 0; i < 7; i++) {
		glActiveTexture(GL_TEXTURE2 + (GLenum)i);
		glBindTexture(t[i].target, t[i].tex);
		glUniform1i(glGetUniformLocation(prog, t[i].name), 2 + i);
	}
	glActiveTexture(GL_TEXTURE0);
	glUniform1i(glGetUniformLocation(prog, "present"), p->present);
	glUniform3i(glGetUniformLocation(prog, "dim"), p->dim[0], p->dim[1], p->dim[2]);
	glUniform3i(glGetUniformLocation(prog, "brick_lo"), g->brick_lo[0], g->brick_lo[1],
	            g->brick_lo[2]);
	glUniform3i(glGetUniformLocation(prog, "brick_dim"), g->brick_dim[0], g->brick_dim[1],
	            g->brick_dim[2]);
	glUniform3f(glGetUniformLocation(prog, "origin"), p->origin[0], p->origin[1], p->origin[2]);
	glUniform3f(glGetUniformLocation(prog, "eye"), (float)eye[0], (float)eye[1], (float)eye[2]);
	glUniform1f(glGetUniformLocation(prog, "inv_cell"), p->inv_cell);
	glUniform1f(glGetUniformLocation(prog, "inv_r2"), p->inv_r2);
	glUniform1f(glGetUniformLocation(prog, "voxel"), g->voxel);
	glUniform1f(glGetUniformLocation(prog, "lift"), lift);
}
