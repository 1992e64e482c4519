/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _GNU_SOURCE
#include "cli.h"
#include "cli_scene.h"

#include <getopt.h>
#include <stdint.h>
#include <string.h>
#include <strings.h>

static void usage(FILE *out)
{
	fprintf(
	    out,
	    "usage: drape bake [options] SCENE.pov -o SCENE.vdb\n"
	    "       drape bake [options] MESH... -o SCENE.vdb\n"
	    "\n"
	    "Bakes a POV-Ray scene's surfaces, or meshes (OBJ, PLY, OFF,\n"
	    "STL; each file one object, numbered from 0 in command-line\n"
	    "order), into one OpenVDB file: the closest-point grid\n"
	    "'closest_point' and the deformation point hierarchy\n"
	    "'deformation_points'.\n"
	    "\n"
	    "A scene is parsed by povray-drape (includes, macros, clock,\n"
	    "POV-Ray's configuration) and every top-level object the camera\n"
	    "can see is sampled with POV-Ray's own rays: planes, primitives,\n"
	    "CSG, isosurfaces, text, meshes.  Each is one object of the bake.\n"
	    "Infinite objects and backdrops (a sky sphere) are cut by the\n"
	    "bake box: the finite objects' bounds grown by 10%% of their\n"
	    "longest side.  Lights, looks_like and no_image objects are left\n"
	    "out, and so are surfaces hidden inside another opaque object\n"
	    "the camera is outside (a floor's part inside a ball sunk into it).\n"
	    "\n"
	    "options:\n"
	    "  -o, --output FILE     the .vdb to write (required)\n"
	    "  -r, --resolution N    voxels across the longest axis "
	    "(256)\n"
	    "      --band V          narrow band half-width in voxels "
	    "(3)\n"
	    "      --r0 R            coarsest point spacing, scene units\n"
	    "                        (5%% of the bounding-box diagonal)\n"
	    "      --levels L        hierarchy levels (5); finest spacing\n"
	    "                        rM = r0 / 2^(L-1)\n"
	    "      --points N        about N finest-level points: sets rM;\n"
	    "                        r0 becomes rM * 2^(L-1)\n"
	    "      --seed S          random seed (1); same inputs and seed\n"
	    "                        give the same file\n"
	    "  -j, --threads N       worker threads (all cores)\n"
	    "scenes only:\n"
	    "      --box X0,Y0,Z0,X1,Y1,Z1  the bake box (instead of the\n"
	    "                        finite objects' bounds and margin)\n"
	    "      --only A,B        bake only the objects written\n"
	    "                        object { A ... }, object { B ... }\n"
	    "      --exclude A,B     bake all objects but those\n"
	    "      --clock V         POV-Ray's clock (+K V)\n"
	    "      --declare N=V     POV-Ray's Declare=N=V\n"
	    "      --library DIR     POV-Ray's include path +L DIR\n"
	    "      --povray OPT      any POV-Ray option, as povray takes it\n"
	    "                        (repeat for more)\n"
	    "  environment: DRAPE_POVRAY, the povray-drape to run\n"
	    "  -q, --quiet           no progress bar\n"
	    "  -h, --help            this text\n");
}

/* parse_options showed --help: nothing more to do. */
enum { HELP_SHOWN = -1 };

/* The options into opt; CLI_EXIT_OK to go on, HELP_SHOWN, or the exit
 * code. */
static int add_povray(cli_scene_options *so, const char *prefix,
                      const char *value)
{
	if (so->argc == CLI_SCENE_MAX_ARGS)
		return cli_usage("bake", "too many POV-Ray options");
	char *slot = so->storage[so->argc];
	if ((size_t)snprintf(slot, sizeof so->storage[0], "%s%s", prefix,
	                     value) >= sizeof so->storage[0])
		return cli_usage("bake", "POV-Ray option too long: '%s'",
		                 value);
	so->argv[so->argc++] = slot;
	return CLI_EXIT_OK;
}

static int check_box(const char *v)
{
	double b[6];
	char tail;
	if (sscanf(v, "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3],
	           &b[4], &b[5], &tail) != 6 ||
	    !(b[0] < b[3] && b[1] < b[4] && b[2] < b[5]))
		return cli_usage("bake",
		                 "--box wants X0,Y0,Z0,X1,Y1,Z1 with X0 < X1, "
		                 "Y0 < Y1, Z0 < Z1, not '%s'",
		                 v);
	return CLI_EXIT_OK;
}

static int parse_options(int argc, char **argv, drape_bake_options *opt,
                         const char **output, int *quiet, cli_scene_options *so)
{
	static const struct option longopts[] = {
	    {"output", required_argument, NULL, 'o'},
	    {"resolution", required_argument, NULL, 'r'},
	    {"band", required_argument, NULL, 'b'},
	    {"r0", required_argument, NULL, '0'},
	    {"levels", required_argument, NULL, 'l'},
	    {"points", required_argument, NULL, 'p'},
	    {"seed", required_argument, NULL, 's'},
	    {"threads", required_argument, NULL, 'j'},
	    {"quiet", no_argument, NULL, 'q'},
	    {"help", no_argument, NULL, 'h'},
	    {"box", required_argument, NULL, 'B'},
	    {"only", required_argument, NULL, 'O'},
	    {"exclude", required_argument, NULL, 'X'},
	    {"clock", required_argument, NULL, 'K'},
	    {"declare", required_argument, NULL, 'D'},
	    {"library", required_argument, NULL, 'L'},
	    {"povray", required_argument, NULL, 'P'},
	    {NULL, 0, NULL, 0}};
	int code;
	int c;
	long v;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:r:j:qh", longopts, NULL)) !=
	       -1) {
		switch (c) {
		case 'o': *output = optarg; break;
		case 'r':
			if (cli_parse_long(optarg, DRAPE_RESOLUTION_MIN,
			                   DRAPE_RESOLUTION_MAX, &v))
				return cli_usage(
				    "bake",
				    "--resolution wants an integer in %d..%d, "
				    "not '%s'",
				    DRAPE_RESOLUTION_MIN, DRAPE_RESOLUTION_MAX,
				    optarg);
			opt->resolution = (int)v;
			break;
		case 'b':
			if (cli_parse_double(optarg, DRAPE_BAND_MIN,
			                     DRAPE_BAND_MAX, &opt->band))
				return cli_usage(
				    "bake",
				    "--band wants a number of voxels in "
				    "%d..%d, not '%s'",
				    DRAPE_BAND_MIN, DRAPE_BAND_MAX, optarg);
			break;
		case '0':
			if (cli_parse_double(optarg, 1e-300, 1e300, &opt->r0))
				return cli_usage(
				    "bake",
				    "--r0 wants a positive length, not '%s'",
				    optarg);
			break;
		case 'l':
			if (cli_parse_long(optarg, 1, DRAPE_LEVELS_MAX, &v))
				return cli_usage(
				    "bake",
				    "--levels wants an integer in 1..%d, not "
				    "'%s'",
				    DRAPE_LEVELS_MAX, optarg);
			opt->levels = (int)v;
			break;
		case 'p':
			if (cli_parse_long(optarg, 1, 100000000, &v))
				return cli_usage(
				    "bake",
				    "--points wants a count in 1..100000000, "
				    "not '%s'",
				    optarg);
			opt->points = (uint64_t)v;
			break;
		case 's':
			if (cli_parse_long(optarg, 0, INT64_MAX, &v))
				return cli_usage(
				    "bake",
				    "--seed wants a non-negative integer, not "
				    "'%s'",
				    optarg);
			opt->seed = (uint64_t)v;
			break;
		case 'j':
			if (cli_parse_long(optarg, 1, 1024, &v))
				return cli_usage(
				    "bake",
				    "--threads wants a count in 1..1024, not "
				    "'%s'",
				    optarg);
			opt->threads = (int)v;
			break;
		case 'q': *quiet = 1; break;
		case 'h': usage(stdout); return HELP_SHOWN;
		case 'B':
			if ((code = check_box(optarg)) != CLI_EXIT_OK)
				return code;
			so->box = optarg;
			break;
		case 'O': so->only = optarg; break;
		case 'X': so->exclude = optarg; break;
		case 'K':
			if ((code = add_povray(so, "+K", optarg)) !=
			    CLI_EXIT_OK)
				return code;
			break;
		case 'D':
			if (!strchr(optarg, '='))
				return cli_usage(
				    "bake",
				    "--declare wants NAME=VALUE, not "
				    "'%s'",
				    optarg);
			if ((code = add_povray(so, "Declare=", optarg)) !=
			    CLI_EXIT_OK)
				return code;
			break;
		case 'L':
			if ((code = add_povray(so, "+L", optarg)) !=
			    CLI_EXIT_OK)
				return code;
			break;
		case 'P':
			if ((code = add_povray(so, "", optarg)) != CLI_EXIT_OK)
				return code;
			break;
		case ':':
			return cli_usage("bake", "option '%s' needs a value",
			                 argv[optind - 1]);
		default:
			return cli_usage("bake", "unknown option '%s'",
			                 argv[optind - 1]);
		}
	}
	if (!*output)
		return cli_usage("bake", "no output file: give -o SCENE.vdb");
	if (optind >= argc)
		return cli_usage("bake", "no scene or meshes to bake");
	if (opt->points && opt->r0 > 0 && opt->levels > 0)
		return cli_usage(
		    "bake", "give at most two of --r0, --levels, --points");
	return CLI_EXIT_OK;
}

static void print_summary(const drape_bake *bake, const char *output)
{
	drape_bake_summary s;
	drape_bake_summarize(bake, &s);
	uint64_t degenerate = 0;
	for (size_t i = 0; i < s.mesh_count; i++) {
		uint64_t d = 0;
		drape_bake_object_info(bake, i, NULL, NULL, NULL, &d, NULL);
		degenerate += d;
	}
	fprintf(stderr,
	        "drape: wrote %s: %llu active voxels (voxel %.6g), "
	        "%llu points in %d levels (r0 %.6g, rM %.6g)",
	        output, (unsigned long long)s.active_voxels, s.voxel_size,
	        (unsigned long long)s.points, s.levels, s.r0, s.rM);
	if (degenerate)
		fprintf(stderr, ", %llu degenerate faces skipped",
		        (unsigned long long)degenerate);
	fputc('\n', stderr);
}

static int is_scene(const char *path)
{
	size_t n = strlen(path);
	return n > 4 && strcasecmp(path + n - 4, ".pov") == 0;
}

int cli_bake(int argc, char **argv)
{
	drape_bake_options opt;
	drape_bake_options_init(&opt);
	const char *output = NULL;
	int quiet = 0;
	cli_scene_options so;
	memset(&so, 0, sizeof so);
	int code = parse_options(argc, argv, &opt, &output, &quiet, &so);
	if (code == HELP_SHOWN)
		return CLI_EXIT_OK;
	if (code != CLI_EXIT_OK)
		return code;
	int scenes = 0;
	for (int i = optind; i < argc; i++)
		scenes += is_scene(argv[i]);
	if (scenes && argc - optind > 1)
		return cli_usage("bake", "bake one scene alone, not with other "
		                         "scenes or meshes");
	if (!scenes && (so.box || so.only || so.exclude || so.argc))
		return cli_usage("bake",
		                 "--box, --only, --exclude and POV-Ray's "
		                 "options are for scenes (.pov)");

	code = cli_refuse_input_as_output("bake", output,
	                                  (const char *const *)argv + optind,
	                                  (size_t)(argc - optind));
	if (code != CLI_EXIT_OK)
		return code;
	if (scenes)
		return cli_bake_scene(argv[optind], output, &opt, &so, quiet);
	cli_progress bar;
	cli_progress_init(&bar, quiet);
	drape_progress hook = cli_progress_hook(&bar);
	drape_error err;
	drape_bake *bake = NULL;
	drape_status st = drape_bake_meshes((const char *const *)argv + optind,
	                                    (size_t)(argc - optind), &opt,
	                                    &hook, &bake, &err);
	if (!st) {
		if (hook.fn)
			hook.fn(hook.user, "write", 0, 1);
		cli_signal_hold saved;
		cli_hold_signals(&saved);
		st = drape_bake_write(bake, output, &err);
		cli_release_signals(&saved);
		if (!st && hook.fn)
			hook.fn(hook.user, "write", 1, 1);
	}
	cli_progress_end(&bar);
	if (st) {
		drape_bake_free(bake);
		return cli_fail(&err);
	}
	if (!quiet)
		print_summary(bake, output);
	drape_bake_free(bake);
	return CLI_EXIT_OK;
}
