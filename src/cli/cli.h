/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Shared pieces of the `drape` command: exit codes, messages, progress. */
#ifndef DRAPE_CLI_H
#define DRAPE_CLI_H

#include "drape.h"

#include <signal.h>
#include <stdio.h>
#include <time.h>

/* Documented in doc/drape.1 and `drape --help`. */
enum {
	CLI_EXIT_OK = 0,
	CLI_EXIT_USAGE = 1,
	CLI_EXIT_INPUT = 2,
	CLI_EXIT_INTERNAL = 3
};

typedef struct cli_command {
	const char *name;
	const char *summary;
	int (*run)(int argc, char **argv); /* argv[0] is the command's name */
} cli_command;

extern const cli_command cli_commands[];

/* Maps a library status to the command's exit code. */
int cli_exit_code(drape_status code);

/* Prints "drape: FILE:LINE:COL: message" to stderr, returns the exit code. */
int cli_fail(const drape_error *err);

/* Prints "drape CMD: message" and a hint at --help; returns CLI_EXIT_USAGE. */
int cli_usage(const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Parses a whole string as a number in [lo, hi]; 0 on success. */
int cli_parse_long(const char *s, long lo, long hi, long *out);

/* A usage error (CLI_EXIT_USAGE, printed) when output is the same file as
 * one of the inputs; CLI_EXIT_OK otherwise (output_guard.c). */
int cli_refuse_input_as_output(const char *cmd, const char *output,
                               const char *const *inputs, size_t count);
/* SIGINT, SIGTERM and SIGHUP wait while an output is written: a signal
 * that arrives in between takes effect at cli_release_signals. */
typedef struct cli_signal_hold {
	struct sigaction old[3];
} cli_signal_hold;
void cli_hold_signals(cli_signal_hold *hold);
void cli_release_signals(const cli_signal_hold *hold);
int cli_parse_double(const char *s, double lo, double hi, double *out);

/* Runs argv (argv[0] looked up on the PATH) to its end, with its stdout
 * and stderr kept in *out (malloc'd, NUL-terminated); returns its exit
 * status, 127 when it cannot be run, 128 + N when signal N stopped it, -1
 * on an internal error (run_capture.c). */
int cli_run_capture(const char *const *argv, char **out);

/* $DRAPE_POVRAY, else povray-drape beside this program (installed) or in
 * the build tree, else "povray-drape" for the PATH (cmd_bake_scene.c). */
void cli_find_povray(char *out, size_t size);

/*
 * A progress bar with ETA on stderr when it is a terminal; silent otherwise
 * or when quiet.  Redrawn at most ten times a second.
 */
typedef struct cli_progress {
	int enabled;
	char phase[32];
	struct timespec phase_start;
	struct timespec last_draw;
	int drawn;
} cli_progress;

void cli_progress_init(cli_progress *p, int quiet);
drape_progress cli_progress_hook(cli_progress *p);
void cli_progress_end(cli_progress *p);

#endif
