/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "cli.h"

#include <getopt.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
	fprintf(
	    out,
	    "usage: drape mesh2pov [--name ID] [--crease DEG] MESH > mesh.inc\n"
	    "\n"
	    "Writes a mesh (OBJ, PLY, OFF, STL) as a POV-Ray mesh2 with\n"
	    "normals, read exactly as `drape bake` reads it, so the scene\n"
	    "renders the geometry that was baked.  In the scene:\n"
	    "\n"
	    "  #include \"mesh.inc\"\n"
	    "  object { room_mesh texture { ... } }\n"
	    "\n"
	    "options:\n"
	    "  --name ID      the #declare'd name (default: from the file\n"
	    "                 name, room.obj -> room_mesh)\n"
	    "  --crease DEG   faces meeting at a sharper angle keep their own\n"
	    "                 normals (default 30; 0 flat, 180 smooth)\n"
	    "  -h, --help     this text\n");
}

int cli_mesh2pov(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"name", required_argument, NULL, 'n'},
	    {"crease", required_argument, NULL, 'c'},
	    {"help", no_argument, NULL, 'h'},
	    {NULL, 0, NULL, 0}};
	drape_mesh_pov_options opt;
	drape_mesh_pov_options_init(&opt);
	int c;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":h", longopts, NULL)) != -1) {
		if (c == 'n')
			opt.name = optarg;
		else if (c == 'c') {
			if (cli_parse_double(optarg, 0, 180,
			                     &opt.crease_degrees))
				return cli_usage(
				    "mesh2pov",
				    "--crease wants degrees in 0..180, "
				    "got '%s'",
				    optarg);
		} else if (c == 'h') {
			usage(stdout);
			return CLI_EXIT_OK;
		} else if (c == ':')
			return cli_usage("mesh2pov", "%s needs a value",
			                 argv[optind - 1]);
		else
			return cli_usage("mesh2pov", "unknown option '%s'",
			                 argv[optind - 1]);
	}
	if (optind + 1 != argc)
		return cli_usage("mesh2pov", "give exactly one mesh file");
	drape_error err;
	char *text;
	size_t size;
	if (drape_mesh_pov(argv[optind], &opt, &text, &size, &err))
		return cli_fail(&err);
	size_t wrote = fwrite(text, 1, size, stdout);
	free(text);
	if (wrote != size || fflush(stdout) != 0) {
		fprintf(stderr, "drape mesh2pov: cannot write the output\n");
		return CLI_EXIT_INPUT;
	}
	return CLI_EXIT_OK;
}
