/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _GNU_SOURCE
#include "cli.h"

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
	fprintf(
	    out,
	    "usage: drape remap [options] SCENE.vdb SOLUTION.vdb < POINTS\n"
	    "\n"
	    "Reads points 'x y z', one per line, on standard input and\n"
	    "writes for each the point its signal comes from, x = g^-1(y)\n"
	    "(the inverse map of the solution, projected onto the surface),\n"
	    "on standard output, one line per input line.  Where the edit\n"
	    "moved nothing the point comes back unchanged.  Blank lines and\n"
	    "lines starting with '#' are copied through.\n"
	    "\n"
	    "options:\n"
	    "      --block I       the solution of edit block I (from 0; "
	    "default 0)\n"
	    "      --sigma S       the weight's width in scene units "
	    "(default: the\n"
	    "                      bake's point spacing r_M)\n"
	    "      --rotation      also write the rotation at each point "
	    "as a\n"
	    "                      quaternion 'qx qy qz qw' (it turns a "
	    "normal at y\n"
	    "                      into the normal to shade with at x)\n"
	    "  -h, --help          this text\n"
	    "\n"
	    "example:\n"
	    "  echo '0 0.5 0.1' | drape remap room.vdb room-solution.vdb\n");
}

/* Parses exactly three numbers; 0 on success. */
static int parse_point(const char *line, float p[3])
{
	const char *s = line;
	for (int a = 0; a < 3; a++) {
		char *end;
		errno = 0;
		double v = strtod(s, &end);
		if (end == s || errno == ERANGE || !isfinite(v) ||
		    fabs(v) > 3.0e38)
			return -1;
		p[a] = (float)v;
		s = end;
	}
	while (isspace((unsigned char)*s))
		s++;
	return *s ? -1 : 0;
}

static int remap_stream(const drape_map *map, int rotation)
{
	char *line = NULL;
	size_t cap = 0;
	ssize_t len;
	long lineno = 0;
	int rc = CLI_EXIT_OK;
	while ((len = getline(&line, &cap, stdin)) >= 0) {
		lineno++;
		while (len > 0 &&
		       (line[len - 1] == '\n' || line[len - 1] == '\r'))
			line[--len] = 0;
		const char *s = line;
		while (isspace((unsigned char)*s))
			s++;
		if (!*s || *s == '#') {
			printf("%s\n", line);
			continue;
		}
		float y[3], x[3], q[4];
		if (parse_point(s, y)) {
			fflush(stdout);
			fprintf(stderr,
			        "drape: <stdin>:%ld: expected three numbers "
			        "'x y z', got '%.60s'\n",
			        lineno, s);
			rc = CLI_EXIT_INPUT;
			break;
		}
		drape_map_eval(map, y, x, q);
		if (rotation)
			printf("%.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", x[0],
			       x[1], x[2], q[0], q[1], q[2], q[3]);
		else
			printf("%.9g %.9g %.9g\n", x[0], x[1], x[2]);
	}
	free(line);
	if (fflush(stdout) || ferror(stdout)) {
		fprintf(stderr, "drape: writing standard output failed\n");
		rc = CLI_EXIT_INTERNAL;
	}
	return rc;
}

int cli_remap(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"block", required_argument, NULL, 'b'},
	    {"sigma", required_argument, NULL, 's'},
	    {"rotation", no_argument, NULL, 'r'},
	    {"help", no_argument, NULL, 'h'},
	    {NULL, 0, NULL, 0}};
	long block = 0;
	int rotation = 0, c;
	drape_map_options mo;
	drape_map_options_init(&mo);
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":h", longopts, NULL)) != -1) {
		switch (c) {
		case 'b':
			if (cli_parse_long(optarg, 0, 1 << 20, &block))
				return cli_usage(
				    "remap",
				    "--block wants a block number, "
				    "not '%s'",
				    optarg);
			break;
		case 's':
			if (cli_parse_double(optarg, 1e-30, 1e30, &mo.sigma))
				return cli_usage(
				    "remap",
				    "--sigma wants a positive length, "
				    "not '%s'",
				    optarg);
			break;
		case 'r': rotation = 1; break;
		case 'h': usage(stdout); return CLI_EXIT_OK;
		case ':':
			return cli_usage("remap", "option '%s' needs a value",
			                 argv[optind - 1]);
		default:
			return cli_usage("remap", "unknown option '%s'",
			                 argv[optind - 1]);
		}
	}
	if (optind + 2 != argc)
		return cli_usage("remap", "give a bake and a solution");
	const char *bake_path = argv[optind], *sol_path = argv[optind + 1];
	drape_error err;
	drape_bake *bake = NULL;
	drape_solution **sols = NULL;
	size_t nsol = 0;
	drape_map *map = NULL;
	int rc;
	if (drape_bake_read(bake_path, &bake, &err) ||
	    drape_solutions_read(sol_path, &sols, &nsol, &err)) {
		rc = cli_fail(&err);
		goto done;
	}
	if ((size_t)block >= nsol) {
		rc = cli_usage("remap",
		               "--block %ld, but %s holds %zu solutions", block,
		               sol_path, nsol);
		goto done;
	}
	if (drape_map_new(bake, sols[block], &mo, &map, &err)) {
		if (!err.file[0])
			snprintf(err.file, sizeof err.file, "%s", sol_path);
		rc = cli_fail(&err);
		goto done;
	}
	rc = remap_stream(map, rotation);
done:
	drape_map_free(map);
	for (size_t i = 0; i < nsol; i++)
		drape_solution_free(sols[i]);
	free(sols);
	drape_bake_free(bake);
	return rc;
}
