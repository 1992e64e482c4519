/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _POSIX_C_SOURCE 200809L
#include "scene_bake.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

/* the share of an object on walls thinner than two voxels that is worth
 * a warning: a floor or a table top, not a few coincident faces of a CSG */
#define THIN_WARNING 0.1

typedef struct request {
	drape_bake_options opt;
	int has_box;
	double box[6];
	char only[512], exclude[512]; /* comma lists */
	int progress;
	int cache_read_only; /* cache=read: a bake missing from the cache is
	                      * an error (a farm's frames; the bake job
	                      * writes the cache) */
} request;

static void say(scene_bake_text *t, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(t->text, sizeof t->text, fmt, ap);
	va_end(ap);
}

static int parse_number(const char *key, const char *v, double lo, double hi,
                        double *out, scene_bake_text *why)
{
	char *end = NULL;
	errno = 0;
	double d = strtod(v, &end);
	if (errno || end == v || *end || !(d >= lo && d <= hi)) {
		say(why, "%s wants a number in %g..%g, not '%s'", key, lo, hi,
		    v);
		return -1;
	}
	*out = d;
	return 0;
}

static int parse_box(const char *v, double box[6], scene_bake_text *why)
{
	char *end = NULL;
	const char *p = v;
	for (int k = 0; k < 6; k++) {
		errno = 0;
		box[k] = strtod(p, &end);
		if (errno || end == p || !isfinite(box[k]) ||
		    (k < 5 && *end != ',') || (k == 5 && *end)) {
			say(why,
			    "box wants six numbers x0,y0,z0,x1,y1,z1, not '%s'",
			    v);
			return -1;
		}
		p = end + 1;
	}
	return 0;
}

static int parse_request(const char *options, request *r, scene_bake_text *why)
{
	memset(r, 0, sizeof *r);
	drape_bake_options_init(&r->opt);
	if (!options)
		return 0;
	char *copy = strdup(options), *save = NULL;
	if (!copy) {
		say(why, "out of memory");
		return -1;
	}
	int rc = 0;
	for (char *tok = strtok_r(copy, " ", &save); tok && !rc;
	     tok = strtok_r(NULL, " ", &save)) {
		char *eq = strchr(tok, '=');
		if (!eq) {
			say(why, "bake option '%s' has no value", tok);
			rc = -1;
			break;
		}
		*eq = '\0';
		const char *v = eq + 1;
		double d = 0;
		if (!strcmp(tok, "resolution")) {
			rc = parse_number(tok, v, DRAPE_RESOLUTION_MIN,
			                  DRAPE_RESOLUTION_MAX, &d, why);
			r->opt.resolution = (int)d;
		} else if (!strcmp(tok, "band")) {
			rc = parse_number(tok, v, DRAPE_BAND_MIN,
			                  DRAPE_BAND_MAX, &r->opt.band, why);
		} else if (!strcmp(tok, "r0")) {
			rc = parse_number(tok, v, 0, 1e300, &r->opt.r0, why);
		} else if (!strcmp(tok, "levels")) {
			rc = parse_number(tok, v, 0, DRAPE_LEVELS_MAX, &d, why);
			r->opt.levels = (int)d;
		} else if (!strcmp(tok, "points")) {
			rc = parse_number(tok, v, 0, 1e8, &d, why);
			r->opt.points = (uint64_t)d;
		} else if (!strcmp(tok, "seed")) {
			rc = parse_number(tok, v, 0, 9e15, &d, why);
			r->opt.seed = (uint64_t)d;
		} else if (!strcmp(tok, "threads")) {
			rc = parse_number(tok, v, 0, 1024, &d, why);
			r->opt.threads = (int)d;
		} else if (!strcmp(tok, "progress")) {
			r->progress = strcmp(v, "0") != 0;
		} else if (!strcmp(tok, "cache")) {
			if (strcmp(v, "read") && strcmp(v, "write")) {
				say(why,
				    "bake option cache=%s: 'read' or "
				    "'write'",
				    v);
				rc = -1;
			}
			r->cache_read_only = !strcmp(v, "read");
		} else if (!strcmp(tok, "box")) {
			rc = parse_box(v, r->box, why);
			r->has_box = 1;
		} else if (!strcmp(tok, "only") || !strcmp(tok, "exclude")) {
			char *dst = tok[0] == 'o' ? r->only : r->exclude;
			size_t room = sizeof r->only;
			if (strlen(v) >= room) {
				say(why, "%s: too many names", tok);
				rc = -1;
			} else
				memcpy(dst, v, strlen(v) + 1);
		} else {
			say(why, "unknown bake option '%s'", tok);
			rc = -1;
		}
	}
	free(copy);
	return rc;
}

/* Is name one of the comma list's? */
static int listed(const char *list, const char *name)
{
	size_t n = strlen(name);
	for (const char *p = list; *p;) {
		const char *comma = strchr(p, ',');
		size_t len = comma ? (size_t)(comma - p) : strlen(p);
		if (n && len == n && !strncmp(p, name, n))
			return 1;
		p += len + (comma != NULL);
	}
	return 0;
}

/* A name of the list no object has. */
static const char *unmatched(const char *list, const char *const *idents,
                             size_t count, char *buf, size_t size)
{
	for (const char *p = list; *p;) {
		const char *comma = strchr(p, ',');
		size_t len = comma ? (size_t)(comma - p) : strlen(p);
		if (len >= size)
			len = size - 1;
		memcpy(buf, p, len);
		buf[len] = '\0';
		int found = 0;
		for (size_t i = 0; i < count && !found; i++)
			found = idents[i] && !strcmp(idents[i], buf);
		if (!found && len)
			return buf;
		p += len + (comma != NULL);
	}
	return NULL;
}

/* The chosen objects, as surfaces of their own. */
typedef struct chosen {
	const drape_surfaces *all;
	size_t *index;
	drape_surface_object *objects;
	drape_surfaces surfaces;
} chosen;

static int chosen_intersect(void *user, int thread, size_t object,
                            const double o[3], const double d[3], double t_max,
                            drape_surface_hit *hits, int cap)
{
	const chosen *c = user;
	return c->all->intersect(c->all->user, thread, c->index[object], o, d,
	                         t_max, hits, cap);
}

static int chosen_hidden(void *user, int thread, size_t object,
                         const double p[3])
{
	const chosen *c = user;
	return c->all->hidden(c->all->user, thread, c->index[object], p);
}

static int choose(const drape_surfaces *all, const char *const *idents,
                  const request *r, chosen *c, scene_bake_text *why)
{
	memset(c, 0, sizeof *c);
	char buf[256];
	const char *missing = NULL;
	if (r->only[0])
		missing = unmatched(r->only, idents, all->object_count, buf,
		                    sizeof buf);
	if (!missing && r->exclude[0])
		missing = unmatched(r->exclude, idents, all->object_count, buf,
		                    sizeof buf);
	if (missing) {
		say(why,
		    "no top-level object of the scene was written as object { "
		    "%s }",
		    missing);
		return -1;
	}
	c->all = all;
	c->index = malloc((all->object_count + 1) * sizeof *c->index);
	c->objects = malloc((all->object_count + 1) * sizeof *c->objects);
	if (!c->index || !c->objects) {
		say(why, "out of memory");
		return -1;
	}
	size_t n = 0;
	for (size_t i = 0; i < all->object_count; i++) {
		const char *id = idents && idents[i] ? idents[i] : "";
		if ((r->only[0] && !listed(r->only, id)) ||
		    listed(r->exclude, id))
			continue;
		c->index[n] = i;
		c->objects[n++] = all->objects[i];
	}
	c->surfaces = *all;
	c->surfaces.object_count = n;
	c->surfaces.objects = c->objects;
	c->surfaces.intersect = chosen_intersect;
	c->surfaces.hidden = all->hidden ? chosen_hidden : NULL;
	c->surfaces.user = c;
	if (n == 0) {
		say(why, "no object left to bake");
		return -1;
	}
	return 0;
}

static int show_progress(void *user, const char *phase, uint64_t done,
                         uint64_t total)
{
	(void)user;
	fprintf(stderr, "\rdrape: %-8s %3d%%", phase,
	        total ? (int)(100 * done / total) : 0);
	return 0;
}

static double seconds(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void cache_folder_make(const char *path)
{
	char dir[4096];
	snprintf(dir, sizeof dir, "%s", path);
	char *slash = strrchr(dir, '/');
	if (!slash || slash == dir)
		return;
	*slash = '\0';
	/* mostly there already; a failure shows at the write */
	mkdir(dir, 0777);
}

int scene_bake_run(const drape_surfaces *surfaces, const char *const *idents,
                   const char *options, const char *output,
                   const char *cache_prefix, drape_bake **out,
                   scene_bake_text *label, scene_bake_text *log,
                   scene_bake_text *why)
{
	*out = NULL;
	label->text[0] = log->text[0] = why->text[0] = '\0';
	request r;
	chosen c;
	memset(&c, 0, sizeof c);
	if (parse_request(options, &r, why) ||
	    choose(surfaces, idents, &r, &c, why)) {
		free(c.index);
		free(c.objects);
		return -1;
	}
	/* the box of the whole scene, whichever objects are baked in it */
	if (!r.has_box && (r.only[0] || r.exclude[0])) {
		drape_error berr;
		if (drape_surfaces_box(surfaces, r.box, &berr)) {
			say(why, "%s", berr.message);
			free(c.index);
			free(c.objects);
			return -1;
		}
		r.has_box = 1;
	}
	drape_progress hook = {r.progress ? show_progress : NULL, NULL};
	double t0 = seconds();
	drape_error err;
	drape_scan *scan = NULL;
	drape_bake *bake = NULL;
	int rc = -1;
	if (drape_scan_surfaces(&c.surfaces, r.has_box ? r.box : NULL, &r.opt,
	                        &hook, &scan, &err)) {
		say(why, "%s", err.message);
		goto done;
	}
	char path[4096 + 64];
	int cached = 0;
	if (!output) {
		snprintf(path, sizeof path, "%s-%016" PRIx64 ".vdb",
		         cache_prefix, drape_scan_key(scan));
		cached = drape_bake_read(path, &bake, &err) == DRAPE_OK;
		if (!cached && r.cache_read_only) {
			say(why,
			    "the scene's bake is not in the cache (%s), and "
			    "cache=read: bake it first (drape farm's bake "
			    "job does)",
			    path);
			goto done;
		}
	}
	if (!bake && drape_bake_scan(scan, &hook, &bake, &err)) {
		say(why, "%s", err.message);
		goto done;
	}
	if (r.progress)
		fputc('\n', stderr);
	const char *target = output ? output : path;
	snprintf(label->text, sizeof label->text, "%s", target);
	if (cached) {
		say(log, "drape: the scene's bake, unchanged: %s", path);
	} else {
		if (!output)
			cache_folder_make(cache_prefix);
		drape_error werr;
		int written = drape_bake_write(bake, target, &werr) == DRAPE_OK;
		if (!written && output) {
			say(why, "%s", werr.message);
			goto done;
		}
		size_t samples = 0;
		for (size_t i = 0; i < c.surfaces.object_count; i++)
			samples += drape_scan_object_samples(scan, i, NULL);
		say(log,
		    "drape: baked the scene's %zu objects (%zu surface samples) "
		    "in %.2f s%s%s",
		    c.surfaces.object_count, samples, seconds() - t0,
		    written ? " into " : "; not kept: ",
		    written ? target : werr.message);
	}
	/* an object no ray met in the box has nothing baked: say which */
	for (size_t i = 0; i < c.surfaces.object_count; i++) {
		int clipped = 0;
		if (drape_scan_object_samples(scan, i, &clipped))
			continue;
		size_t used = strlen(log->text);
		snprintf(log->text + used, sizeof log->text - used,
		         "\ndrape: warning: %s has no surface inside the bake "
		         "box%s; nothing of it is baked",
		         c.objects[i].name ? c.objects[i].name : "an object",
		         clipped == 2 ? " (a backdrop, cut by the box)" : "");
	}
	/* a wall thinner than two voxels (or a gap that narrow): its sides
	 * mix in the grid */
	double box[6], side = 0;
	drape_scan_box(scan, box);
	for (int a = 0; a < 3; a++)
		side = fmax(side, box[a + 3] - box[a]);
	const double voxel = side / r.opt.resolution;
	for (size_t i = 0; i < c.surfaces.object_count; i++) {
		double thickness = 0;
		double share = drape_scan_object_thin(scan, i, &thickness);
		if (!(share >= THIN_WARNING))
			continue;
		/* two voxels and a tenth within the typical thickness */
		double enough =
		    ceil(2.2 * voxel / thickness * r.opt.resolution);
		char advice[96] = "make it thicker";
		if (enough <= 8192)
			snprintf(
			    advice, sizeof advice,
			    "bake it at resolution %.0f or more, or make it "
			    "thicker",
			    enough);
		size_t used = strlen(log->text);
		snprintf(log->text + used, sizeof log->text - used,
		         "\ndrape: warning: %s has sides closer than two "
		         "voxels (%.3g apart, typically; the voxel %.3g) over "
		         "%.0f %% of its surface: a thin wall or a narrow gap, "
		         "whose two sides an edit there mixes; %s",
		         c.objects[i].name ? c.objects[i].name : "an object",
		         thickness, voxel, 100 * share, advice);
	}

	if (output) {
		drape_bake_free(bake);
		bake = NULL;
	}
	*out = bake;
	bake = NULL;
	rc = 0;
done:
	drape_bake_free(bake);
	drape_scan_free(scan);
	free(c.index);
	free(c.objects);
	return rc;
}
