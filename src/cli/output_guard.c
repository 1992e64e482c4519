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

void cli_hold_signals(sigset_t *saved)
{
	sigset_t hold;
	sigemptyset(&hold);
	sigaddset(&hold, SIGINT);
	sigaddset(&hold, SIGTERM);
	sigaddset(&hold, SIGHUP);
	sigprocmask(SIG_BLOCK, &hold, saved);
}

void cli_release_signals(const sigset_t *saved)
{
	sigprocmask(SIG_SETMASK, saved, NULL);
}
