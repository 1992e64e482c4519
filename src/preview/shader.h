/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-preview's GLSL programs: compiling and linking them. */
#ifndef DRAPE_PREVIEW_SHADER_H
#define DRAPE_PREVIEW_SHADER_H

#include <epoxy/gl.h>

/* A full-screen triangle, with uv over [0, 1]^2 where it covers the
 * viewport; for passes that read and write whole frames. */
extern const char *const shader_fullscreen_vs;

/* Compiles and links; gs may be NULL.  0 when a stage fails to compile or
 * the program to link (the GL's log goes to stderr). */
GLuint shader_program(const char *vs, const char *gs, const char *fs);

#endif
