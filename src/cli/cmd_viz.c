/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _GNU_SOURCE
#include "cli.h"

#include <getopt.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
	fprintf(
	    out,
	    "usage: drape viz [options] SCENE.vdb [SOLUTION.vdb] -o "
	    "FIELD.png\n"
	    "\n"
	    "Draws the deformation field of a solution, as in the paper's\n"
	    "Fig. 2: the bake's surfaces, a thin line from each undeformed\n"
	    "point to its deformed place, and the constraint handles (red\n"
	    "cross: where a drag starts, x_c; green dot: where it ends,\n"
	    "y_c).  Without a solution, the surfaces alone.  The automatic\n"
	    "camera frames the points that moved, from the side their\n"
	    "surfaces face.\n"
	    "\n"
	    "options:\n"
	    "  -o, --output FILE       the PNG to write (required)\n"
	    "      --block I           the solution of edit block I "
	    "(default 0)\n"
	    "      --size WxH          image size (default 960x720)\n"
	    "      --camera EX,EY,EZ,TX,TY,TZ\n"
	    "                          the camera at E looking at T "
	    "(default:\n"
	    "                          automatic)\n"
	    "      --up X,Y,Z          the camera's up (default: the "
	    "scene's up,\n"
	    "                          the axis most surfaces face)\n"
	    "      --fov DEGREES       vertical field of view (default "
	    "40)\n"
	    "      --lines N           at most N field lines (default "
	    "3000)\n"
	    "  -q, --quiet             no summary line\n"
	    "  -h, --help              this text\n");
}

/* n comma-separated numbers; 0 on success. */
static int parse_numbers(const char *s, double *v, int n)
{
	char buf[512];
	if (strlen(s) >= sizeof buf)
		return -1;
	strcpy(buf, s);
	char *save = NULL, *tok = strtok_r(buf, ",", &save);
	for (int i = 0; i < n; i++, tok = strtok_r(NULL, ",", &save))
		if (!tok || cli_parse_double(tok, -1e30, 1e30, &v[i]))
			return -1;
	return tok ? -1 : 0;
}

/* parse_options showed --help: nothing more to do. */
enum { HELP_SHOWN = -1 };

/* The options into vo, output, block and quiet; CLI_EXIT_OK to go on,
 * HELP_SHOWN, or the exit code. */
static int parse_options(int argc, char **argv, drape_viz_options *vo,
                         const char **output, long *block, int *quiet)
{
	static const struct option longopts[] = {
	    {"output", required_argument, NULL, 'o'},
	    {"block", required_argument, NULL, 'b'},
	    {"size", required_argument, NULL, 's'},
	    {"camera", required_argument, NULL, 'c'},
	    {"up", required_argument, NULL, 'u'},
	    {"fov", required_argument, NULL, 'f'},
	    {"lines", required_argument, NULL, 'l'},
	    {"quiet", no_argument, NULL, 'q'},
	    {"help", no_argument, NULL, 'h'},
	    {NULL, 0, NULL, 0}};
	long v;
	int c;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:qh", longopts, NULL)) != -1) {
		switch (c) {
		case 'o': *output = optarg; break;
		case 'b':
			if (cli_parse_long(optarg, 0, 1 << 20, block))
				return cli_usage(
				    "viz",
				    "--block wants a block number, "
				    "not '%s'",
				    optarg);
			break;
		case 's': {
			int w, h;
			char tail;
			if (sscanf(optarg, "%dx%d%c", &w, &h, &tail) != 2 ||
			    w < 16 || h < 16 || w > 16384 || h > 16384)
				return cli_usage(
				    "viz",
				    "--size wants WIDTHxHEIGHT, each in "
				    "16..16384, not '%s'",
				    optarg);
			vo->width = w;
			vo->height = h;
			break;
		}
		case 'c': {
			double n[6];
			if (parse_numbers(optarg, n, 6))
				return cli_usage("viz",
				                 "--camera wants six numbers "
				                 "EX,EY,EZ,TX,TY,TZ, not '%s'",
				                 optarg);
			memcpy(vo->eye, n, sizeof vo->eye);
			memcpy(vo->target, n + 3, sizeof vo->target);
			vo->has_camera = 1;
			break;
		}
		case 'u':
			if (parse_numbers(optarg, vo->up, 3))
				return cli_usage(
				    "viz",
				    "--up wants three numbers X,Y,Z, "
				    "not '%s'",
				    optarg);
			break;
		case 'f':
			if (cli_parse_double(optarg, 1, 170, &vo->fov_degrees))
				return cli_usage(
				    "viz",
				    "--fov wants degrees in 1..170, "
				    "not '%s'",
				    optarg);
			break;
		case 'l':
			if (cli_parse_long(optarg, 1, 100000000, &v))
				return cli_usage(
				    "viz", "--lines wants a count, not '%s'",
				    optarg);
			vo->max_lines = (int)v;
			break;
		case 'q': *quiet = 1; break;
		case 'h': usage(stdout); return HELP_SHOWN;
		case ':':
			return cli_usage("viz", "option '%s' needs a value",
			                 argv[optind - 1]);
		default:
			return cli_usage("viz", "unknown option '%s'",
			                 argv[optind - 1]);
		}
	}
	if (!*output)
		return cli_usage("viz", "no output file: give -o FIELD.png");
	if (optind + 1 != argc && optind + 2 != argc)
		return cli_usage("viz", "give a bake and, if any, a solution");
	return CLI_EXIT_OK;
}

int cli_viz(int argc, char **argv)
{
	const char *output = NULL;
	long block = 0;
	int quiet = 0;
	drape_viz_options vo;
	drape_viz_options_init(&vo);
	int code = parse_options(argc, argv, &vo, &output, &block, &quiet);
	if (code == HELP_SHOWN)
		return CLI_EXIT_OK;
	if (code != CLI_EXIT_OK)
		return code;
	const char *bake_path = argv[optind];
	const char *sol_path = optind + 2 == argc ? argv[optind + 1] : NULL;
	const char *inputs[2] = {bake_path, sol_path};
	code = cli_refuse_input_as_output("viz", output, inputs, 2);
	if (code != CLI_EXIT_OK)
		return code;
	drape_error err;
	drape_bake *bake = NULL;
	drape_solution **sols = NULL;
	size_t nsol = 0, lines = 0;
	unsigned char *rgb = NULL;
	int w = 0, h = 0, rc = CLI_EXIT_OK;
	drape_status st;
	if (drape_bake_read(bake_path, &bake, &err) ||
	    (sol_path && drape_solutions_read(sol_path, &sols, &nsol, &err))) {
		rc = cli_fail(&err);
		goto done;
	}
	if (sol_path && (size_t)block >= nsol) {
		rc = cli_usage("viz", "--block %ld, but %s holds %zu solutions",
		               block, sol_path, nsol);
		goto done;
	}
	if (drape_viz_render(bake, sol_path ? sols[block] : NULL, &vo, &rgb, &w,
	                     &h, &lines, &err)) {
		rc = cli_fail(&err);
		goto done;
	}
	cli_signal_hold saved;
	cli_hold_signals(&saved);
	st = drape_png_write(output, rgb, w, h, &err);
	cli_release_signals(&saved);
	if (st) {
		rc = cli_fail(&err);
		goto done;
	}
	if (!quiet)
		printf("wrote %s (%d x %d, %zu field lines)\n", output, w, h,
		       lines);
done:
	free(rgb);
	for (size_t i = 0; i < nsol; i++)
		drape_solution_free(sols[i]);
	free(sols);
	drape_bake_free(bake);
	return rc;
}
