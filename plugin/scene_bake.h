/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The bake of a scene's own surfaces, as povray-drape asks for it: drape
 * bake SCENE.pov (written to a file), or a block that names no bake (read
 * from a cache folder, keyed by the scan, baked there when missing).
 */
#ifndef DRAPE_SCENE_BAKE_H
#define DRAPE_SCENE_BAKE_H

#include <stddef.h>

#include "drape.h"

/* What went wrong, or what was done. */
typedef struct scene_bake_text {
	char text[4352];
} scene_bake_text;

/*
 * Scans and bakes the surfaces (objects chosen by idents against the
 * options' only= and exclude=).  output: write there, *out NULL.  Else
 * cache_prefix ("DIR/stem"): the bake is DIR/stem-KEY.vdb, read when
 * there, else baked and written there; *out is it.  Returns 0, or -1 with
 * the reason in why.
 */
int scene_bake_run(const drape_surfaces *surfaces, const char *const *idents,
                   const char *options, const char *output,
                   const char *cache_prefix, drape_bake **out,
                   scene_bake_text *label, scene_bake_text *log,
                   scene_bake_text *why);

/* Makes the folder that a cache file, or a cache prefix "DIR/stem", is in
 * (one level: DIR), when it is missing. */
void cache_folder_make(const char *path);

#endif
