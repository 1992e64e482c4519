/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-povray.so: what povray-drape loads to answer x = g^-1(y).
 *
 * One scene holds the blocks of one frame.  Blocks that name the same
 * bake share it (and its solver): a bake is read once per frame however
 * many components are edited on it.  Everything that does not need
 * POV-Ray's types is here, behind the ABI, and unit-tested: reading a
 * block (libdrape's grammar through POV-Ray's reader), binding the
 * components and lights to blocks, the warnings, the lifts and the turned
 * rays (ray_turn.c).
 */
#include "drape_povray.h"
#include "ray_turn.h"
#include "scene_bake.h"
#include "solve_cache.h"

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
	drape_edit *edit;
	char *bake_path; /* resolved against dir when relative; NULL: the
	                    scene's own bake */
	size_t bake;     /* index into scene->bakes once solved */
	drape_solution *solution;
	drape_map *map;
} block;

/* A component, or one light's shadow, moved for named objects: each
 * block that does, with the light number its element used (0: the shadow
 * of every light), which names the objects in the block's edit. */
typedef struct object_part {
	int block, light;
} object_part;

typedef struct object_parts {
	size_t count;
	object_part *list;
} object_parts;

/* bind can warn of two things per block: no photons, no radiosity */
#define WARNINGS_PER_BLOCK 2

struct drape_povray_scene {
	block *blocks;
	size_t block_count;
	loaded_bake *bakes;
	size_t bake_count;
	drape_bake *scene_bake; /* of the blocks that name none, until loaded */
	char *scene_bake_label;
	/* after bind: the block of each component (-1: none), of each
	 * light's shadow, and what bind warned of */
	int component_block[DRAPE_COMPONENT_COUNT];
	int *shadow_block;
	/* the same for the blocks that move them for named objects */
	object_parts component_parts[DRAPE_COMPONENT_COUNT];
	object_parts *shadow_parts;
	int light_count;
	drape_povray_failure *warnings;
	size_t warning_count;
};

static void fail_at(drape_povray_failure *f, int blk, drape_source_pos at,
                    const char *msg)
{
	if (!f)
		return;
	f->block = blk;
	f->line = at.line;
	f->column = at.column;
	size_t n = strlen(msg);
	if (n >= sizeof f->message)
		n = sizeof f->message - 1;
	memcpy(f->message, msg, n);
	f->message[n] = '\0';
}

static void fail(drape_povray_failure *f, int blk, const char *msg)
{
	fail_at(f, blk, (drape_source_pos){0, 0}, msg);
}

static drape_povray_scene *scene_new(void)
{
	return calloc(1, sizeof(drape_povray_scene));
}

static void free_parts(drape_povray_scene *s)
{
	for (int i = 0; i < DRAPE_COMPONENT_COUNT; i++) {
		free(s->component_parts[i].list);
		s->component_parts[i] = (object_parts){0, NULL};
	}
	for (int l = 0; s->shadow_parts && l < s->light_count; l++)
		free(s->shadow_parts[l].list);
	free(s->shadow_parts);
	s->shadow_parts = NULL;
}

static void scene_free(drape_povray_scene *s)
{
	if (!s)
		return;
	for (size_t i = 0; i < s->block_count; i++) {
		block *b = &s->blocks[i];
		drape_map_free(b->map);
		drape_solution_free(b->solution);
		drape_edit_free(b->edit);
		free(b->bake_path);
	}
	for (size_t i = 0; i < s->bake_count; i++) {
		drape_solver_free(s->bakes[i].solver);
		drape_bake_free(s->bakes[i].bake);
		free(s->bakes[i].path);
	}
	drape_bake_free(s->scene_bake);
	free(s->scene_bake_label);
	free(s->blocks);
	free(s->bakes);
	free_parts(s);
	free(s->shadow_block);
	free(s->warnings);
	free(s);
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

static int read_block(drape_povray_scene *s, const drape_reader *reader,
                      drape_source_pos at, const char *dir,
                      drape_povray_failure *f)
{
	int index = (int)s->block_count;
	drape_error err;
	drape_edit *e = NULL;
	drape_status st = drape_edit_read(reader, "drape", at, &e, &err);
	if (st) {
		fail_at(f, index, (drape_source_pos){err.line, err.column},
		        err.message);
		return -1;
	}
	block *grown = realloc(s->blocks, (s->block_count + 1) * sizeof *grown);
	char *path =
	    drape_edit_bake(e) ? resolve(drape_edit_bake(e), dir) : NULL;
	if (grown)
		s->blocks = grown;
	if (!grown || (drape_edit_bake(e) && !path)) {
		free(path);
		drape_edit_free(e);
		fail_at(f, index, at, "out of memory");
		return -1;
	}
	block *b = &s->blocks[s->block_count++];
	memset(b, 0, sizeof *b);
	b->edit = e;
	b->bake_path = path;
	return index;
}

/* The bake of a block, read on first use (its solver is built when a
 * block on it must be solved: solve_block). */
static int load_bake(drape_povray_scene *s, block *b, int index,
                     drape_povray_failure *f)
{
	const char *path = b->bake_path ? b->bake_path : s->scene_bake_label;
	if (!path) {
		fail_at(f, index, (drape_source_pos){0, 0},
		        "the block names no bake, and the scene was not baked");
		return -1;
	}
	for (size_t i = 0; i < s->bake_count; i++)
		if (strcmp(s->bakes[i].path, path) == 0) {
			b->bake = i;
			return 0;
		}
	loaded_bake *grown =
	    realloc(s->bakes, (s->bake_count + 1) * sizeof *grown);
	if (!grown) {
		fail_at(f, index, drape_edit_bake_pos(b->edit),
		        "out of memory");
		return -1;
	}
	s->bakes = grown;
	loaded_bake lb = {0};
	drape_error err;
	char msg[2 * DRAPE_ERROR_TEXT + 64];
	if (!b->bake_path) {
		lb.bake = s->scene_bake;
		s->scene_bake = NULL;
	} else if (drape_bake_read(b->bake_path, &lb.bake, &err)) {
		snprintf(msg, sizeof msg, "cannot read the bake \"%s\": %s",
		         b->bake_path, err.message);
		fail_at(f, index, drape_edit_bake_pos(b->edit), msg);
		return -1;
	}
	drape_bake_summary sum;
	drape_bake_summarize(lb.bake, &sum);
	lb.voxel = sum.voxel_size;
	lb.path = strdup(path);
	if (!lb.path) {
		drape_bake_free(lb.bake);
		fail_at(f, index, drape_edit_bake_pos(b->edit),
		        "out of memory");
		return -1;
	}
	b->bake = s->bake_count;
	s->bakes[s->bake_count++] = lb;
	return 0;
}

/* Solves block i, or reads its solution from the cache: what it did is
 * added to log. */
static int solve_block(drape_povray_scene *s, size_t i, int threads,
                       const char *cache_prefix, char *log, size_t log_size,
                       drape_povray_failure *f)
{
	block *b = &s->blocks[i];
	loaded_bake *lb = &s->bakes[b->bake];
	drape_solve_options opt;
	drape_solve_options_init(&opt);
	opt.threads = threads;
	char path[4096 + 64];
	int cached = cache_prefix && cache_prefix[0] &&
	             solve_cache_path(cache_prefix, lb->bake, b->edit, &opt,
	                              path, sizeof path) == 0;
	drape_error err;
	size_t used = log ? strlen(log) : 0;
	if (cached && (b->solution = solve_cache_read(path))) {
		if (log)
			snprintf(log + used, log_size - used,
			         "%sdrape: block %zu's solution, unchanged: %s",
			         used ? "\n" : "", i + 1, path);
		return 0;
	}
	if (!lb->solver &&
	    drape_solver_new(lb->bake, threads, &lb->solver, &err)) {
		fail_at(f, (int)i, drape_edit_bake_pos(b->edit), err.message);
		return -1;
	}
	drape_solve_report report;
	if (drape_solve(lb->solver, b->edit, "drape", NULL, &opt, &b->solution,
	                &report, &err)) {
		fail_at(f, (int)i, (drape_source_pos){err.line, err.column},
		        err.message);
		return -1;
	}
	if (!cached)
		return 0;
	/* kept whether or not the caller reads the log */
	drape_error werr;
	int kept = solve_cache_write(path, b->solution, &werr) == 0;
	if (log)
		snprintf(log + used, log_size - used,
		         "%sdrape: solved block %zu in %.3f s%s%s",
		         used ? "\n" : "", i + 1, report.seconds,
		         kept ? " into " : "; not kept: ",
		         kept ? path : werr.message);
	return 0;
}

static int solve(drape_povray_scene *s, int threads, const char *cache_prefix,
                 char *log, size_t log_size, drape_povray_failure *f)
{
	if (log && log_size)
		log[0] = '\0';
	for (size_t i = 0; i < s->block_count; i++) {
		block *b = &s->blocks[i];
		if (b->map)
			continue;
		if (load_bake(s, b, (int)i, f) ||
		    solve_block(s, i, threads, cache_prefix, log, log_size, f))
			return -1;
		/* the renderer queries the map inside an edit at every
		 * shading point: tabulated, a query costs a quarter */
		drape_map_options mo;
		drape_map_options_init(&mo);
		mo.tabulate = 1;
		mo.threads = threads;
		drape_error err;
		if (drape_map_new(s->bakes[b->bake].bake, b->solution, &mo,
		                  &b->map, &err)) {
			fail_at(f, (int)i, drape_edit_bake_pos(b->edit),
			        err.message);
			return -1;
		}
	}
	return 0;
}

/* ---- binding: which block moves what ---------------------------------- */

static int component_index(unsigned component)
{
	for (int i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		if (component == 1u << i)
			return i;
	return -1;
}

/*
 * Binds block blk to a component or a light's shadow (what: "reflection",
 * "shadow of light 2"): whole (*whole, one block) when its element names
 * no object, else as one more part, whose objects no earlier part names.
 * light: the light number the element used.
 */
static int bind_slot(drape_povray_scene *s, int blk, int *whole,
                     object_parts *parts, unsigned component, int light,
                     drape_source_pos at, const char *what,
                     drape_povray_failure *f)
{
	const drape_edit *e = s->blocks[blk].edit;
	const char *const *names = NULL;
	const drape_source_pos *pos = NULL;
	size_t n = drape_edit_objects(e, component, light, &names, &pos);
	char msg[256];
	if (*whole >= 0) {
		snprintf(msg, sizeof msg,
		         "the %s is already moved by an earlier drape block",
		         what);
		fail_at(f, blk, at, msg);
		return -1;
	}
	if (n == 0 && parts->count > 0) {
		const object_part *p = &parts->list[0];
		const char *const *other = NULL;
		drape_edit_objects(s->blocks[p->block].edit, component,
		                   p->light, &other, NULL);
		snprintf(msg, sizeof msg,
		         "the %s is already moved for object %s by an earlier "
		         "drape block: name the objects this block moves",
		         what, other[0]);
		fail_at(f, blk, at, msg);
		return -1;
	}
	if (n == 0) {
		*whole = blk;
		return 0;
	}
	for (size_t i = 0; i < n; i++)
		for (size_t k = 0; k < parts->count; k++) {
			const char *const *other = NULL;
			size_t m = drape_edit_objects(
			    s->blocks[parts->list[k].block].edit, component,
			    parts->list[k].light, &other, NULL);
			for (size_t j = 0; j < m; j++)
				if (strcmp(other[j], names[i]) == 0) {
					snprintf(
					    msg, sizeof msg,
					    "the %s of object %s is already "
					    "moved by an earlier drape block",
					    what, names[i]);
					fail_at(f, blk, pos[i], msg);
					return -1;
				}
		}
	object_part *list =
	    realloc(parts->list, (parts->count + 1) * sizeof *list);
	if (!list) {
		fail(f, blk, "out of memory");
		return -1;
	}
	parts->list = list;
	list[parts->count++] = (object_part){blk, light};
	return 0;
}

static int bind_component(drape_povray_scene *s, int blk, unsigned component,
                          drape_povray_failure *f)
{
	const drape_edit *e = s->blocks[blk].edit;
	if (!(drape_edit_components(e) & component))
		return 0;
	int i = component_index(component);
	return bind_slot(s, blk, &s->component_block[i], &s->component_parts[i],
	                 component, 0,
	                 drape_edit_component_pos(e, component, 0),
	                 drape_component_name(component), f);
}

/* The shadow of light (1-based) to block blk; word: the light number the
 * block's element used (0: every light). */
static int bind_light(drape_povray_scene *s, int blk, int light, int word,
                      drape_source_pos at, drape_povray_failure *f)
{
	char msg[160];
	if (light > s->light_count) {
		snprintf(msg, sizeof msg,
		         "shadow light %d: the scene has %d light source%s",
		         light, s->light_count, s->light_count == 1 ? "" : "s");
		fail_at(f, blk, at, msg);
		return -1;
	}
	char what[48];
	snprintf(what, sizeof what, "shadow of light %d", light);
	return bind_slot(s, blk, &s->shadow_block[light - 1],
	                 &s->shadow_parts[light - 1], DRAPE_SHADOW, word, at,
	                 what, f);
}

/* Each light a block names, or every light when it names none. */
static int bind_shadows(drape_povray_scene *s, int blk, drape_povray_failure *f)
{
	const drape_edit *e = s->blocks[blk].edit;
	if (!(drape_edit_components(e) & DRAPE_SHADOW))
		return 0;
	const int *lights = NULL;
	size_t count = drape_edit_shadow_lights(e, &lights);
	if (count == 0) {
		drape_source_pos at =
		    drape_edit_component_pos(e, DRAPE_SHADOW, 0);
		for (int l = 1; l <= s->light_count; l++)
			if (bind_light(s, blk, l, 0, at, f))
				return -1;
		return 0;
	}
	for (size_t i = 0; i < count; i++)
		if (bind_light(
		        s, blk, lights[i], lights[i],
		        drape_edit_component_pos(e, DRAPE_SHADOW, lights[i]),
		        f))
			return -1;
	return 0;
}

/* An edit of light the scene does not compute changes nothing: a
 * warning at the element that asks for it. */
static void warn_uncomputed(drape_povray_scene *s, int blk, unsigned component,
                            int computed, const char *what, const char *setting)
{
	const drape_edit *e = s->blocks[blk].edit;
	if (computed || !(drape_edit_components(e) & component))
		return;
	char msg[256];
	snprintf(msg, sizeof msg,
	         "a%s %s edit, but the scene has no %s (global_settings { %s { "
	         "... } }): it changes nothing",
	         component == DRAPE_INDIRECT ? "n" : "",
	         drape_component_name(component), what, setting);
	fail_at(&s->warnings[s->warning_count++], blk,
	        drape_edit_component_pos(e, component, 0), msg);
}

static int bind(drape_povray_scene *s, int light_count, int photons,
                int radiosity, drape_povray_failure *f)
{
	static const unsigned one_block_each[] = {
	    DRAPE_TEXTURE, DRAPE_REFLECTION, DRAPE_REFRACTION, DRAPE_CAUSTIC,
	    DRAPE_INDIRECT};
	free_parts(s);
	for (int i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		s->component_block[i] = -1;
	free(s->shadow_block);
	free(s->warnings);
	s->warning_count = 0;
	s->light_count = light_count > 0 ? light_count : 0;
	s->shadow_block = malloc(((size_t)s->light_count + 1) * sizeof(int));
	s->warnings = calloc(WARNINGS_PER_BLOCK * s->block_count + 1,
	                     sizeof *s->warnings);
	s->shadow_parts =
	    calloc((size_t)s->light_count + 1, sizeof *s->shadow_parts);
	if (!s->shadow_block || !s->warnings || !s->shadow_parts) {
		fail(f, -1, "out of memory");
		return -1;
	}
	for (int l = 0; l < s->light_count; l++)
		s->shadow_block[l] = -1;
	for (int b = 0; b < (int)s->block_count; b++) {
		for (size_t c = 0;
		     c < sizeof one_block_each / sizeof *one_block_each; c++)
			if (bind_component(s, b, one_block_each[c], f))
				return -1;
		warn_uncomputed(s, b, DRAPE_CAUSTIC, photons, "photons",
		                "photons");
		warn_uncomputed(s, b, DRAPE_INDIRECT, radiosity, "radiosity",
		                "radiosity");
		if (bind_shadows(s, b, f))
			return -1;
	}
	return 0;
}

static size_t warnings(const drape_povray_scene *s,
                       const drape_povray_failure **list)
{
	if (list)
		*list = s->warnings;
	return s->warning_count;
}

static int block_of(const drape_povray_scene *s, unsigned component, int light)
{
	if (component == DRAPE_SHADOW)
		return light >= 0 && light < s->light_count && s->shadow_block
		           ? s->shadow_block[light]
		           : -1;
	int i = component_index(component);
	return i >= 0 ? s->component_block[i] : -1;
}

static const object_parts *parts_of(const drape_povray_scene *s,
                                    unsigned component, int light)
{
	if (component == DRAPE_SHADOW)
		return light >= 0 && light < s->light_count && s->shadow_parts
		           ? &s->shadow_parts[light]
		           : NULL;
	int i = component_index(component);
	return i >= 0 ? &s->component_parts[i] : NULL;
}

static size_t part_count(const drape_povray_scene *s, unsigned component,
                         int light)
{
	const object_parts *p = parts_of(s, component, light);
	return p ? p->count : 0;
}

static int part(const drape_povray_scene *s, unsigned component, int light,
                size_t i, const char *const **names,
                const drape_source_pos **pos, size_t *count)
{
	const object_parts *p = parts_of(s, component, light);
	if (!p || i >= p->count)
		return -1;
	const object_part *one = &p->list[i];
	*count = drape_edit_objects(s->blocks[one->block].edit, component,
	                            one->light, names, pos);
	return one->block;
}

/* ---- the queries of the render threads ---------------------------------- */

/* x = g^-1(y) and R^-1 (q not NULL), or 0 where the map leaves y. */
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

static double voxel_of(const drape_povray_scene *s, int blk)
{
	return s->bakes[s->blocks[blk].bake].voxel;
}

static int map_point(const drape_povray_scene *s, int blk, const double y[3],
                     const double n[3], double x[3])
{
	double q[4];
	if (!map(s, blk, y, x, n ? q : NULL))
		return 0;
	if (n) {
		/* the remapped point is on the surface up to the offset grid's
		 * interpolation; a shadow ray leaving from just below it would
		 * hit its own surface */
		double up[3];
		ray_rotate(q, n, up);
		ray_lift(x, up, voxel_of(s, blk));
	}
	return 1;
}

static int gather_point(const drape_povray_scene *s, int blk, int lift,
                        const double y[3], double x[3], double n1[3],
                        double n2[3])
{
	double q[4];
	if (!map(s, blk, y, x, q))
		return 0;
	ray_rotate(q, n1, n1);
	ray_rotate(q, n2, n2);
	if (lift)
		ray_lift(x, n1, voxel_of(s, blk));
	return 1;
}

static int turn_ray(const drape_povray_scene *s, int blk, double ior,
                    const double from[3], const double incoming[3],
                    const double normal[3], double origin[3],
                    double direction[3])
{
	double x[3], q[4];
	if (!map(s, blk, origin, x, q))
		return 0;
	return ray_turn(x, q, ior, from, incoming, normal, voxel_of(s, blk),
	                origin, direction);
}

#define TEXT_OF(x) #x
#define VERSION_OF(a, b, c) TEXT_OF(a) "." TEXT_OF(b) "." TEXT_OF(c)

static int wants_scene_bake(const drape_povray_scene *s)
{
	for (size_t i = 0; i < s->block_count; i++)
		if (!s->blocks[i].bake_path)
			return 1;
	return 0;
}

static int block_uses_scene_bake(const drape_povray_scene *s, int block)
{
	if (block < 0 || (size_t)block >= s->block_count)
		return 0;
	return s->blocks[block].bake_path == NULL;
}

static const char *block_follow(const drape_povray_scene *s, int block,
                                drape_source_pos *pos)
{
	if (block < 0 || (size_t)block >= s->block_count)
		return NULL;
	return drape_edit_follow(s->blocks[block].edit, pos);
}

static void carry_block(drape_povray_scene *s, int block, const double m[12])
{
	if (block >= 0 && (size_t)block < s->block_count)
		drape_edit_carry(s->blocks[block].edit, m);
}

static int bake_scene(drape_povray_scene *s, const drape_surfaces *surfaces,
                      const char *const *idents, const char *options,
                      const char *output, const char *cache_dir, char *log,
                      size_t log_size, drape_povray_failure *f)
{
	scene_bake_text label, said, why;
	drape_bake *bake = NULL;
	int rc = scene_bake_run(surfaces, idents, options, output, cache_dir,
	                        &bake, &label, &said, &why);
	if (log && log_size)
		snprintf(log, log_size, "%s", said.text);
	if (rc) {
		fail(f, -1, why.text);
		return -1;
	}
	if (!bake)
		return 0;
	char *copy = strdup(label.text);
	if (!copy) {
		drape_bake_free(bake);
		fail(f, -1, "out of memory");
		return -1;
	}
	drape_bake_free(s->scene_bake);
	free(s->scene_bake_label);
	s->scene_bake = bake;
	s->scene_bake_label = copy;
	return 0;
}

static const drape_povray_api api = {
    DRAPE_POVRAY_ABI,
    VERSION_OF(DRAPE_VERSION_MAJOR, DRAPE_VERSION_MINOR, DRAPE_VERSION_PATCH),
    scene_new,
    scene_free,
    read_block,
    wants_scene_bake,
    bake_scene,
    solve,
    bind,
    warnings,
    block_of,
    part_count,
    part,
    map_point,
    gather_point,
    turn_ray,
    block_uses_scene_bake,
    block_follow,
    carry_block};

__attribute__((visibility("default"))) const drape_povray_api *
drape_povray_entry(unsigned abi)
{
	return abi == DRAPE_POVRAY_ABI ? &api : NULL;
}
