/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The cache of solutions, beside the cache of scene bakes: a block's edit
 * solved on a bake is kept as PREFIX-solve-KEY.vdb, KEY a hash of all the
 * solve depends on (the bake's identity, the edit's canonical form, the
 * solve options, libdrape's version).  The frames of a shot, and a render
 * run again, so solve a block once: the solve is deterministic, so the
 * kept solution is the one a new solve would give, bit for bit.
 */
#ifndef DRAPE_SOLVE_CACHE_H
#define DRAPE_SOLVE_CACHE_H

#include <stddef.h>

#include "drape.h"

/* The file of edit's solution on bake in the cache at prefix
 * ("DIR/stem"); 0, or -1 (out of memory: no cache then). */
int solve_cache_path(const char *prefix, const drape_bake *bake,
                     const drape_edit *edit, const drape_solve_options *opt,
                     char *path, size_t size);

/* The solution kept at path, NULL when there is none (or it is damaged:
 * it is then solved again and replaced). */
drape_solution *solve_cache_read(const char *path);

/* Keeps the solution at path (atomically; the cache folder is made when
 * missing).  0, or -1 with the reason in err: the frame goes on, the
 * next one solves again. */
int solve_cache_write(const char *path, const drape_solution *solution,
                      drape_error *err);

#endif
