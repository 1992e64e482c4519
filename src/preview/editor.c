/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's edit.  Undo keeps whole snapshots of the file's
 * canonical text: a drape file is a few hundred bytes, and a snapshot
 * restores exactly what was there (parsing the canonical form gives an
 * equal edit).  While a handle is dragged, each solve starts from the
 * previous solution (the warm start), as the paper's interactive loop.
 */
#include "editor.h"

#include "atomic_file.h"
#include "error_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static double now_ms(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

static drape_edit *current(const editor *ed)
{
	return drape_edit_list_get(ed->list, ed->index);
}

/* The first block that moves shadows; one is added when there is none. */
static drape_status pick_block(editor *ed, drape_error *err)
{
	for (size_t i = 0; i < drape_edit_list_count(ed->list); i++)
		if (drape_edit_components(drape_edit_list_get(ed->list, i)) &
		    DRAPE_SHADOW) {
			ed->index = i;
			return DRAPE_OK;
		}
	drape_edit *e = drape_edit_new();
	if (!e)
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory");
	if (drape_edit_set_bake(e, ed->bake_path, err) ||
	    drape_edit_add_component(e, DRAPE_SHADOW, 0, err)) {
		drape_edit_free(e);
		return err->code;
	}
	ed->index = drape_edit_list_count(ed->list);
	return drape_edit_list_add(ed->list, e, err);
}

/* Solves the block (warm from the last solution) and rebuilds its map. */
static drape_status solve(editor *ed, int warm, drape_error *err)
{
	double t0 = now_ms();
	drape_map_free(ed->map);
	ed->map = NULL;
	drape_edit *e = current(ed);
	if (!drape_edit_constraint_count(e) && !drape_edit_sketch_count(e)) {
		drape_solution_free(ed->solution);
		ed->solution = NULL;
		return DRAPE_OK;
	}
	drape_solve_options so;
	drape_solve_options_init(&so);
	drape_solution *sol = NULL;
	drape_status st = drape_solve(ed->solver, e, ed->path,
	                              warm ? ed->solution : NULL, &so, &sol,
	                              NULL, err);
	if (st)
		return st;
	drape_solution_free(ed->solution);
	ed->solution = sol;
	drape_map_options mo;
	drape_map_options_init(&mo);
	mo.tabulate = 1;
	st = drape_map_new(ed->bake, sol, &mo, &ed->map, err);
	ed->solve_ms = now_ms() - t0;
	return st;
}

drape_status editor_open(editor *ed, const drape_bake *bake,
                         const char *bake_path, const char *path,
                         drape_error *err)
{
	memset(ed, 0, sizeof *ed);
	ed->bake = bake;
	ed->bake_path = bake_path;
	ed->path = path;
	ed->dragging = -1;
	struct stat sb;
	drape_status st;
	if (stat(path, &sb) == 0)
		st = drape_edits_read(path, &ed->list, err);
	else
		st = (ed->list = drape_edit_list_new()) ? DRAPE_OK
		                                         : drape_fail(err, DRAPE_E_NOMEM, "out of memory");
	if (!st)
		st = pick_block(ed, err);
	if (!st)
		st = drape_solver_new(bake, 0, &ed->solver, err);
	if (!st)
		st = solve(ed, 0, err);
	if (st)
		editor_close(ed);
	return st;
}

static void free_stack(char **stack, size_t count)
{
	for (size_t i = 0; i < count; i++)
		free(stack[i]);
	free(stack);
}

void editor_close(editor *ed)
{
	drape_map_free(ed->map);
	drape_solution_free(ed->solution);
	drape_solver_free(ed->solver);
	drape_edit_list_free(ed->list);
	free_stack(ed->undo, ed->undo_count);
	free_stack(ed->redo, ed->redo_count);
	memset(ed, 0, sizeof *ed);
	ed->dragging = -1;
}

static drape_status push(char ***stack, size_t *count, size_t *cap,
                         char *text, drape_error *err)
{
	if (*count == *cap) {
		size_t n = *cap ? 2 * *cap : 16;
		char **s = realloc(*stack, n * sizeof *s);
		if (!s) {
			free(text);
			return drape_fail(err, DRAPE_E_NOMEM, "out of memory");
		}
		*stack = s;
		*cap = n;
	}
	(*stack)[(*count)++] = text;
	return DRAPE_OK;
}

static drape_status snapshot(const editor *ed, char **text, drape_error *err)
{
	return drape_edits_format(ed->list, text, err);
}

/* Replaces the file's blocks by a snapshot's. */
static drape_status restore(editor *ed, const char *text, drape_error *err)
{
	drape_edit_list *l = NULL;
	drape_status st = drape_edits_parse(text, strlen(text), ed->path, &l, err);
	if (st)
		return st;
	drape_edit_list_free(ed->list);
	ed->list = l;
	ed->dragging = -1;
	ed->dirty = 1;
	st = pick_block(ed, err);
	return st ? st : solve(ed, 0, err);
}

drape_status editor_add_drag(editor *ed, const double from[3],
                             const double to[3], drape_error *err)
{
	char *text;
	drape_status st = snapshot(ed, &text, err);
	if (!st)
		st = push(&ed->undo, &ed->undo_count, &ed->undo_cap, text, err);
	if (st)
		return st;
	free_stack(ed->redo, ed->redo_count);
	ed->redo = NULL;
	ed->redo_count = ed->redo_cap = 0;
	drape_edit *e = current(ed);
	st = drape_edit_add_drag(e, from, to, NULL, err);
	if (st)
		return st;
	ed->dragging = (long)drape_edit_constraint_count(e) - 1;
	ed->dirty = 1;
	return solve(ed, 1, err);
}

drape_status editor_move_target(editor *ed, const double to[3],
                                drape_error *err)
{
	if (ed->dragging < 0)
		return DRAPE_OK;
	drape_status st =
	    drape_edit_move_target(current(ed), (size_t)ed->dragging, to, err);
	return st ? st : solve(ed, 1, err);
}

void editor_end_drag(editor *ed)
{
	ed->dragging = -1;
}

/* One step from one stack to the other. */
static drape_status step(editor *ed, char ***from, size_t *from_count,
                         char ***to, size_t *to_count, size_t *to_cap,
                         drape_error *err)
{
	if (!*from_count)
		return DRAPE_OK;
	char *now;
	drape_status st = snapshot(ed, &now, err);
	if (!st)
		st = push(to, to_count, to_cap, now, err);
	if (st)
		return st;
	char *text = (*from)[--*from_count];
	st = restore(ed, text, err);
	free(text);
	return st;
}

drape_status editor_undo(editor *ed, drape_error *err)
{
	return step(ed, &ed->undo, &ed->undo_count, &ed->redo, &ed->redo_count,
	            &ed->redo_cap, err);
}

drape_status editor_redo(editor *ed, drape_error *err)
{
	return step(ed, &ed->redo, &ed->redo_count, &ed->undo, &ed->undo_count,
	            &ed->undo_cap, err);
}

drape_status editor_save(editor *ed, drape_error *err)
{
	/* the previous version first, itself written atomically: an
	 * interrupted save leaves the old file or the new one at path, and
	 * the old one at path.bak */
	struct stat sb;
	if (stat(ed->path, &sb) == 0) {
		char bak[4096], *old = NULL;
		size_t size = 0;
		if (snprintf(bak, sizeof bak, "%s.bak", ed->path) >= (int)sizeof bak)
			return drape_fail(err, DRAPE_E_INVALID, "%s: path too long",
			                  ed->path);
		drape_status st = drape_read_file(ed->path, &old, &size, err);
		if (!st)
			st = drape_write_file_atomic(bak, old, size, err);
		free(old);
		if (st)
			return st;
	}
	drape_status st = drape_edits_write(ed->list, ed->path, err);
	if (!st)
		ed->dirty = 0;
	return st;
}
