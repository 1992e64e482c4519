/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _GNU_SOURCE
#include "cli.h"

#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>

static void usage(FILE *out)
{
	fprintf(out,
	        "usage: drape info [--json] SCENE.vdb\n"
	        "\n"
	        "Describes a bake: settings, points and measured minimum\n"
	        "distance per level, active voxels, memory, file size, bounds\n"
	        "and the input meshes' checksums.\n"
	        "\n"
	        "options:\n"
	        "  --json      one JSON object on stdout, for scripts\n"
	        "  -h, --help  this text\n");
}

/* Prints s as a JSON string. */
static void json_string(const char *s)
{
	putchar('"');
	for (; *s; s++) {
		unsigned char ch = (unsigned char)*s;
		if (ch == '"' || ch == '\\')
			printf("\\%c", ch);
		else if (ch < 0x20)
			printf("\\u%04x", ch);
		else
			putchar(ch);
	}
	putchar('"');
}

static void json_number(double v)
{
	if (isfinite(v))
		printf("%.9g", v);
	else
		printf("null");
}

/* What both listings show. */
typedef struct info {
	const char *path;
	long long file_size;
	drape_bake_summary s;
	double min_distance[16];
} info;

static void print_json(const drape_bake *bake, const info *in)
{
	const drape_bake_summary *s = &in->s;
	printf("{\"file\":");
	json_string(in->path);
	printf(",\"file_size\":%lld,\"resolution\":%d,\"voxel_size\":",
	       in->file_size, s->resolution);
	json_number(s->voxel_size);
	printf(",\"band\":");
	json_number(s->band);
	printf(",\"active_voxels\":%" PRIu64 ",\"bricks\":%" PRIu64
	       ",\"memory_bytes\":%" PRIu64 ",\"seed\":%" PRIu64 ",\"r0\":",
	       s->active_voxels, s->bricks, s->memory_bytes, s->seed);
	json_number(s->r0);
	printf(",\"rM\":");
	json_number(s->rM);
	printf(",\"points\":%" PRIu64 ",\"bounds_min\":[", s->points);
	for (int a = 0; a < 3; a++) {
		json_number(s->bounds_min[a]);
		printf(a < 2 ? "," : "],\"bounds_max\":[");
	}
	for (int a = 0; a < 3; a++) {
		json_number(s->bounds_max[a]);
		printf(a < 2 ? "," : "]");
	}
	printf(",\"levels\":[");
	for (int j = 0; j < s->levels; j++) {
		printf("%s{\"level\":%d,\"points\":%" PRIu64 ",\"radius\":",
		       j ? "," : "", j, s->level_points[j]);
		json_number(s->level_radius[j]);
		printf(",\"min_distance\":");
		json_number(in->min_distance[j]);
		printf("}");
	}
	printf("],\"meshes\":[");
	for (size_t i = 0; i < s->mesh_count; i++) {
		const char *name;
		uint64_t sum, tris, degen;
		drape_bake_object_info(bake, i, &name, &sum, &tris, &degen,
		                       NULL);
		printf("%s{\"object\":%zu,\"name\":", i ? "," : "", i);
		json_string(name);
		printf(",\"checksum\":\"%016" PRIx64 "\",\"triangles\":%" PRIu64
		       ",\"degenerate\":%" PRIu64 ",\"samples\":%" PRIu64 "}",
		       sum, tris, degen, drape_bake_object_samples(bake, i));
	}
	printf("]}\n");
}

static void print_text(const drape_bake *bake, const info *in)
{
	const drape_bake_summary *s = &in->s;
	printf("bake        %s (%lld bytes)\n", in->path, in->file_size);
	printf("grid        %d voxels across, voxel %.6g, band ±%g voxels\n",
	       s->resolution, s->voxel_size, s->band);
	printf("            %" PRIu64 " active voxels in %" PRIu64 " bricks\n",
	       s->active_voxels, s->bricks);
	printf("memory      %.1f MiB (grid and points)\n",
	       (double)s->memory_bytes / (1024.0 * 1024.0));
	printf("bounds      (%.6g, %.6g, %.6g) .. (%.6g, %.6g, %.6g)\n",
	       s->bounds_min[0], s->bounds_min[1], s->bounds_min[2],
	       s->bounds_max[0], s->bounds_max[1], s->bounds_max[2]);
	printf("seed        %" PRIu64 "\n", s->seed);
	printf("points      %" PRIu64 " in %d levels (r0 %.6g, rM %.6g)\n",
	       s->points, s->levels, s->r0, s->rM);
	printf("  level     points     radius   min distance\n");
	for (int j = 0; j < s->levels; j++)
		printf("  %5d %10" PRIu64 " %10.6g %14.6g\n", j,
		       s->level_points[j], s->level_radius[j],
		       in->min_distance[j]);
	printf("objects\n");
	for (size_t i = 0; i < s->mesh_count; i++) {
		const char *name;
		uint64_t sum, tris, degen;
		drape_bake_object_info(bake, i, &name, &sum, &tris, &degen,
		                       NULL);
		uint64_t samples = drape_bake_object_samples(bake, i);
		if (samples)
			printf("  %zu  %s  %" PRIu64 " surface samples", i,
			       name, samples);
		else
			printf("  %zu  %s  %" PRIu64 " triangles", i, name,
			       tris);
		if (degen)
			printf(" (%" PRIu64 " degenerate skipped)", degen);
		printf("  checksum %016" PRIx64 "\n", sum);
	}
}

int cli_info(int argc, char **argv)
{
	static const struct option longopts[] = {
	    {"json", no_argument, NULL, 'J'},
	    {"help", no_argument, NULL, 'h'},
	    {NULL, 0, NULL, 0}};
	int json = 0, c;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
		if (c == 'J')
			json = 1;
		else if (c == 'h') {
			usage(stdout);
			return CLI_EXIT_OK;
		} else
			return cli_usage("info", "unknown option '%s'",
			                 argv[optind - 1]);
	}
	if (optind + 1 != argc)
		return cli_usage("info", "give exactly one .vdb file");
	info in = {.path = argv[optind]};

	drape_error err;
	drape_bake *bake;
	if (drape_bake_read(in.path, &bake, &err))
		return cli_fail(&err);
	drape_bake_summarize(bake, &in.s);
	for (int j = 0; j < in.s.levels; j++)
		if (drape_bake_min_distance(bake, j, &in.min_distance[j],
		                            &err)) {
			drape_bake_free(bake);
			return cli_fail(&err);
		}
	struct stat st;
	in.file_size = stat(in.path, &st) == 0 ? (long long)st.st_size : -1;
	if (json)
		print_json(bake, &in);
	else
		print_text(bake, &in);
	drape_bake_free(bake);
	return CLI_EXIT_OK;
}
