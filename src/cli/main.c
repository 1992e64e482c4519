/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape - the command-line front end: git-style subcommands. */
#include "cli.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

static void print_help(FILE *out)
{
	fprintf(
	    out,
	    "usage: drape <command> [options] [arguments]\n"
	    "       drape <command> --help\n"
	    "       drape --version\n"
	    "\n"
	    "Drag shadows, textures, caustics and other signals over the\n"
	    "surfaces of a POV-Ray scene without moving lights or objects.\n"
	    "\n"
	    "commands:\n");
	for (const cli_command *c = cli_commands; c->name; c++)
		fprintf(out, "  %-10s %s\n", c->name, c->summary);
	fprintf(
	    out,
	    "\n"
	    "exit status:\n"
	    "  0  success\n"
	    "  1  usage error (unknown command or option, bad option value)\n"
	    "  2  bad input (unreadable, malformed or contradictory files)\n"
	    "  3  internal error (out of memory, a bug)\n"
	    "\n"
	    "Errors are printed as 'drape: FILE:LINE:COL: message' where a\n"
	    "position is known.  See drape(1) for details.\n");
}

static const cli_command *find_command(const char *name)
{
	for (const cli_command *c = cli_commands; c->name; c++)
		if (strcmp(c->name, name) == 0)
			return c;
	return NULL;
}

/* The closest command name, to suggest on a typo; NULL if none is close. */
static const char *closest_command(const char *name)
{
	const char *best = NULL;
	size_t best_score = 3; /* suggest only within two edits */
	for (const cli_command *c = cli_commands; c->name; c++) {
		size_t la = strlen(name), lb = strlen(c->name);
		if (la > 32 || lb > 32)
			continue;
		size_t d[33][33];
		for (size_t i = 0; i <= la; i++)
			d[i][0] = i;
		for (size_t j = 0; j <= lb; j++)
			d[0][j] = j;
		for (size_t i = 1; i <= la; i++)
			for (size_t j = 1; j <= lb; j++) {
				size_t sub = d[i - 1][j - 1] +
				             (name[i - 1] != c->name[j - 1]);
				size_t del = d[i - 1][j] + 1,
				       ins = d[i][j - 1] + 1;
				size_t m = sub < del ? sub : del;
				d[i][j] = m < ins ? m : ins;
			}
		if (d[la][lb] < best_score) {
			best_score = d[la][lb];
			best = c->name;
		}
	}
	return best;
}

static int dispatch(int argc, char **argv)
{
	if (argc < 2) {
		print_help(stderr);
		return CLI_EXIT_USAGE;
	}
	const char *name = argv[1];
	if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
		print_help(stdout);
		return CLI_EXIT_OK;
	}
	if (strcmp(name, "--version") == 0) {
		printf("drape %s\n", drape_version());
		return CLI_EXIT_OK;
	}
	if (strcmp(name, "help") == 0) {
		if (argc < 3) {
			print_help(stdout);
			return CLI_EXIT_OK;
		}
		const cli_command *c = find_command(argv[2]);
		if (!c)
			goto unknown_help;
		char *sub_argv[] = {argv[2], "--help", NULL};
		return c->run(2, sub_argv);
	unknown_help:
		name = argv[2];
	} else if (name[0] == '-') {
		fprintf(stderr, "drape: unknown option '%s'\n", name);
		fprintf(stderr, "Try 'drape --help'.\n");
		return CLI_EXIT_USAGE;
	} else {
		const cli_command *c = find_command(name);
		if (c)
			return c->run(argc - 1, argv + 1);
	}
	fprintf(stderr, "drape: '%s' is not a drape command.\n", name);
	const char *hint = closest_command(name);
	if (hint)
		fprintf(stderr, "Did you mean '%s'?\n", hint);
	fprintf(stderr, "Try 'drape --help' for the list of commands.\n");
	return CLI_EXIT_USAGE;
}

/* Every command's standard output is checked once it is flushed: `drape
 * info > /dev/full` (or a closed pipe, a full disk) fails, it does not
 * report success over output that was never written. */
int main(int argc, char **argv)
{
	int rc = dispatch(argc, argv);
	if (fflush(stdout) != 0 || ferror(stdout)) {
		fprintf(stderr, "drape: writing standard output failed: %s\n",
		        strerror(errno));
		if (rc == CLI_EXIT_OK)
			rc = CLI_EXIT_INTERNAL;
	}
	return rc;
}
