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
#define EDIT_STR_(x) #x
#define EDIT_STR(x) EDIT_STR_(x)

struct drape_edit {
	char *bake;
	drape_source_pos bake_pos;
	unsigned components;
	drape_source_pos component_pos[DRAPE_COMPONENT_COUNT]; /* first named */
	size_t light_count;
	int *lights;
	drape_source_pos *light_pos; /* where each light was first named */
	size_t constraint_count, constraint_capacity;
	drape_constraint *constraints;
	size_t sketch_count;
	drape_sketch *sketches; /* from/to arrays owned */
	drape_region region;
	double w_distance, w_surface;
	int vcycles;
	drape_source_pos pos;
};

struct drape_edit_list {
	size_t count, capacity;
	drape_edit **edits;
};

void edit_set_pos(drape_edit *e, int line, int column);

#endif
