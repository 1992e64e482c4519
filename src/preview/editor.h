/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's edit: one block per component shown (shadow, texture),
 * each with its solve and map; the handles a user adds, grabs, moves and
 * deletes; undo and redo (snapshots of the canonical text); and saving
 * with a backup.
 *
 * A moved handle costs one V-cycle, warm-started from the last solution,
 * so that the signal follows the mouse every frame; the V-cycles owed
 * after it (up to the edit's count) run while the mouse rests, one per
 * frame (editor_refine), and letting go runs them all.
 */
#ifndef DRAPE_PREVIEW_EDITOR_H
#define DRAPE_PREVIEW_EDITOR_H

#include "drape.h"

#include <stddef.h>

enum { COMPONENT_SHADOW, COMPONENT_TEXTURE, COMPONENTS };

typedef struct component_edit {
	unsigned component; /* DRAPE_SHADOW or DRAPE_TEXTURE */
	long index;         /* its block in the file, or -1: none yet */
	drape_solution *solution;
	drape_map *map;           /* NULL while the block moves nothing */
	int owed;                 /* V-cycles still to run on it */
	unsigned long generation; /* counts the maps it has had */
} component_edit;

/* What a grab or a delete finds under the cursor. */
typedef enum { HANDLE_NONE, HANDLE_CONSTRAINT, HANDLE_SKETCH, HANDLE_REGION } handle_kind;

typedef struct editor {
	const drape_bake *bake;
	const char *bake_path, *path; /* path: the .drape file, read and saved */
	drape_edit_list *list;        /* every block of the file */
	drape_solver *solver;
	component_edit comp[COMPONENTS];
	int active; /* COMPONENT_SHADOW or _TEXTURE */
	char **undo, **redo;
	size_t undo_count, redo_count, undo_cap, redo_cap;
	int dirty;     /* edits since the last save */
	long dragging; /* constraint whose target follows the mouse, or -1 */
	int grabbed, moved, dirty_before_grab; /* an existing handle held: has
	                                          it moved yet? */
	double solve_ms;                       /* the last solve and map build */
	drape_solve_report report;             /* of the last solve */
	char problem[600];                     /* the last solve's error, or "" */
	drape_error problem_error;             /* ... in full */
} editor;

/* Reads path (a missing file starts empty: blocks come with the first
 * handle). */
drape_status editor_open(editor *ed, const drape_bake *bake, const char *bake_path,
                         const char *path, drape_error *err);
void editor_close(editor *ed);

/* The active component's block, or NULL while it has none. */
const drape_edit *editor_edit(const editor *ed);
/* The block of a component (COMPONENT_SHADOW, ...), or NULL. */
const drape_edit *editor_component_edit(const editor *ed, int component);
/* The component's map (NULL: the identity) and, in *generation, a number
 * that changes whenever the map does. */
const drape_map *editor_map(const editor *ed, int component, unsigned long *generation);
void editor_set_component(editor *ed, int component);

/* Each of these is one undo step.  A drag from x_c to y_c, dragged. */
drape_status editor_add_drag(editor *ed, const double from[3], const double to[3],
                             drape_error *err);
/* Takes hold of existing constraint i (a drag's target or a pin). */
drape_status editor_grab(editor *ed, size_t i, drape_error *err);
/* A pin, held: moving the mouse carries it. */
drape_status editor_add_pin(editor *ed, const double at[3], drape_error *err);
drape_status editor_add_sketch(editor *ed, const double *from, size_t nf, const double *to,
                               size_t nt, drape_error *err);
/* Sets the region; a radius of 0 (a press without a drag) removes it. */
drape_status editor_set_region(editor *ed, const double centre[3], double radius, drape_error *err);
drape_status editor_remove(editor *ed, handle_kind kind, size_t i, drape_error *err);

/* Moves what is held (a drag's target; a pin moves both its ends), one
 * V-cycle. */
drape_status editor_move_target(editor *ed, const double to[3], drape_error *err);
/* Lets go: the V-cycles owed run now. */
drape_status editor_end_drag(editor *ed, drape_error *err);
/* One owed V-cycle, if any: returns 1 when it ran one. */
int editor_refine(editor *ed, drape_error *err);

drape_status editor_undo(editor *ed, drape_error *err);
drape_status editor_redo(editor *ed, drape_error *err);

/* Writes the file atomically, keeping its previous version as PATH.bak. */
drape_status editor_save(editor *ed, drape_error *err);
/* Quitting with unsaved edits: they go, atomically, to PATH.unsaved, so
 * that closing the window never loses an edit; its name in kept. */
drape_status editor_keep_unsaved(const editor *ed, char *kept, size_t size, drape_error *err);

#endif
