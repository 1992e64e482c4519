/* SPDX-License-Identifier: GPL-3.0-or-later */
#ifndef DRAPE_ATOMIC_FILE_H
#define DRAPE_ATOMIC_FILE_H

#include "drape.h"

/* Writes data to a temporary file beside path, flushes it to disk and
 * renames it over path: readers see the old file or the new one, never a
 * part.  On failure the temporary file is removed and path is untouched. */
drape_status drape_write_file_atomic(const char *path, const void *data,
                                     size_t size, drape_error *err);

#endif
