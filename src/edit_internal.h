/* SPDX-License-Identifier: GPL-3.0-or-later */
#ifndef DRAPE_EDIT_INTERNAL_H
#define DRAPE_EDIT_INTERNAL_H

#include "drape.h"

#define EDIT_DEFAULT_DISTANCE_WEIGHT 0.3
#define EDIT_DEFAULT_SURFACE_WEIGHT 1.0
#define EDIT_DEFAULT_VCYCLES 10
#define EDIT_DEFAULT_SKETCH_SAMPLES 16
#define EDIT_MAX_SKETCH_SAMPLES 4096
#define EDIT_MAX_SKETCH_POINTS 1024 /* control points per curve */
/* Drags and pins in one block, and blocks in one file: each block is a
 * solve of its own, and a file of thousands of blocks only exhausts
 * memory; the limits say so at the line that passes them. */
#define EDIT_MAX_CONSTRAINTS 65536
#define EDIT_MAX_BLOCKS 256
/* Object names in one element's list, and their length (POV-Ray's
 * identifiers are at most 40 characters). */
#define EDIT_MAX_OBJECTS 4096
#define EDIT_MAX_OBJECT_NAME 63
/* The components whose signal can be limited to named objects: those
 * other objects cast or redirect onto the receiver (shadows,
 * reflections, refractions, caustics). */
#define EDIT_OBJECT_COMPONENTS                                                 \
	(DRAPE_SHADOW | DRAPE_REFLECTION | DRAPE_REFRACTION | DRAPE_CAUSTIC)
#define EDIT_STR_(x) #x
#define EDIT_STR(x) EDIT_STR_(x)

/* The objects one component (or one light's shadow) is limited to; none:
 * the whole component. */
typedef struct edit_objects {
	size_t count;
	char **names;
	drape_source_pos *pos;
} edit_objects;

struct drape_edit {
	char *bake;
	drape_source_pos bake_pos;
	unsigned components;
	drape_source_pos component_pos[DRAPE_COMPONENT_COUNT]; /* first named */
	size_t light_count;
	int *lights;
	drape_source_pos *light_pos; /* where each light was first named */
	/* per component (for shadows: of every light), and per light */
	edit_objects objects[DRAPE_COMPONENT_COUNT];
	edit_objects *light_objects;
	size_t constraint_count, constraint_capacity;
	drape_constraint *constraints;
	size_t sketch_count;
	drape_sketch *sketches; /* from/to arrays owned */
	drape_region region;
	double w_distance, w_surface;
	int vcycles;
	char *follow; /* the object the positions move with, or NULL */
	drape_source_pos follow_pos;
	drape_source_pos pos;
};

struct drape_edit_list {
	size_t count, capacity;
	drape_edit **edits;
};

void edit_set_pos(drape_edit *e, int line, int column);

/* edit_objects.c */
void edit_objects_free(edit_objects *o);
int edit_objects_equal(const edit_objects *a, const edit_objects *b);
/* The list of (component, light), NULL when there is none. */
edit_objects *edit_objects_of(const drape_edit *e, unsigned component,
                              int light);

#endif
