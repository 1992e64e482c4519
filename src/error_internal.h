/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Filling a drape_error from inside the library. */
#ifndef DRAPE_ERROR_INTERNAL_H
#define DRAPE_ERROR_INTERNAL_H

#include "drape.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define DRAPE_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define DRAPE_PRINTF(f, a)
#endif

/* Sets code and message; keeps no position.  Returns code, so that callers
 * can write `return err_fail(err, DRAPE_E_IO, "...")`.  err may be NULL. */
drape_status err_fail(drape_error *err, drape_status code, const char *fmt, ...)
    DRAPE_PRINTF(3, 4);

/* As err_fail, naming a file and a position in it (line/column 0 when
 * unknown). */
drape_status err_fail_at(drape_error *err, drape_status code, const char *file,
                         int line, int column, const char *fmt, ...)
    DRAPE_PRINTF(6, 7);

/* Reports progress; returns nonzero when the callback asked to cancel. */
int progress_report(const drape_progress *progress, const char *phase,
                    uint64_t done, uint64_t total);

#ifdef __cplusplus
}
#endif

#endif
