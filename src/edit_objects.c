/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Per-object edits: the lists of objects whose shadow, reflection or
 * refraction a component element moves (`shadow light 1 object Chair,
 * Table`).  The names are the identifiers the scene #declared the objects
 * with; only povray-drape resolves them, the solver never needs them.
 * The builder that checks a name is edit.c's drape_edit_add_object. */
#include "edit_internal.h"

#include "error_internal.h"

#include <stdlib.h>
#include <string.h>

void edit_objects_free(edit_objects *o)
{
	for (size_t i = 0; i < o->count; i++)
		free(o->names[i]);
	free(o->names);
	free(o->pos);
	memset(o, 0, sizeof *o);
}

int edit_objects_equal(const edit_objects *a, const edit_objects *b)
{
	if (a->count != b->count)
		return 0;
	for (size_t i = 0; i < a->count; i++)
		if (strcmp(a->names[i], b->names[i]) != 0)
			return 0;
	return 1;
}

edit_objects *edit_objects_of(const drape_edit *e, unsigned component,
                              int light)
{
	if (light > 0) {
		if (component != DRAPE_SHADOW)
			return NULL;
		for (size_t i = 0; i < e->light_count; i++)
			if (e->lights[i] == light)
				return &e->light_objects[i];
		return NULL;
	}
	for (int i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		if (component == 1u << i)
			return (edit_objects *)&e->objects[i];
	return NULL;
}

size_t drape_edit_objects(const drape_edit *e, unsigned component, int light,
                          const char *const **names,
                          const drape_source_pos **pos)
{
	const edit_objects *o = e ? edit_objects_of(e, component, light) : NULL;
	if (names)
		*names = o ? (const char *const *)o->names : NULL;
	if (pos)
		*pos = o ? o->pos : NULL;
	return o ? o->count : 0;
}
