/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-povray.so: what povray-drape loads to answer x = g^-1(y).
 *
 * One scene holds the blocks of one frame.  Blocks that name the same
 * bake share it (and its solver): a bake is read once per frame however
 * many components are edited on it.
 */
#include "drape_povray.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "drape.h"

typedef struct loaded_bake {
	char *path; /* as resolved */
	drape_bake *bake;
	drape_solver *solver;
	double voxel;
} loaded_bake;

typedef struct block {
	drape_edit_list *list; /* holds the one edit */
	const drape_edit *edit;
	char *bake_path;       /* resolved against dir when relative */
	int bake_line;         /* of the bake element in the text */
	size_t bake;           /* index into scene->bakes once solved */
	drape_solution *solution;
	drape_map *map;
} block;

struct drape_povray_scene {
	block *blocks;
	size_t block_count;
	loaded_bake *bakes;
	size_t bake_count;
};

static void fail(drape_povray_failure *f, int blk, int line, const char *msg)
{
	if (!f)
		return;
	f->block = blk;
	f->line = line;
	size_t n = strlen(msg);
	if (n >= sizeof f->message)
		n = sizeof f->message - 1;
	memcpy(f->message, msg, n);
	f->message[n] = '\0';
}

static drape_povray_scene *scene_new(void)
{
	return calloc(1, sizeof(drape_povray_scene));
}

static void scene_free(drape_povray_scene *s)
{
	if (!s)
		return;
	for (size_t i = 0; i < s->block_count; i++) {
		block *b = &s->blocks[i];
		drape_map_free(b->map);
		drape_solution_free(b->solution);
		drape_edit_list_free(b->list);
		free(b->bake_path);
	}
	for (size_t i = 0; i < s->bake_count; i++) {
		drape_solver_free(s->bakes[i].solver);
		drape_bake_free(s->bakes[i].bake);
		free(s->bakes[i].path);
	}
	free(s->blocks);
	free(s->bakes);
	free(s);
}

/* The 1-based line of the canonical text that holds the bake element. */
static int bake_line_of(const char *text)
{
	int line = 1;
	for (const char *p = text; *p; p++) {
		if (p == text || p[-1] == '\n') {
			const char *q = p;
			while (*q == ' ' || *q == '\t')
				q++;
			if (strncmp(q, "bake", 4) == 0 &&
			    (q[4] == ' ' || q[4] == '"'))
				return line;
		}
		if (*p == '\n')
			line++;
	}
	return 1;
}

/* path as given when it opens from the working folder or is absolute,
 * else dir/path. */
static char *resolve(const char *path, const char *dir)
{
	if (path[0] == '/' || !dir || !dir[0] || access(path, F_OK) == 0)
		return strdup(path);
	size_t n = strlen(dir) + strlen(path) + 2;
	char *r = malloc(n);
	if (r)
		snprintf(r, n, "%s/%s", dir, path);
	return r;
}

static int add_block(drape_povray_scene *s, const char *text,
                     const char *dir, drape_povray_failure *f)
{
	int index = (int)s->block_count;
	drape_error err;
	drape_edit_list *list = NULL;
	if (drape_edits_parse(text, strlen(text), "drape", &list, &err)) {
		fail(f, index, err.line, err.message);
		return -1;
	}
	if (drape_edit_list_count(list) != 1) {
		drape_edit_list_free(list);
		fail(f, index, 1, "expected exactly one drape block");
		return -1;
	}
	const drape_edit *e = drape_edit_list_get(list, 0);
	if (!drape_edit_bake(e)) {
		drape_edit_list_free(list);
		fail(f, index, 1,
		     "the block names no bake (add: bake \"scene.vdb\")");
		return -1;
	}
	block *grown = realloc(s->blocks, (s->block_count + 1) * sizeof *grown);
	char *path = resolve(drape_edit_bake(e), dir);
	if (grown)
		s->blocks = grown;
	if (!grown || !path) {
		free(path);
		drape_edit_list_free(list);
		fail(f, index, 0, "out of memory");
		return -1;
	}
	block *b = &s->blocks[s->block_count++];
	memset(b, 0, sizeof *b);
	b->list = list;
	b->edit = e;
	b->bake_path = path;
	b->bake_line = bake_line_of(text);
	return index;
}

/* The bake of a block, read (and its solver built) on first use. */
static int load_bake(drape_povray_scene *s, block *b, int index, int threads,
                     drape_povray_failure *f)
{
	for (size_t i = 0; i < s->bake_count; i++)
		if (strcmp(s->bakes[i].path, b->bake_path) == 0) {
			b->bake = i;
			return 0;
		}
	loaded_bake *grown = realloc(s->bakes, (s->bake_count + 1) * sizeof *grown);
	if (!grown) {
		fail(f, index, b->bake_line, "out of memory");
		return -1;
	}
	s->bakes = grown;
	loaded_bake lb = {0};
	drape_error err;
	char msg[2 * DRAPE_ERROR_TEXT + 64];
	if (drape_bake_read(b->bake_path, &lb.bake, &err)) {
		snprintf(msg, sizeof msg, "cannot read the bake \"%s\": %s",
		         b->bake_path, err.message);
		fail(f, index, b->bake_line, msg);
		return -1;
	}
	if (drape_solver_new(lb.bake, threads, &lb.solver, &err)) {
		drape_bake_free(lb.bake);
		fail(f, index, b->bake_line, err.message);
		return -1;
	}
	drape_bake_summary sum;
	drape_bake_summarize(lb.bake, &sum);
	lb.voxel = sum.voxel_size;
	lb.path = strdup(b->bake_path);
	if (!lb.path) {
		drape_solver_free(lb.solver);
		drape_bake_free(lb.bake);
		fail(f, index, b->bake_line, "out of memory");
		return -1;
	}
	b->bake = s->bake_count;
	s->bakes[s->bake_count++] = lb;
	return 0;
}

static int solve(drape_povray_scene *s, int threads, drape_povray_failure *f)
{
	for (size_t i = 0; i < s->block_count; i++) {
		block *b = &s->blocks[i];
		if (b->map)
			continue;
		if (load_bake(s, b, (int)i, threads, f))
			return -1;
		loaded_bake *lb = &s->bakes[b->bake];
		drape_solve_options opt;
		drape_solve_options_init(&opt);
		opt.threads = threads;
		drape_error err;
		if (drape_solve(lb->solver, b->edit, "drape", NULL, &opt,
		                &b->solution, NULL, &err)) {
			fail(f, (int)i, err.line, err.message);
			return -1;
		}
		/* the renderer queries the map inside an edit at every
		 * shading point: tabulated, a query costs a quarter */
		drape_map_options mo;
		drape_map_options_init(&mo);
		mo.tabulate = 1;
		mo.threads = threads;
		if (drape_map_new(lb->bake, b->solution, &mo, &b->map, &err)) {
			fail(f, (int)i, b->bake_line, err.message);
			return -1;
		}
	}
	return 0;
}

static unsigned components(const drape_povray_scene *s, int blk)
{
	return drape_edit_components(s->blocks[blk].edit);
}

static size_t shadow_lights(const drape_povray_scene *s, int blk,
                            const int **lights)
{
	return drape_edit_shadow_lights(s->blocks[blk].edit, lights);
}

static double voxel(const drape_povray_scene *s, int blk)
{
	return s->bakes[s->blocks[blk].bake].voxel;
}

static int map(const drape_povray_scene *s, int blk, const double y[3],
               double x[3], double q[4])
{
	const block *b = &s->blocks[blk];
	float yf[3] = {(float)y[0], (float)y[1], (float)y[2]}, xf[3], qf[4];
	if (!drape_map_reaches(b->map, yf))
		return 0;
	/* the blend reaches a little way off the surfaces; a point that is
	 * not on a baked surface (an object left out of the bake, resting on
	 * one that is; the back of a baked glass face) keeps its own signal.
	 * On a baked surface the offset grid's closest point is within a
	 * fraction of a voxel.  Tested before the query: off the surfaces the
	 * map's table has no voxels, and the exact query costs more. */
	float on[3];
	const loaded_bake *lb = &s->bakes[b->bake];
	if (!drape_bake_closest(lb->bake, yf, on))
		return 0;
	float dx = on[0] - yf[0], dy = on[1] - yf[1], dz = on[2] - yf[2];
	if (dx * dx + dy * dy + dz * dz > (float)(lb->voxel * lb->voxel))
		return 0;
	if (!drape_map_eval(b->map, yf, xf, q ? qf : NULL))
		return 0;
	for (int a = 0; a < 3; a++)
		x[a] = xf[a];
	if (q)
		for (int a = 0; a < 4; a++)
			q[a] = qf[a];
	return 1;
}

#define TEXT_OF(x) #x
#define VERSION_OF(a, b, c) TEXT_OF(a) "." TEXT_OF(b) "." TEXT_OF(c)

static const drape_povray_api api = {
    DRAPE_POVRAY_ABI,
    VERSION_OF(DRAPE_VERSION_MAJOR, DRAPE_VERSION_MINOR, DRAPE_VERSION_PATCH), scene_new, scene_free, add_block,
    solve, components, shadow_lights, voxel, map};

__attribute__((visibility("default"))) const drape_povray_api *
drape_povray_entry(unsigned abi)
{
	return abi == DRAPE_POVRAY_ABI ? &api : NULL;
}
