/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Another program run to its end with what it prints kept: the scheduler's
 * commands (sbatch, squeue, sacct), whose answers `drape farm` reads.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

int cli_run_capture(const char *const *argv, char **out)
{
	*out = NULL;
	int fd[2];
	if (pipe(fd))
		return -1;
	pid_t pid = fork();
	if (pid < 0) {
		close(fd[0]);
		close(fd[1]);
		return -1;
	}
	if (pid == 0) {
		dup2(fd[1], 1);
		dup2(fd[1], 2);
		close(fd[0]);
		close(fd[1]);
		execvp(argv[0], (char *const *)argv);
		_exit(127);
	}
	close(fd[1]);
	size_t len = 0, cap = 4096;
	char *buf = malloc(cap);
	int failed = !buf;
	for (;;) {
		if (!failed && cap - len < 1024) {
			char *grown = realloc(buf, cap * 2);
			if (grown) {
				buf = grown;
				cap *= 2;
			} else
				failed = 1;
		}
		char sink[1024];
		char *to = failed ? sink : buf + len;
		size_t room = failed ? sizeof sink : cap - len - 1;
		ssize_t n = read(fd[0], to, room);
		if (n < 0 && errno == EINTR)
			continue;
		if (n <= 0)
			break;
		if (!failed)
			len += (size_t)n;
	}
	close(fd[0]);
	int status = 0;
	while (waitpid(pid, &status, 0) < 0)
		if (errno != EINTR) {
			free(buf);
			return -1;
		}
	if (failed) {
		free(buf);
		return -1;
	}
	buf[len] = '\0';
	*out = buf;
	if (WIFSIGNALED(status))
		return 128 + WTERMSIG(status);
	return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
