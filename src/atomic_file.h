/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Whole-file reads and atomic whole-file writes. */
#ifndef DRAPE_ATOMIC_FILE_H
#define DRAPE_ATOMIC_FILE_H

#include "drape.h"

/* Writes data to a temporary file beside path, flushes it to disk and
 * renames it over path: readers see the old file or the new one, never a
 * part.  Only a regular file is replaced (a link to one is followed);
 * its permission bits are kept.  On failure the temporary file is removed
 * and path is untouched.  See atomic_file.c. */
drape_status file_write_atomic(const char *path, const void *data, size_t size,
                               drape_error *err);

/* Reads a whole file into a malloc'ed, NUL-terminated buffer (*size
 * excludes the NUL).  Errors name the file. */
drape_status file_read_all(const char *path, char **data, size_t *size,
                           drape_error *err);

/* A whole file's bytes, mapped read-only where it is a regular file (a
 * bake of tens of megabytes is then neither copied nor paged twice), else
 * read as by file_read_all.  Release with file_unmap.  Drape replaces
 * files by rename, so a mapped file never shrinks under its reader. */
typedef struct file_view {
	const unsigned char *bytes;
	size_t size;
	int mapped;
} file_view;

drape_status file_map(const char *path, file_view *out, drape_error *err);
void file_unmap(file_view *view);

#endif
