/* SPDX-License-Identifier: GPL-3.0-or-later */
/* A solution's data and its lifetime: the solver (solve.c) and the file
 * reader (vdb/vdb_file.cpp) fill what solution_alloc made. */
#include "solver_internal.h"

#include <stdlib.h>
#include <string.h>

drape_solution *solution_alloc(size_t count)
{
	drape_solution *s = calloc(1, sizeof *s);
	if (!s)
		return NULL;
	size_t m = count ? count : 1;
	s->count = count;
	s->rx = malloc(m * sizeof(float));
	s->ry = malloc(m * sizeof(float));
	s->rz = malloc(m * sizeof(float));
	s->x = malloc(m * sizeof(float));
	s->y = malloc(m * sizeof(float));
	s->z = malloc(m * sizeof(float));
	s->q = malloc(4 * m * sizeof(float));
	s->level = malloc(m * sizeof(int32_t));
	if (!s->rx || !s->ry || !s->rz || !s->x || !s->y || !s->z || !s->q ||
	    !s->level) {
		drape_solution_free(s);
		return NULL;
	}
	return s;
}

void drape_solution_free(drape_solution *s)
{
	if (!s)
		return;
	free(s->rx);
	free(s->ry);
	free(s->rz);
	free(s->x);
	free(s->y);
	free(s->z);
	free(s->q);
	free(s->level);
	free(s);
}

void drape_solution_get_points(const drape_solution *s,
                               drape_solution_points *o)
{
	o->count = s->count;
	o->rest_x = s->rx;
	o->rest_y = s->ry;
	o->rest_z = s->rz;
	o->x = s->x;
	o->y = s->y;
	o->z = s->z;
	o->q = s->q;
	o->level = s->level;
	o->components = s->components;
	o->r_M = s->r_M;
}
