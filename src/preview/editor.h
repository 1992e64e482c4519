/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's edit: the shadow block being edited, its solve and map,
 * undo and redo (snapshots of the canonical text), and saving with a
 * backup.
 */
#ifndef DRAPE_PREVIEW_EDITOR_H
#define DRAPE_PREVIEW_EDITOR_H

#include "drape.h"

#include <stddef.h>

typedef struct editor {
	const drape_bake *bake;
	const char *bake_path, *path; /* path: the .drape file, read and saved */
	drape_edit_list *list;        /* every block of the file */
	size_t index;                 /* the shadow block shown and edited */
	drape_solver *solver;
	drape_solution *solution;
	drape_map *map; /* NULL while the block has no constraint */
	char **undo, **redo;
	size_t undo_count, redo_count, undo_cap, redo_cap;
	int dirty;           /* edits since the last save */
	long dragging;       /* constraint being dragged, or -1 */
	double solve_ms;     /* the last solve and map build */
} editor;

/* Reads path (a missing file starts an empty block on bake_path). */
drape_status editor_open(editor *ed, const drape_bake *bake,
                         const char *bake_path, const char *path,
                         drape_error *err);
void editor_close(editor *ed);

/* A new drag from x_c to y_c (both on a surface); it becomes the one being
 * dragged.  Records an undo step. */
drape_status editor_add_drag(editor *ed, const double from[3],
                             const double to[3], drape_error *err);
/* Moves the target of the drag being dragged. */
drape_status editor_move_target(editor *ed, const double to[3],
                                drape_error *err);
void editor_end_drag(editor *ed);

drape_status editor_undo(editor *ed, drape_error *err);
drape_status editor_redo(editor *ed, drape_error *err);

/* Writes the file atomically, keeping its previous version as PATH.bak. */
drape_status editor_save(editor *ed, drape_error *err);

#endif
