/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _POSIX_C_SOURCE 200809L

#include "solve_cache.h"
#include "scene_bake.h"

#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* FNV-1a 64, as libdrape keys its scans */
static uint64_t mix(uint64_t h, const void *data, size_t size)
{
	const unsigned char *p = data;
	for (size_t i = 0; i < size; i++) {
		h ^= p[i];
		h *= 0x100000001b3ull;
	}
	return h;
}

int solve_cache_path(const char *prefix, const drape_bake *bake,
                     const drape_edit *edit, const drape_solve_options *opt,
                     char *path, size_t size)
{
	char *text = NULL;
	drape_error err;
	if (drape_edit_format(edit, &text, &err))
		return -1;
	drape_bake_summary sum;
	drape_bake_summarize(bake, &sum);
	uint64_t h = 0xcbf29ce484222325ull;
	/* the revision of what is kept: 2 since solution files keep each
	 * position bit for bit */
	const char *version = drape_version(), *revision = "kept 2";
	h = mix(h, version, strlen(version) + 1);
	h = mix(h, revision, strlen(revision) + 1);
	h = mix(h, &sum.identity, sizeof sum.identity);
	h = mix(h, text, strlen(text) + 1);
	/* every option but the thread count, which the result does not
	 * depend on */
	int ints[3] = {opt->vcycles, opt->single_level, opt->coarse_iterations};
	h = mix(h, ints, sizeof ints);
	h = mix(h, &opt->tolerance, sizeof opt->tolerance);
	free(text);
	snprintf(path, size, "%s-solve-%016" PRIx64 ".vdb", prefix, h);
	return 0;
}

drape_solution *solve_cache_read(const char *path)
{
	drape_solution **list = NULL;
	size_t count = 0;
	drape_error err;
	if (drape_solutions_read(path, &list, &count, &err))
		return NULL;
	drape_solution *one = count == 1 ? list[0] : NULL;
	for (size_t i = one ? 1 : 0; i < count; i++)
		drape_solution_free(list[i]);
	free(list);
	return one;
}

int solve_cache_write(const char *path, const drape_solution *solution,
                      drape_error *err)
{
	cache_folder_make(path);
	return drape_solutions_write(&solution, 1, path, err) ? -1 : 0;
}
