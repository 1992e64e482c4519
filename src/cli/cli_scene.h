/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape bake SCENE.pov: the scene baked by povray-drape (cmd_bake_scene.c). */
#ifndef DRAPE_CLI_SCENE_H
#define DRAPE_CLI_SCENE_H

#include "cli.h"

#define CLI_SCENE_MAX_ARGS 64

typedef struct cli_scene_options {
	const char *box;     /* "x0,y0,z0,x1,y1,z1", or NULL */
	const char *only;    /* comma list of identifiers, or NULL */
	const char *exclude; /* comma list of identifiers, or NULL */
	int argc;            /* POV-Ray options, as povray takes them */
	char *argv[CLI_SCENE_MAX_ARGS];
	char storage[CLI_SCENE_MAX_ARGS][512];
} cli_scene_options;

/* Runs povray-drape on the scene to write its bake; the exit code. */
int cli_bake_scene(const char *scene, const char *output,
                   const drape_bake_options *opt, const cli_scene_options *so,
                   int quiet);

#endif
