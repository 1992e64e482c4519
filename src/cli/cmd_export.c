/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "cli.h"

#include <getopt.h>
#include <stddef.h>

static void usage(FILE *out)
{
	fprintf(out,
	        "usage: drape export SCENE.vdb OUT.vdb\n"
	        "\n"
	        "Writes a bake with its closest points as a standard OpenVDB\n"
	        "Vec3SGrid 'closest_point' of world positions, as Houdini,\n"
	        "Blender and vdb_print read them, in place of the packed\n"
	        "MaskGrid 'band' that drape bake writes (doc/bake.md).  The\n"
	        "points are those drape samples, within 0.01 voxel of the\n"
	        "packed ones; the file is up to four times the size.  drape\n"
	        "reads an exported bake too.\n"
	        "\n"
	        "options:\n"
	        "  -h, --help  this text\n");
}

int cli_export(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
	int c;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
		if (c == 'h') {
			usage(stdout);
			return CLI_EXIT_OK;
		}
		return cli_usage("export", "unknown option '%s'",
		                 argv[optind - 1]);
	}
	if (optind + 2 != argc)
		return cli_usage("export", "give a bake and an output file");
	const char *in = argv[optind], *out = argv[optind + 1];
	int refused = cli_refuse_input_as_output("export", out, &in, 1);
	if (refused)
		return refused;
	drape_error err;
	drape_bake *bake;
	if (drape_bake_read(in, &bake, &err))
		return cli_fail(&err);
	cli_signal_hold saved;
	cli_hold_signals(&saved);
	drape_status st = drape_bake_export(bake, out, &err);
	cli_release_signals(&saved);
	drape_bake_free(bake);
	return st ? cli_fail(&err) : CLI_EXIT_OK;
}
