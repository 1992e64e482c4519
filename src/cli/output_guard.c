/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * What the commands do around their outputs, so that no run destroys a
 * file it must not: an output that is one of the run's inputs (the same
 * file, by device and inode, whatever the name) is refused before any
 * work; and while an output is written, SIGINT, SIGTERM and SIGHUP wait
 * until the write ends (a second at most), so that an interrupted run
 * leaves the old file or the new one and no temporary file.  (SIGKILL
 * cannot wait: the next writer of the same target removes what it left.)
 */
#define _POSIX_C_SOURCE 200809L

#include "cli.h"

#include <signal.h>
#include <string.h>
#include <sys/stat.h>

int cli_refuse_input_as_output(const char *cmd, const char *output,
                               const char *const *inputs, size_t count)
{
	struct stat out, in;
	if (!output || stat(output, &out) != 0)
		return CLI_EXIT_OK; /* a new file cannot be an input */
	for (size_t i = 0; i < count; i++)
		if (inputs[i] && stat(inputs[i], &in) == 0 &&
		    in.st_dev == out.st_dev && in.st_ino == out.st_ino)
			return cli_usage(
			    cmd,
			    "the output %s is the input %s: it would be "
			    "lost; give -o another file",
			    output, inputs[i]);
	return CLI_EXIT_OK;
}

/* Blocking the signals (sigprocmask) would hold them in the calling
 * thread only: the bake's worker threads would still take a process-wide
 * SIGTERM and end the run mid-write.  A handler is process-wide, so
 * whichever thread the signal lands in, it only notes it; the signal is
 * raised again, with its own disposition back, once the write is over. */
static const int held[] = {SIGINT, SIGTERM, SIGHUP};
static volatile sig_atomic_t pending;

static void note_signal(int sig)
{
	pending = sig;
}

void cli_hold_signals(cli_signal_hold *hold)
{
	struct sigaction note;
	memset(&note, 0, sizeof note);
	note.sa_handler = note_signal;
	note.sa_flags = SA_RESTART; /* the write goes on where it was */
	sigfillset(&note.sa_mask);
	pending = 0;
	for (size_t i = 0; i < sizeof held / sizeof *held; i++) {
		sigaction(held[i], NULL, &hold->old[i]);
		/* a signal the caller ignores (nohup) stays ignored */
		if (hold->old[i].sa_handler != SIG_IGN)
			sigaction(held[i], &note, NULL);
	}
}

void cli_release_signals(const cli_signal_hold *hold)
{
	for (size_t i = 0; i < sizeof held / sizeof *held; i++)
		sigaction(held[i], &hold->old[i], NULL);
	if (pending)
		raise(pending);
}
