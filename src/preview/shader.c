/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-preview's GLSL programs (shader.h). */
#include "shader.h"

#include <stdio.h>

const char *const shader_fullscreen_vs =
    "#version 330 core\n"
    "out vec2 uv;\n"
    "void main() {\n"
    "  vec2 c = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);\n"
    "  uv = c; gl_Position = vec4(2 * c - 1, 0, 1);\n"
    "}\n";

static GLuint compile(GLenum kind, const char *text, int *ok)
{
	GLuint s = glCreateShader(kind);
	glShaderSource(s, 1, &text, NULL);
	glCompileShader(s);
	GLint done;
	glGetShaderiv(s, GL_COMPILE_STATUS, &done);
	if (!done) {
		char log[2000];
		glGetShaderInfoLog(s, sizeof log, NULL, log);
		fprintf(stderr, "drape-preview: a shader does not compile: %s\n", log);
		*ok = 0;
	}
	return s;
}

GLuint shader_program(const char *vs, const char *gs, const char *fs)
{
	int ok = 1;
	GLuint p = glCreateProgram();
	GLuint v = compile(GL_VERTEX_SHADER, vs, &ok), f = compile(GL_FRAGMENT_SHADER, fs, &ok);
	GLuint g = gs ? compile(GL_GEOMETRY_SHADER, gs, &ok) : 0;
	glAttachShader(p, v);
	glAttachShader(p, f);
	if (g)
		glAttachShader(p, g);
	glLinkProgram(p);
	glDeleteShader(v);
	glDeleteShader(f);
	if (g)
		glDeleteShader(g);
	GLint linked;
	glGetProgramiv(p, GL_LINK_STATUS, &linked);
	if (!ok || !linked) {
		glDeleteProgram(p);
		return 0;
	}
	return p;
}
