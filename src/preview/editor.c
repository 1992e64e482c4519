/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's edit.  Undo keeps whole snapshots of the file's
 * canonical text: a drape file is a few hundred bytes, and a snapshot
 * restores exactly what was there (parsing the canonical form gives an
 * equal edit).
 *
 * A solve that fails (a target dragged off every surface, a handle left
 * outside the region) keeps the edit and the last good solution: the
 * problem is shown, and the next move may well mend it.
 */
#include "editor.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

/* Fills err as libdrape's calls do, for the editor's own failures. */
static drape_status fail(drape_error *err, drape_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static drape_status fail(drape_error *err, drape_status code, const char *fmt, ...)
{
	if (err) {
		drape_error_clear(err);
		err->code = code;
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err->message, sizeof err->message, fmt, ap);
		va_end(ap);
	}
	return code;
}

static const unsigned component_bits[COMPONENTS] = {DRAPE_SHADOW, DRAPE_TEXTURE};

/* The coarsest level's local/global steps in a move's V-cycle (of 12):
 * measured, the drag's target then stays within 0.05 voxel of the mouse. */
#define MOVE_COARSE_ITERATIONS 3

static double now_ms(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return 1e3 * (double)t.tv_sec + 1e-6 * (double)t.tv_nsec;
}

static drape_edit *block(const editor *ed, int c)
{
	return ed->comp[c].index < 0 ? NULL
	                             : drape_edit_list_get(ed->list, (size_t)ed->comp[c].index);
}

const drape_edit *editor_edit(const editor *ed)
{
	return block(ed, ed->active);
}

const drape_edit *editor_component_edit(const editor *ed, int component)
{
	return block(ed, component);
}

const drape_map *editor_map(const editor *ed, int c, unsigned long *generation)
{
	*generation = ed->comp[c].generation;
	return ed->comp[c].map;
}

void editor_set_component(editor *ed, int c)
{
	ed->active = c;
	ed->dragging = -1;
}

/* Each component's block: the first that moves it. */
static void find_blocks(editor *ed)
{
	for (int c = 0; c < COMPONENTS; c++) {
		ed->comp[c].component = component_bits[c];
		ed->comp[c].index = -1;
		for (size_t i = 0; i < drape_edit_list_count(ed->list); i++)
			if (drape_edit_components(drape_edit_list_get(ed->list, i)) &
			    component_bits[c]) {
				ed->comp[c].index = (long)i;
				break;
			}
	}
}

/* The active component's block, added to the file when it has none. */
static drape_status active_block(editor *ed, drape_edit **out, drape_error *err)
{
	component_edit *ce = &ed->comp[ed->active];
	if (ce->index < 0) {
		drape_edit *e = drape_edit_new();
		if (!e)
			return fail(err, DRAPE_E_NOMEM, "out of memory");
		if (drape_edit_set_bake(e, ed->bake_path, NULL, err) ||
		    drape_edit_add_component(e, ce->component, 0, NULL, err)) {
			drape_edit_free(e);
			return err->code;
		}
		drape_status st = drape_edit_list_add(ed->list, e, err);
		if (st) {
			drape_edit_free(e);
			return st;
		}
		ce->index = (long)drape_edit_list_count(ed->list) - 1;
	}
	*out = block(ed, ed->active);
	return DRAPE_OK;
}

/* How a component is solved: a move's single V-cycle with a short coarse
 * solve, one owed V-cycle in full, or the whole solve. */
typedef enum { SOLVE_MOVE, SOLVE_STEP, SOLVE_FULL } solve_kind;

/* Solves component c's block, warm from its last solution unless cold,
 * and rebuilds its map.  A failed solve is kept as the problem shown (the
 * callers clear it first), not as an error; *solved says whether a new
 * solution came. */
static drape_status solve_component(editor *ed, int c, solve_kind kind, int cold, int *solved,
                                    drape_error *err)
{
	component_edit *ce = &ed->comp[c];
	const drape_edit *e = block(ed, c);
	double t0 = now_ms();
	*solved = 0;
	if (!e || (!drape_edit_constraint_count(e) && !drape_edit_sketch_count(e))) {
		drape_map_free(ce->map);
		drape_solution_free(ce->solution);
		ce->map = NULL;
		ce->solution = NULL;
		ce->generation++;
		return DRAPE_OK;
	}
	drape_solve_options so;
	drape_solve_options_init(&so);
	so.vcycles = kind == SOLVE_FULL ? 0 : 1;
	so.coarse_iterations = kind == SOLVE_MOVE ? MOVE_COARSE_ITERATIONS : 0;
	drape_solution *sol = NULL;
	drape_error why;
	if (drape_solve(ed->solver, e, ed->path, cold ? NULL : ce->solution, &so, &sol, &ed->report,
	                &why)) {
		if (why.code == DRAPE_E_NOMEM)
			return fail(err, why.code, "%s", why.message);
		if (why.line)
			snprintf(ed->problem, sizeof ed->problem, "line %d: %s", why.line,
			         why.message);
		else
			snprintf(ed->problem, sizeof ed->problem, "%s", why.message);
		ed->problem_error = why;
		return DRAPE_OK;
	}
	/* the exact map, not its table: the table costs more to build than
	 * a frame's queries (shared over blocks of pixels, screen_map.c)
	 * save.  The old solution goes once the new map stands. */
	drape_map *m = NULL;
	drape_status st = drape_map_new(ed->bake, sol, NULL, &m, err);
	if (st) {
		drape_solution_free(sol);
		return st;
	}
	drape_map_free(ce->map);
	drape_solution_free(ce->solution);
	ce->map = m;
	ce->solution = sol;
	ce->generation++;
	ed->solve_ms = now_ms() - t0;
	*solved = 1;
	return DRAPE_OK;
}

/* After a change to the active block: every component it moves.  A move
 * of the cloth leaves V-cycles owed, up to the block's count. */
static drape_status resolve(editor *ed, solve_kind kind, drape_error *err)
{
	long index = ed->comp[ed->active].index;
	ed->problem[0] = 0;
	for (int c = 0; c < COMPONENTS; c++) {
		component_edit *ce = &ed->comp[c];
		if (ce->index != index || index < 0)
			continue;
		int solved;
		drape_status st = solve_component(ed, c, kind, 0, &solved, err);
		if (st)
			return st;
		/* a block its region's flow carried is solved whole: nothing
		 * owed (another pass would give the same bytes) */
		ce->owed = kind == SOLVE_MOVE && solved && !ed->report.flow_steps
		               ? drape_edit_vcycles(block(ed, c)) - 1
		               : 0;
	}
	return DRAPE_OK;
}

static drape_status solve_all(editor *ed, drape_error *err)
{
	ed->problem[0] = 0;
	for (int c = 0; c < COMPONENTS; c++) {
		int solved;
		ed->comp[c].owed = 0;
		drape_status st = solve_component(ed, c, SOLVE_FULL, 1, &solved, err);
		if (st)
			return st;
	}
	return DRAPE_OK;
}

drape_status editor_open(editor *ed, const drape_bake *bake, const char *bake_path,
                         const char *path, drape_error *err)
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
		                                        : fail(err, DRAPE_E_NOMEM, "out of memory");
	if (!st) {
		find_blocks(ed);
		st = drape_solver_new(bake, 0, &ed->solver, err);
	}
	if (!st)
		st = solve_all(ed, err);
	if (!st && ed->problem[0]) {
		/* the file as read does not solve: say where, as drape solve does */
		*err = ed->problem_error;
		st = err->code;
	}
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
	for (int c = 0; c < COMPONENTS; c++) {
		drape_map_free(ed->comp[c].map);
		drape_solution_free(ed->comp[c].solution);
	}
	drape_solver_free(ed->solver);
	drape_edit_list_free(ed->list);
	free_stack(ed->undo, ed->undo_count);
	free_stack(ed->redo, ed->redo_count);
	memset(ed, 0, sizeof *ed);
	ed->dragging = -1;
}

static drape_status push(char ***stack, size_t *count, size_t *cap, char *text, drape_error *err)
{
	if (*count == *cap) {
		size_t n = *cap ? 2 * *cap : 16;
		char **s = realloc(*stack, n * sizeof *s);
		if (!s) {
			free(text);
			return fail(err, DRAPE_E_NOMEM, "out of memory");
		}
		*stack = s;
		*cap = n;
	}
	(*stack)[(*count)++] = text;
	return DRAPE_OK;
}

/* Before a change: the file as it was goes on the undo stack, and the
 * redo stack is dropped. */
static drape_status begin(editor *ed, drape_error *err)
{
	char *text;
	drape_status st = drape_edits_format(ed->list, &text, err);
	if (!st)
		st = push(&ed->undo, &ed->undo_count, &ed->undo_cap, text, err);
	if (st)
		return st;
	free_stack(ed->redo, ed->redo_count);
	ed->redo = NULL;
	ed->redo_count = ed->redo_cap = 0;
	ed->dirty = 1;
	return DRAPE_OK;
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
	find_blocks(ed);
	return solve_all(ed, err);
}

drape_status editor_add_drag(editor *ed, const double from[3], const double to[3], drape_error *err)
{
	drape_edit *e;
	drape_status st = begin(ed, err);
	if (!st)
		st = active_block(ed, &e, err);
	if (!st)
		st = drape_edit_add_drag(e, from, to, NULL, err);
	if (st)
		return st;
	ed->dragging = (long)drape_edit_constraint_count(e) - 1;
	return resolve(ed, SOLVE_MOVE, err);
}

drape_status editor_grab(editor *ed, size_t i, drape_error *err)
{
	int was_dirty = ed->dirty;
	drape_status st = begin(ed, err);
	if (!st) {
		ed->dragging = (long)i;
		ed->grabbed = 1;
		ed->moved = 0;
		ed->dirty_before_grab = was_dirty;
	}
	return st;
}

drape_status editor_add_pin(editor *ed, const double at[3], drape_error *err)
{
	drape_edit *e;
	drape_status st = begin(ed, err);
	if (!st)
		st = active_block(ed, &e, err);
	if (!st)
		st = drape_edit_add_pin(e, at, NULL, err);
	if (st)
		return st;
	/* held, so that the press that made it may carry it on */
	ed->dragging = (long)drape_edit_constraint_count(e) - 1;
	return resolve(ed, SOLVE_FULL, err);
}

drape_status editor_add_sketch(editor *ed, const double *from, size_t nf, const double *to,
                               size_t nt, drape_error *err)
{
	drape_edit *e;
	drape_status st = begin(ed, err);
	if (!st)
		st = active_block(ed, &e, err);
	if (!st)
		st = drape_edit_add_sketch(e, from, nf, to, nt, 16, NULL, err);
	return st ? st : resolve(ed, SOLVE_FULL, err);
}

drape_status editor_set_region(editor *ed, const double centre[3], double radius, drape_error *err)
{
	drape_edit *e;
	drape_status st = begin(ed, err);
	if (!st)
		st = active_block(ed, &e, err);
	if (st)
		return st;
	if (radius > 0)
		st = drape_edit_set_region(e, centre, radius, 0, NULL, err);
	else
		drape_edit_clear_region(e);
	return st ? st : resolve(ed, SOLVE_FULL, err);
}

drape_status editor_remove(editor *ed, handle_kind kind, size_t i, drape_error *err)
{
	drape_edit *e = (drape_edit *)editor_edit(ed);
	if (!e || kind == HANDLE_NONE)
		return DRAPE_OK;
	drape_status st = begin(ed, err);
	if (st)
		return st;
	if (kind == HANDLE_CONSTRAINT)
		st = drape_edit_remove_constraint(e, i, err);
	else if (kind == HANDLE_SKETCH)
		st = drape_edit_remove_sketch(e, i, err);
	else
		drape_edit_clear_region(e);
	ed->dragging = -1;
	return st ? st : resolve(ed, SOLVE_FULL, err);
}

drape_status editor_move_target(editor *ed, const double to[3], drape_error *err)
{
	drape_edit *e = (drape_edit *)editor_edit(ed);
	if (ed->dragging < 0 || !e || (size_t)ed->dragging >= drape_edit_constraint_count(e))
		return DRAPE_OK;
	size_t i = (size_t)ed->dragging;
	drape_status st;
	if (drape_edit_constraint(e, i)->kind == DRAPE_PIN) {
		/* a pin moves whole: it is taken out and put back at the end */
		st = drape_edit_remove_constraint(e, i, err);
		if (!st)
			st = drape_edit_add_pin(e, to, NULL, err);
		ed->dragging = st ? -1 : (long)drape_edit_constraint_count(e) - 1;
	} else {
		st = drape_edit_move_target(e, i, to, err);
	}
	if (st)
		return st;
	ed->moved = 1;
	return resolve(ed, SOLVE_MOVE, err);
}

drape_status editor_end_drag(editor *ed, drape_error *err)
{
	if (ed->dragging < 0)
		return DRAPE_OK;
	ed->dragging = -1;
	if (ed->grabbed && !ed->moved) {
		/* a click on a handle changed nothing: no undo step */
		free(ed->undo[--ed->undo_count]);
		ed->dirty = ed->dirty_before_grab;
	}
	ed->grabbed = 0;
	int ran;
	while ((ran = editor_refine(ed, err)) > 0)
		;
	return ran < 0 ? err->code : DRAPE_OK;
}

int editor_refine(editor *ed, drape_error *err)
{
	for (int c = 0; c < COMPONENTS; c++) {
		component_edit *ce = &ed->comp[c];
		if (ce->owed <= 0)
			continue;
		ce->owed--;
		int solved;
		ed->problem[0] = 0;
		if (solve_component(ed, c, SOLVE_STEP, 0, &solved, err))
			return -1;
		if (!solved)
			ce->owed = 0;
		/* settled: the solve stopped moving the cloth */
		if (ed->report.history_count == 1 && ed->report.moved[0] < 0.1)
			ce->owed = 0;
		return 1;
	}
	return 0;
}

/* One step from one stack to the other. */
static drape_status step(editor *ed, char ***from, size_t *from_count, char ***to, size_t *to_count,
                         size_t *to_cap, drape_error *err)
{
	if (!*from_count)
		return DRAPE_OK;
	char *now;
	drape_status st = drape_edits_format(ed->list, &now, err);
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
	return step(ed, &ed->undo, &ed->undo_count, &ed->redo, &ed->redo_count, &ed->redo_cap, err);
}

drape_status editor_redo(editor *ed, drape_error *err)
{
	return step(ed, &ed->redo, &ed->redo_count, &ed->undo, &ed->undo_count, &ed->undo_cap, err);
}

drape_status editor_save(editor *ed, drape_error *err)
{
	char bak[4096];
	if (snprintf(bak, sizeof bak, "%s.bak", ed->path) >= (int)sizeof bak)
		return fail(err, DRAPE_E_INVALID, "%s: path too long", ed->path);
	drape_status st = drape_edits_save(ed->list, ed->path, bak, err);
	if (!st)
		ed->dirty = 0;
	return st;
}

drape_status editor_keep_unsaved(const editor *ed, char *kept, size_t size, drape_error *err)
{
	if (snprintf(kept, size, "%s.unsaved", ed->path) >= (int)size)
		return fail(err, DRAPE_E_INVALID, "%s: path too long", ed->path);
	return drape_edits_write(ed->list, kept, err);
}
