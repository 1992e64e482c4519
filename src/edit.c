/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The drape { } block in memory: builders, accessors, comparison. */
#include "edit_internal.h"

#include "error_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The one list of the components' names: the grammar, the writer and
 * the messages all come here.  Index i names bit 1 << i. */
static const char *const component_names[DRAPE_COMPONENT_COUNT] = {
    "shadow", "reflection", "refraction", "texture", "caustic", "indirect"};

const char *drape_component_name(unsigned component)
{
	for (unsigned i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		if (component == 1u << i)
			return component_names[i];
	return NULL;
}

static int component_index(unsigned component)
{
	for (int i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		if (component == 1u << i)
			return i;
	return -1;
}

static drape_source_pos pos_or_unknown(const drape_source_pos *pos)
{
	return pos ? *pos : (drape_source_pos){0, 0};
}

drape_edit *drape_edit_new(void)
{
	drape_edit *e = calloc(1, sizeof *e);
	if (!e)
		return NULL;
	e->w_distance = EDIT_DEFAULT_DISTANCE_WEIGHT;
	e->w_surface = EDIT_DEFAULT_SURFACE_WEIGHT;
	e->vcycles = EDIT_DEFAULT_VCYCLES;
	return e;
}

void drape_edit_free(drape_edit *e)
{
	if (!e)
		return;
	free(e->bake);
	free(e->follow);
	for (int i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		edit_objects_free(&e->objects[i]);
	for (size_t i = 0; i < e->light_count; i++)
		edit_objects_free(&e->light_objects[i]);
	free(e->light_objects);
	free(e->lights);
	free(e->light_pos);
	free(e->constraints);
	for (size_t i = 0; i < e->sketch_count; i++) {
		free((void *)e->sketches[i].from);
		free((void *)e->sketches[i].to);
	}
	free(e->sketches);
	free(e);
}

void edit_set_pos(drape_edit *e, int line, int column)
{
	e->pos.line = line;
	e->pos.column = column;
}

static int finite3(const double v[3])
{
	return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

drape_status drape_edit_set_bake(drape_edit *e, const char *path,
                                 const drape_source_pos *pos, drape_error *err)
{
	if (!e || !path || !path[0])
		return err_fail(err, DRAPE_E_INVALID, "empty bake path");
	char *copy = strdup(path);
	if (!copy)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	free(e->bake);
	e->bake = copy;
	e->bake_pos = pos_or_unknown(pos);
	return DRAPE_OK;
}

static drape_status add_light(drape_edit *e, int light,
                              const drape_source_pos *pos, drape_error *err)
{
	for (size_t i = 0; i < e->light_count; i++)
		if (e->lights[i] == light)
			return DRAPE_OK;
	int *l = realloc(e->lights, (e->light_count + 1) * sizeof *l);
	if (!l)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	e->lights = l;
	drape_source_pos *p =
	    realloc(e->light_pos, (e->light_count + 1) * sizeof *p);
	if (!p)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	e->light_pos = p;
	edit_objects *o =
	    realloc(e->light_objects, (e->light_count + 1) * sizeof *o);
	if (!o)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	e->light_objects = o;
	memset(&o[e->light_count], 0, sizeof *o);
	e->lights[e->light_count] = light;
	e->light_pos[e->light_count++] = pos_or_unknown(pos);
	return DRAPE_OK;
}

drape_status drape_edit_add_component(drape_edit *e, unsigned component,
                                      int light, const drape_source_pos *pos,
                                      drape_error *err)
{
	int i = component_index(component);
	if (!e || i < 0)
		return err_fail(err, DRAPE_E_INVALID, "unknown component");
	if (light < 0 || (light > 0 && component != DRAPE_SHADOW))
		return err_fail(err, DRAPE_E_INVALID,
		                "a light number goes with 'shadow' only");
	if (light > 0 && add_light(e, light, pos, err))
		return err ? err->code : DRAPE_E_NOMEM;
	if (!(e->components & component))
		e->component_pos[i] = pos_or_unknown(pos);
	e->components |= component;
	return DRAPE_OK;
}

/* An SDL identifier: a letter or '_', then letters, digits and '_'. */
static int is_identifier(const char *s)
{
	if (!isalpha((unsigned char)s[0]) && s[0] != '_')
		return 0;
	for (; *s; s++)
		if (!isalnum((unsigned char)*s) && *s != '_')
			return 0;
	return 1;
}

drape_status drape_edit_set_follow(drape_edit *e, const char *name,
                                   const drape_source_pos *pos,
                                   drape_error *err)
{
	if (!e || !name)
		return err_fail(err, DRAPE_E_INVALID, "no object name");
	if (strlen(name) > EDIT_MAX_OBJECT_NAME || !is_identifier(name))
		return err_fail(err, DRAPE_E_INVALID,
		                "an object name is an identifier of at most "
		                "%d letters, digits or '_'",
		                EDIT_MAX_OBJECT_NAME);
	char *copy = strdup(name);
	if (!copy)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	free(e->follow);
	e->follow = copy;
	e->follow_pos = pos_or_unknown(pos);
	return DRAPE_OK;
}

const char *drape_edit_follow(const drape_edit *e, drape_source_pos *pos)
{
	if (pos)
		*pos = e->follow_pos;
	return e->follow;
}

drape_status drape_edit_add_object(drape_edit *e, unsigned component, int light,
                                   const char *name,
                                   const drape_source_pos *pos,
                                   drape_error *err)
{
	if (!e || !name)
		return err_fail(err, DRAPE_E_INVALID, "no object name");
	if (!(component & EDIT_OBJECT_COMPONENTS) ||
	    drape_component_name(component) == NULL)
		return err_fail(
		    err, DRAPE_E_INVALID,
		    "only shadows, reflections, refractions and caustics "
		    "can be moved for named objects");
	if (strlen(name) > EDIT_MAX_OBJECT_NAME || !is_identifier(name))
		return err_fail(err, DRAPE_E_INVALID,
		                "an object name is an identifier of at most "
		                "%d letters, digits or '_'",
		                EDIT_MAX_OBJECT_NAME);
	edit_objects *o = edit_objects_of(e, component, light);
	if (!o || !(e->components & component))
		return err_fail(err, DRAPE_E_INVALID,
		                "name the %s%s before its objects",
		                drape_component_name(component),
		                light > 0 ? " and the light" : "");
	for (size_t i = 0; i < o->count; i++)
		if (strcmp(o->names[i], name) == 0)
			return DRAPE_OK; /* one object, named twice */
	if (o->count >= EDIT_MAX_OBJECTS)
		return err_fail(err, DRAPE_E_INVALID,
		                "at most %d objects in one element",
		                EDIT_MAX_OBJECTS);
	char *copy = strdup(name);
	char **names = realloc(o->names, (o->count + 1) * sizeof *names);
	if (names)
		o->names = names;
	drape_source_pos *p = realloc(o->pos, (o->count + 1) * sizeof *p);
	if (p)
		o->pos = p;
	if (!copy || !names || !p) {
		free(copy);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	o->names[o->count] = copy;
	o->pos[o->count++] = pos ? *pos : (drape_source_pos){0, 0};
	return DRAPE_OK;
}

static drape_status add_constraint(drape_edit *e, drape_constraint_kind kind,
                                   const double from[3], const double to[3],
                                   const drape_source_pos *pos,
                                   drape_error *err)
{
	if (!e || !finite3(from) || !finite3(to))
		return err_fail(err, DRAPE_E_INVALID,
		                "constraint points must be finite");
	if (e->constraint_count == e->constraint_capacity) {
		size_t cap =
		    e->constraint_capacity ? 2 * e->constraint_capacity : 8;
		drape_constraint *c = realloc(e->constraints, cap * sizeof *c);
		if (!c)
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		e->constraints = c;
		e->constraint_capacity = cap;
	}
	drape_constraint *c = &e->constraints[e->constraint_count++];
	c->kind = kind;
	memcpy(c->from, from, sizeof c->from);
	memcpy(c->to, to, sizeof c->to);
	c->pos = pos_or_unknown(pos);
	return DRAPE_OK;
}

drape_status drape_edit_add_drag(drape_edit *e, const double from[3],
                                 const double to[3],
                                 const drape_source_pos *pos, drape_error *err)
{
	return add_constraint(e, DRAPE_DRAG, from, to, pos, err);
}

drape_status drape_edit_move_target(drape_edit *e, size_t i, const double to[3],
                                    drape_error *err)
{
	if (!e || i >= e->constraint_count || !finite3(to) ||
	    e->constraints[i].kind != DRAPE_DRAG)
		return err_fail(err, DRAPE_E_INVALID,
		                "no drag %zu, or a target that is not finite",
		                i);
	memcpy(e->constraints[i].to, to, sizeof e->constraints[i].to);
	return DRAPE_OK;
}

drape_status drape_edit_remove_constraint(drape_edit *e, size_t i,
                                          drape_error *err)
{
	if (!e || i >= e->constraint_count)
		return err_fail(err, DRAPE_E_INVALID, "no constraint %zu", i);
	memmove(e->constraints + i, e->constraints + i + 1,
	        (e->constraint_count - i - 1) * sizeof *e->constraints);
	e->constraint_count--;
	return DRAPE_OK;
}

drape_status drape_edit_add_pin(drape_edit *e, const double at[3],
                                const drape_source_pos *pos, drape_error *err)
{
	return add_constraint(e, DRAPE_PIN, at, at, pos, err);
}

drape_status drape_edit_set_region(drape_edit *e, const double center[3],
                                   double radius, int geodesic,
                                   const drape_source_pos *pos,
                                   drape_error *err)
{
	if (!e || !finite3(center) || !(radius > 0) || !isfinite(radius))
		return err_fail(err, DRAPE_E_INVALID,
		                "a region needs a finite centre and a positive "
		                "radius");
	e->region.present = 1;
	memcpy(e->region.center, center, sizeof e->region.center);
	e->region.radius = radius;
	e->region.geodesic = geodesic != 0;
	e->region.pos = pos_or_unknown(pos);
	return DRAPE_OK;
}

drape_status drape_edit_add_sketch(drape_edit *e, const double *from,
                                   size_t from_count, const double *to,
                                   size_t to_count, int samples,
                                   const drape_source_pos *pos,
                                   drape_error *err)
{
	if (!e || from_count < 2 || to_count < 2)
		return err_fail(err, DRAPE_E_INVALID,
		                "a sketch needs at least two control points "
		                "per curve");
	if (from_count > EDIT_MAX_SKETCH_POINTS ||
	    to_count > EDIT_MAX_SKETCH_POINTS)
		return err_fail(err, DRAPE_E_INVALID,
		                "a sketch curve has at most %d control points",
		                EDIT_MAX_SKETCH_POINTS);
	if (samples < 2 || samples > EDIT_MAX_SKETCH_SAMPLES)
		return err_fail(err, DRAPE_E_INVALID,
		                "sketch samples must be in 2..%d",
		                EDIT_MAX_SKETCH_SAMPLES);
	for (size_t i = 0; i < from_count; i++)
		if (!finite3(from + 3 * i))
			return err_fail(err, DRAPE_E_INVALID,
			                "sketch points must be finite");
	for (size_t i = 0; i < to_count; i++)
		if (!finite3(to + 3 * i))
			return err_fail(err, DRAPE_E_INVALID,
			                "sketch points must be finite");
	drape_sketch *s =
	    realloc(e->sketches, (e->sketch_count + 1) * sizeof *s);
	if (!s)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	e->sketches = s;
	double *f = malloc(3 * from_count * sizeof *f);
	double *t = malloc(3 * to_count * sizeof *t);
	if (!f || !t) {
		free(f);
		free(t);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	memcpy(f, from, 3 * from_count * sizeof *f);
	memcpy(t, to, 3 * to_count * sizeof *t);
	drape_sketch *k = &e->sketches[e->sketch_count++];
	k->from = f;
	k->to = t;
	k->from_count = from_count;
	k->to_count = to_count;
	k->samples = samples;
	k->pos = pos_or_unknown(pos);
	return DRAPE_OK;
}

drape_status drape_edit_remove_sketch(drape_edit *e, size_t i, drape_error *err)
{
	if (!e || i >= e->sketch_count)
		return err_fail(err, DRAPE_E_INVALID, "no sketch %zu", i);
	free((void *)e->sketches[i].from);
	free((void *)e->sketches[i].to);
	memmove(e->sketches + i, e->sketches + i + 1,
	        (e->sketch_count - i - 1) * sizeof *e->sketches);
	e->sketch_count--;
	return DRAPE_OK;
}

void drape_edit_clear_region(drape_edit *e)
{
	if (e)
		memset(&e->region, 0, sizeof e->region);
}

drape_status drape_edit_set_weights(drape_edit *e, double distance,
                                    double surface, drape_error *err)
{
	if (!e || !(distance >= 0 && distance <= 1) ||
	    !(surface >= 0 && surface <= 1))
		return err_fail(err, DRAPE_E_INVALID,
		                "weights must be in [0, 1]");
	e->w_distance = distance;
	e->w_surface = surface;
	return DRAPE_OK;
}

drape_status drape_edit_set_vcycles(drape_edit *e, int vcycles,
                                    drape_error *err)
{
	if (!e || vcycles < 1 || vcycles > 1000)
		return err_fail(err, DRAPE_E_INVALID,
		                "vcycles must be in 1..1000");
	e->vcycles = vcycles;
	return DRAPE_OK;
}

const char *drape_edit_bake(const drape_edit *e)
{
	return e->bake;
}
unsigned drape_edit_components(const drape_edit *e)
{
	return e->components;
}

size_t drape_edit_shadow_lights(const drape_edit *e, const int **lights)
{
	if (lights)
		*lights = e->lights;
	return e->light_count;
}

size_t drape_edit_constraint_count(const drape_edit *e)
{
	return e->constraint_count;
}

const drape_constraint *drape_edit_constraint(const drape_edit *e, size_t i)
{
	return i < e->constraint_count ? &e->constraints[i] : NULL;
}

size_t drape_edit_sketch_count(const drape_edit *e)
{
	return e->sketch_count;
}

const drape_sketch *drape_edit_sketch(const drape_edit *e, size_t i)
{
	return i < e->sketch_count ? &e->sketches[i] : NULL;
}

const drape_region *drape_edit_region(const drape_edit *e)
{
	return e->region.present ? &e->region : NULL;
}

void drape_edit_weights(const drape_edit *e, double *distance, double *surface)
{
	if (distance)
		*distance = e->w_distance;
	if (surface)
		*surface = e->w_surface;
}

int drape_edit_vcycles(const drape_edit *e)
{
	return e->vcycles;
}
drape_source_pos drape_edit_pos(const drape_edit *e)
{
	return e->pos;
}
drape_source_pos drape_edit_bake_pos(const drape_edit *e)
{
	return e->bake_pos;
}

drape_source_pos drape_edit_component_pos(const drape_edit *e,
                                          unsigned component, int light)
{
	if (light > 0 && component == DRAPE_SHADOW) {
		for (size_t i = 0; i < e->light_count; i++)
			if (e->lights[i] == light)
				return e->light_pos[i];
		return (drape_source_pos){0, 0};
	}
	int i = component_index(component);
	if (i < 0 || !(e->components & component))
		return (drape_source_pos){0, 0};
	return e->component_pos[i];
}

/* Equal values (so -0 equals 0, which the writer prints as 0). */
static int same3(const double *a, const double *b, size_t n)
{
	for (size_t i = 0; i < 3 * n; i++)
		if (a[i] != b[i])
			return 0;
	return 1;
}

int drape_edit_equal(const drape_edit *a, const drape_edit *b)
{
	if ((a->bake == NULL) != (b->bake == NULL) ||
	    (a->bake && strcmp(a->bake, b->bake) != 0))
		return 0;
	if ((a->follow == NULL) != (b->follow == NULL) ||
	    (a->follow && strcmp(a->follow, b->follow) != 0))
		return 0;
	if (a->components != b->components ||
	    a->light_count != b->light_count ||
	    a->constraint_count != b->constraint_count ||
	    a->sketch_count != b->sketch_count ||
	    a->w_distance != b->w_distance || a->w_surface != b->w_surface ||
	    a->vcycles != b->vcycles || a->region.present != b->region.present)
		return 0;
	for (size_t i = 0; i < a->light_count; i++)
		if (a->lights[i] != b->lights[i] ||
		    !edit_objects_equal(&a->light_objects[i],
		                        &b->light_objects[i]))
			return 0;
	/* the shadow of every light counts only where no light is named:
	 * the writer leaves it out otherwise */
	for (int i = a->light_count ? 1 : 0; i < DRAPE_COMPONENT_COUNT; i++)
		if (!edit_objects_equal(&a->objects[i], &b->objects[i]))
			return 0;
	for (size_t i = 0; i < a->constraint_count; i++) {
		const drape_constraint *p = &a->constraints[i],
		                       *q = &b->constraints[i];
		if (p->kind != q->kind || !same3(p->from, q->from, 1) ||
		    !same3(p->to, q->to, 1))
			return 0;
	}
	for (size_t i = 0; i < a->sketch_count; i++) {
		const drape_sketch *p = &a->sketches[i], *q = &b->sketches[i];
		if (p->from_count != q->from_count ||
		    p->to_count != q->to_count || p->samples != q->samples ||
		    !same3(p->from, q->from, p->from_count) ||
		    !same3(p->to, q->to, p->to_count))
			return 0;
	}
	if (a->region.present &&
	    (!same3(a->region.center, b->region.center, 1) ||
	     a->region.radius != b->region.radius ||
	     a->region.geodesic != b->region.geodesic))
		return 0;
	return 1;
}

/* ---- lists ------------------------------------------------------------- */

drape_edit_list *drape_edit_list_new(void)
{
	return calloc(1, sizeof(drape_edit_list));
}

drape_status drape_edit_list_add(drape_edit_list *l, drape_edit *e,
                                 drape_error *err)
{
	if (!l || !e)
		return err_fail(err, DRAPE_E_INVALID, "no list or edit");
	if (l->count == l->capacity) {
		size_t cap = l->capacity ? 2 * l->capacity : 4;
		drape_edit **p = realloc(l->edits, cap * sizeof *p);
		if (!p)
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		l->edits = p;
		l->capacity = cap;
	}
	l->edits[l->count++] = e;
	return DRAPE_OK;
}

size_t drape_edit_list_count(const drape_edit_list *l)
{
	return l->count;
}

drape_edit *drape_edit_list_get(const drape_edit_list *l, size_t i)
{
	return i < l->count ? l->edits[i] : NULL;
}

void drape_edit_list_free(drape_edit_list *l)
{
	if (!l)
		return;
	for (size_t i = 0; i < l->count; i++)
		drape_edit_free(l->edits[i]);
	free(l->edits);
	free(l);
}
