/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape bake SCENE.pov: the scene is parsed and its surfaces are sampled by
 * povray-drape itself (POV-Ray's own parser and shapes), which writes the
 * bake and stops before rendering.  Here: finding povray-drape, handing it
 * the options, and showing what it says after its banner.
 */
#define _GNU_SOURCE
#include "cli_scene.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

/* $DRAPE_POVRAY, else beside this program (installed), else in the build
 * tree's povray/ folder, else povray-drape on the PATH. */
void cli_find_povray(char *out, size_t size)
{
	const char *env = getenv("DRAPE_POVRAY");
	if (env && env[0]) {
		snprintf(out, size, "%s", env);
		return;
	}
	char exe[PATH_MAX];
	ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
	if (n > 0) {
		exe[n] = '\0';
		char *slash = strrchr(exe, '/');
		if (slash) {
			*slash = '\0';
			const char *tries[] = {"/povray-drape",
			                       "/povray/povray-drape",
			                       "/../povray/povray-drape"};
			for (size_t i = 0; i < 3; i++) {
				if ((size_t)snprintf(out, size, "%s%s", exe,
				                     tries[i]) < size &&
				    access(out, X_OK) == 0)
					return;
			}
		}
	}
	snprintf(out, size, "povray-drape");
}

static int add_option(char *buf, size_t size, const char *fmt, const char *v)
{
	size_t used = strlen(buf);
	int n = snprintf(buf + used, size - used, fmt, v);
	return n < 0 || (size_t)n >= size - used ? -1 : 0;
}

/* drape bake's options as the plug-in reads them (plugin/scene_bake.c). */
static int option_text(const drape_bake_options *o, const cli_scene_options *so,
                       int progress, char *buf, size_t size)
{
	int n = snprintf(buf, size,
	                 "resolution=%d band=%.17g r0=%.17g levels=%d "
	                 "points=%llu seed=%llu threads=%d progress=%d",
	                 o->resolution, o->band, o->r0, o->levels,
	                 (unsigned long long)o->points,
	                 (unsigned long long)o->seed, o->threads, progress);
	if (n < 0 || (size_t)n >= size)
		return -1;
	if (so->box && add_option(buf, size, " box=%s", so->box))
		return -1;
	if (so->only && add_option(buf, size, " only=%s", so->only))
		return -1;
	if (so->exclude && add_option(buf, size, " exclude=%s", so->exclude))
		return -1;
	return 0;
}

/* Ctrl-C (or SIGTERM, SIGHUP) stops povray-drape at once: its bake is
 * written atomically, so a stopped run leaves no file at all.  POV-Ray's
 * own SIGINT handling would let the bake finish and write it. */
static volatile sig_atomic_t child_pid, stopped_by;

static void stop_child(int sig)
{
	stopped_by = sig;
	if (child_pid > 0)
		kill((pid_t)child_pid, SIGKILL);
}

/* Copies the child's output after POV-Ray's banner, which ends at its
 * "[Parsing...]" line; with nothing to show before it on success. */
static void relay(int fd)
{
	char buf[4096], line[512];
	size_t ll = 0;
	int past_banner = 0;
	ssize_t n;
	while ((n = read(fd, buf, sizeof buf)) != 0) {
		if (n < 0) {
			if (errno == EINTR)
				continue;
			break;
		}
		for (ssize_t i = 0; i < n; i++) {
			if (past_banner) {
				fputc(buf[i], stderr);
				continue;
			}
			if (buf[i] != '\n' && ll < sizeof line - 1) {
				line[ll++] = buf[i];
				continue;
			}
			line[ll] = '\0';
			if (strstr(line, "[Parsing...]"))
				past_banner = 1;
			ll = 0;
		}
		fflush(stderr);
	}
}

int cli_bake_scene(const char *scene, const char *output,
                   const drape_bake_options *opt, const cli_scene_options *so,
                   int quiet)
{
	char povray[PATH_MAX], options[2048], out_abs[PATH_MAX + 2];
	cli_find_povray(povray, sizeof povray);
	if (option_text(opt, so, !quiet && isatty(2), options, sizeof options))
		return cli_usage("bake", "the bake options are too long");
	if (output[0] == '/')
		snprintf(out_abs, sizeof out_abs, "%s", output);
	else {
		char cwd[PATH_MAX];
		if (!getcwd(cwd, sizeof cwd))
			return cli_usage("bake",
			                 "cannot tell the working folder");
		if ((size_t)snprintf(out_abs, sizeof out_abs, "%s/%s", cwd,
		                     output) >= sizeof out_abs)
			return cli_usage("bake", "the output path is too long");
	}
	if (access(scene, R_OK) != 0) {
		fprintf(stderr, "drape: %s: %s\n", scene, strerror(errno));
		return CLI_EXIT_INPUT;
	}
	char input[PATH_MAX + 4], library[PATH_MAX + 4];
	snprintf(input, sizeof input, "+I%s", scene);
	snprintf(library, sizeof library, "+L%s", scene);
	char *slash = strrchr(library, '/');
	if (slash)
		*slash = '\0';
	else
		snprintf(library, sizeof library, "+L.");
	const char *argv[CLI_SCENE_MAX_ARGS + 16];
	int argc = 0;
	argv[argc++] = povray;
	argv[argc++] = input;
	argv[argc++] = library;
	/* no display, no image, the smallest frame: the bake ends the run
	 * after parsing */
	argv[argc++] = "-D";
	argv[argc++] = "-F";
	argv[argc++] = "+W8";
	argv[argc++] = "+H8";
	argv[argc++] = "-GS";
	argv[argc++] = "-GR";
	for (int i = 0; i < so->argc; i++)
		argv[argc++] = so->argv[i];
	argv[argc] = NULL;

	int pipefd[2];
	if (pipe(pipefd)) {
		perror("drape: pipe");
		return CLI_EXIT_INTERNAL;
	}
	/* the handlers before the fork, so that no signal finds the child
	 * running and this process gone */
	struct sigaction sa, old_int, old_term, old_hup;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = stop_child;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, &old_int);
	sigaction(SIGTERM, &sa, &old_term);
	sigaction(SIGHUP, &sa, &old_hup);
	pid_t pid = fork();
	if (pid < 0) {
		perror("drape: fork");
		sigaction(SIGINT, &old_int, NULL);
		sigaction(SIGTERM, &old_term, NULL);
		sigaction(SIGHUP, &old_hup, NULL);
		return CLI_EXIT_INTERNAL;
	}
	if (pid == 0) {
		sigaction(SIGINT, &old_int, NULL);
		sigaction(SIGTERM, &old_term, NULL);
		sigaction(SIGHUP, &old_hup, NULL);
		dup2(pipefd[1], 1);
		dup2(pipefd[1], 2);
		close(pipefd[0]);
		close(pipefd[1]);
		setenv("DRAPE_BAKE_OUTPUT", out_abs, 1);
		setenv("DRAPE_BAKE_OPTIONS", options, 1);
		execvp(povray, (char *const *)argv);
		fprintf(stderr,
		        "[Parsing...]\ndrape: cannot run %s: %s (set "
		        "DRAPE_POVRAY to povray-drape)\n",
		        povray, strerror(errno));
		_exit(127);
	}
	close(pipefd[1]);
	child_pid = pid;
	if (stopped_by) /* a signal between the handlers and the fork */
		kill(pid, SIGKILL);
	relay(pipefd[0]);
	close(pipefd[0]);
	int status = 0;
	while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
		;
	child_pid = 0;
	sigaction(SIGINT, &old_int, NULL);
	sigaction(SIGTERM, &old_term, NULL);
	sigaction(SIGHUP, &old_hup, NULL);
	if (stopped_by) {
		fprintf(stderr,
		        "drape: stopped by signal %d; nothing written\n",
		        (int)stopped_by);
		return 128 + (int)stopped_by;
	}
	if (WIFSIGNALED(status)) {
		fprintf(stderr, "drape: povray-drape stopped by signal %d\n",
		        WTERMSIG(status));
		return CLI_EXIT_INPUT;
	}
	int code = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
	if (code == 127)
		return CLI_EXIT_INTERNAL;
	if (code != 0) {
		/* POV-Ray's own message (file and line) is above */
		fprintf(stderr, "drape: the scene %s did not bake\n", scene);
		return CLI_EXIT_INPUT;
	}
	struct stat st;
	if (stat(out_abs, &st) != 0) {
		fprintf(stderr,
		        "drape: povray-drape wrote no bake (is it Drape's "
		        "povray-drape? set DRAPE_POVRAY)\n");
		return CLI_EXIT_INTERNAL;
	}
	return CLI_EXIT_OK;
}
