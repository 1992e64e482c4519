/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>

int cli_exit_code(drape_status code)
{
	switch (code) {
	case DRAPE_OK: return CLI_EXIT_OK;
	case DRAPE_E_INVALID: return CLI_EXIT_USAGE;
	case DRAPE_E_INPUT:
	case DRAPE_E_IO:
	case DRAPE_E_CANCELLED: return CLI_EXIT_INPUT;
	case DRAPE_E_NOMEM:
	case DRAPE_E_INTERNAL: break;
	}
	return CLI_EXIT_INTERNAL;
}

int cli_fail(const drape_error *err)
{
	char text[2 * DRAPE_ERROR_TEXT + 32];
	drape_error_format(err, text, sizeof text);
	fprintf(stderr, "drape: %s\n", text);
	return cli_exit_code(err->code);
}

int cli_usage(const char *cmd, const char *fmt, ...)
{
	va_list ap;
	fprintf(stderr, "drape %s: ", cmd);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fprintf(stderr, "\nTry 'drape %s --help'.\n", cmd);
	return CLI_EXIT_USAGE;
}

int cli_parse_long(const char *s, long lo, long hi, long *out)
{
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (errno || end == s || *end || v < lo || v > hi)
		return -1;
	*out = v;
	return 0;
}

int cli_parse_double(const char *s, double lo, double hi, double *out)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (errno || end == s || *end || !isfinite(v) || v < lo || v > hi)
		return -1;
	*out = v;
	return 0;
}
