/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "error_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void drape_error_clear(drape_error *err)
{
	if (!err)
		return;
	err->code = DRAPE_OK;
	err->line = 0;
	err->column = 0;
	err->file[0] = '\0';
	err->message[0] = '\0';
}

const char *drape_status_name(drape_status code)
{
	switch (code) {
	case DRAPE_OK: return "ok";
	case DRAPE_E_INVALID: return "invalid argument";
	case DRAPE_E_INPUT: return "bad input";
	case DRAPE_E_IO: return "input/output error";
	case DRAPE_E_NOMEM: return "out of memory";
	case DRAPE_E_CANCELLED: return "cancelled";
	case DRAPE_E_INTERNAL: return "internal error";
	}
	return "unknown status";
}

static void set_message(drape_error *err, const char *fmt, va_list ap)
{
	vsnprintf(err->message, sizeof err->message, fmt, ap);
}

drape_status err_fail(drape_error *err, drape_status code, const char *fmt, ...)
{
	if (!err)
		return code;
	drape_error_clear(err);
	err->code = code;
	va_list ap;
	va_start(ap, fmt);
	set_message(err, fmt, ap);
	va_end(ap);
	return code;
}

drape_status err_fail_at(drape_error *err, drape_status code, const char *file,
                         int line, int column, const char *fmt, ...)
{
	if (!err)
		return code;
	drape_error_clear(err);
	err->code = code;
	if (file)
		snprintf(err->file, sizeof err->file, "%s", file);
	err->line = line > 0 ? line : 0;
	err->column = column > 0 ? column : 0;
	va_list ap;
	va_start(ap, fmt);
	set_message(err, fmt, ap);
	va_end(ap);
	return code;
}

size_t drape_error_format(const drape_error *err, char *buf, size_t size)
{
	char scratch[1];
	if (!buf || size == 0) {
		buf = scratch;
		size = sizeof scratch;
	}
	if (!err) {
		buf[0] = '\0';
		return 0;
	}
	const char *msg =
	    err->message[0] ? err->message : drape_status_name(err->code);
	int n;
	if (err->file[0] && err->line > 0 && err->column > 0)
		n = snprintf(buf, size, "%s:%d:%d: %s", err->file, err->line,
		             err->column, msg);
	else if (err->file[0] && err->line > 0)
		n = snprintf(buf, size, "%s:%d: %s", err->file, err->line, msg);
	else if (err->file[0])
		n = snprintf(buf, size, "%s: %s", err->file, msg);
	else
		n = snprintf(buf, size, "%s", msg);
	return n < 0 ? 0 : (size_t)n;
}

int progress_report(const drape_progress *progress, const char *phase,
                    uint64_t done, uint64_t total)
{
	if (!progress || !progress->fn)
		return 0;
	return progress->fn(progress->user, phase, done, total) != 0;
}
