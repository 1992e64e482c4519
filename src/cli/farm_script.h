/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The script a farm submission's jobs run (farm_script.c). */
#ifndef DRAPE_FARM_SCRIPT_H
#define DRAPE_FARM_SCRIPT_H

#include <stdio.h>

typedef struct farm_script {
	int submission;
	const char *ini;     /* as POV-Ray takes it, from workdir */
	const char *workdir; /* absolute */
	const char *povray;  /* absolute */
	const char *frames;  /* absolute: "FRAME NAME" lines */
	const char *out_dir; /* the frames' folder ("" the working one) */
	const char *out_base;
	long long epoch; /* SOURCE_DATE_EPOCH of every frame */
	int threads;
	long chunk;
	int env_count; /* "NAME=VALUE" for the nodes */
	const char *const *env;
} farm_script;

int farm_script_write(FILE *f, const farm_script *s);

#endif
