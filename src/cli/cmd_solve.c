/* SPDX-License-Identifier: GPL-3.0-or-later */
#define _GNU_SOURCE
#include "cli.h"

#include <getopt.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *out)
{
	fprintf(out,
	        "usage: drape solve [options] SCENE.vdb EDITS.drape -o "
	        "SOLUTION.vdb\n"
	        "\n"
	        "Solves every drape { } block of EDITS.drape on the bake's\n"
	        "deformation points and writes the deformed points (position\n"
	        "and rotation per point, one PointDataGrid 'solution_I' per\n"
	        "block).  A block with a region is carried by the region's\n"
	        "flow (its handles land on their targets, the cloth never\n"
	        "folds); any other block by the hierarchical cloth.  Prints\n"
	        "the quality figures of each solve: where the inverse map\n"
	        "answers each target from, its folded area and area change\n"
	        "on the surface (doc/solve.md).\n"
	        "\n"
	        "options:\n"
	        "  -o, --output FILE   the solution .vdb to write (required)\n"
	        "      --block I       solve only block I (from 0)\n"
	        "      --vcycles N     V-cycles of the cloth (default: the "
	        "block's, 10)\n"
	        "      --json          the figures as one JSON object per "
	        "line\n"
	        "  -j, --threads N     worker threads (all cores)\n"
	        "  -q, --quiet         no figures\n"
	        "  -h, --help          this text\n");
}

static void print_report(int json, size_t block, const drape_edit *e,
                         const drape_solve_report *r, const drape_map_area *ar,
                         double sigma, double voxel, double rm)
{
	if (json) {
		printf("{\"block\":%zu,\"line\":%d,\"points\":%zu,"
		       "\"constraints\":%zu,\"constraint_error_max\":%.6g,"
		       "\"constraint_error_mean\":%.6g,\"surface_p50\":%.6g,"
		       "\"surface_p99\":%.6g,\"surface_max\":%.6g,"
		       "\"off_band\":%zu,\"strain_mean\":%.6g,"
		       "\"strain_max\":%.6g,\"foldovers\":%zu,\"vcycles\":%d,"
		       "\"point_updates\":%llu,\"seconds\":%.6f,\"history\":[",
		       block, drape_edit_pos(e).line, r->points, r->constraints,
		       r->constraint_error_max, r->constraint_error_mean,
		       r->surface_p50, r->surface_p99, r->surface_max,
		       r->off_band, r->strain_mean, r->strain_max, r->foldovers,
		       r->vcycles, (unsigned long long)r->point_updates,
		       r->seconds);
		for (int i = 0; i < r->history_count; i++)
			printf("%s%.6g", i ? "," : "", r->history[i]);
		printf(
		    "],\"flow_steps\":%d,\"map_sigma\":%.6g,"
		    "\"area_samples\":%zu,\"folded_samples\":%zu,"
		    "\"area_det_min\":%.6g,\"area_det_max\":%.6g,"
		    "\"area_change_mean\":%.6g,\"area_change_max\":%.6g,"
		    "\"handle_error_max\":%.6g,\"handle_error_mean\":%.6g}\n",
		    r->flow_steps, sigma, ar->samples, ar->folded, ar->det_min,
		    ar->det_max, ar->change_mean, ar->change_max,
		    ar->handle_max, ar->handle_mean);
		return;
	}
	printf("block %zu (line %d): %zu points, %zu constraints\n", block,
	       drape_edit_pos(e).line, r->points, r->constraints);
	printf("  constraint error   max %.3g  mean %.3g (scene units; max "
	       "%.3g voxels)\n",
	       r->constraint_error_max, r->constraint_error_mean,
	       r->constraint_error_max / voxel);
	printf("  surface distance   p50 %.3g  p99 %.3g  max %.3g voxels",
	       r->surface_p50, r->surface_p99, r->surface_max);
	if (r->off_band)
		printf("  (%zu points off the band)", r->off_band);
	printf("\n  spring strain      mean %.3g%%  max %.3g%%\n",
	       100 * r->strain_mean, 100 * r->strain_max);
	printf("  handles (map)      max %.3g  mean %.3g (scene units; max "
	       "%.3g voxels): g^-1 at each target, from its source\n",
	       ar->handle_max, ar->handle_mean, ar->handle_max / voxel);
	printf("  foldovers          %zu\n", r->foldovers);
	printf("  folded area        %zu of %zu samples of the edited area "
	       "(%.3g%%)\n",
	       ar->folded, ar->samples,
	       ar->samples ? 100.0 * (double)ar->folded / (double)ar->samples
	                   : 0.0);
	printf("  area change        mean %.3g%%  max %.3g%%  (rest area per "
	       "edited area %.3g .. %.3g)\n",
	       100 * ar->change_mean, 100 * ar->change_max, ar->det_min,
	       ar->det_max);
	printf("  map weight         sigma %.3g (%.3g r_M)\n", sigma,
	       sigma / rm);
	if (r->flow_steps)
		printf("  solve              region's flow, %d steps, %llu "
		       "point updates, %.1f ms\n",
		       r->flow_steps, (unsigned long long)r->point_updates,
		       1e3 * r->seconds);
	else
		printf("  solve              %d V-cycles, %llu point updates, "
		       "%.1f ms\n",
		       r->vcycles, (unsigned long long)r->point_updates,
		       1e3 * r->seconds);
}

/* parse_options showed --help: nothing more to do. */
enum { HELP_SHOWN = -1 };

typedef struct solve_args {
	const char *output;
	long block; /* -1: every block */
	int quiet, json;
	drape_solve_options opt;
} solve_args;

/* The options into a; CLI_EXIT_OK to go on, HELP_SHOWN, or the exit code. */
static int parse_options(int argc, char **argv, solve_args *a)
{
	static const struct option longopts[] = {
	    {"output", required_argument, NULL, 'o'},
	    {"block", required_argument, NULL, 'b'},
	    {"vcycles", required_argument, NULL, 'v'},
	    {"json", no_argument, NULL, 'J'},
	    {"threads", required_argument, NULL, 'j'},
	    {"quiet", no_argument, NULL, 'q'},
	    {"help", no_argument, NULL, 'h'},
	    {NULL, 0, NULL, 0}};
	long v;
	int c;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, ":o:j:qh", longopts, NULL)) != -1) {
		switch (c) {
		case 'o': a->output = optarg; break;
		case 'b':
			if (cli_parse_long(optarg, 0, 1 << 20, &a->block))
				return cli_usage(
				    "solve",
				    "--block wants a block number, not '%s'",
				    optarg);
			break;
		case 'v':
			if (cli_parse_long(optarg, 1, 1000, &v))
				return cli_usage(
				    "solve",
				    "--vcycles wants a count in 1..1000, not "
				    "'%s'",
				    optarg);
			a->opt.vcycles = (int)v;
			break;
		case 'J': a->json = 1; break;
		case 'j':
			if (cli_parse_long(optarg, 1, 1024, &v))
				return cli_usage(
				    "solve",
				    "--threads wants a count in 1..1024, not "
				    "'%s'",
				    optarg);
			a->opt.threads = (int)v;
			break;
		case 'q': a->quiet = 1; break;
		case 'h': usage(stdout); return HELP_SHOWN;
		case ':':
			return cli_usage("solve", "option '%s' needs a value",
			                 argv[optind - 1]);
		default:
			return cli_usage("solve", "unknown option '%s'",
			                 argv[optind - 1]);
		}
	}
	if (!a->output)
		return cli_usage("solve",
		                 "no output file: give -o SOLUTION.vdb");
	if (optind + 2 != argc)
		return cli_usage("solve", "give a bake and an edits file");
	return CLI_EXIT_OK;
}

/* Solves the chosen blocks into sols (nsol of them), reporting each. */
static int solve_blocks(const solve_args *a, drape_solver *solver,
                        const drape_bake *bake, const drape_edit_list *edits,
                        const char *edits_path, drape_solution **sols,
                        size_t *nsol)
{
	drape_error err;
	drape_bake_summary sum;
	drape_bake_summarize(bake, &sum);
	for (size_t i = 0; i < drape_edit_list_count(edits); i++) {
		if (a->block >= 0 && (size_t)a->block != i)
			continue;
		const drape_edit *e = drape_edit_list_get(edits, i);
		drape_solve_report rep;
		if (drape_solve(solver, e, edits_path, NULL, &a->opt,
		                &sols[*nsol], &rep, &err))
			return cli_fail(&err);
		(*nsol)++;
		if (a->quiet)
			continue;
		/* the fold report: the inverse map, measured on the surface */
		drape_map_options mo;
		drape_map_options_init(&mo);
		mo.threads = a->opt.threads;
		drape_map *map = NULL;
		drape_map_area area;
		if (drape_map_new(bake, sols[*nsol - 1], &mo, &map, &err) ||
		    drape_map_area_report(map, a->opt.threads, &area, &err)) {
			drape_map_free(map);
			return cli_fail(&err);
		}
		print_report(a->json, i, e, &rep, &area, drape_map_sigma(map),
		             sum.voxel_size, sum.rM);
		drape_map_free(map);
	}
	return CLI_EXIT_OK;
}

int cli_solve(int argc, char **argv)
{
	solve_args a = {.block = -1};
	drape_solve_options_init(&a.opt);
	int rc = parse_options(argc, argv, &a);
	if (rc == HELP_SHOWN)
		return CLI_EXIT_OK;
	if (rc != CLI_EXIT_OK)
		return rc;
	const char *bake_path = argv[optind], *edits_path = argv[optind + 1];
	rc = cli_refuse_input_as_output("solve", a.output,
	                                (const char *const *)argv + optind, 2);
	if (rc != CLI_EXIT_OK)
		return rc;

	drape_error err;
	drape_edit_list *edits = NULL;
	drape_bake *bake = NULL;
	drape_solver *solver = NULL;
	drape_solution **sols = NULL;
	size_t nsol = 0, count = 0;
	if (drape_edits_read(edits_path, &edits, &err) ||
	    drape_bake_read(bake_path, &bake, &err) ||
	    drape_solver_new(bake, a.opt.threads, &solver, &err)) {
		rc = cli_fail(&err);
		goto done;
	}
	count = drape_edit_list_count(edits);
	if (count == 0) {
		fprintf(stderr, "drape: %s: no drape { } block\n", edits_path);
		rc = CLI_EXIT_INPUT;
	} else if (a.block >= (long)count) {
		rc = cli_usage("solve", "--block %ld, but %s has %zu blocks",
		               a.block, edits_path, count);
	} else if (!(sols = calloc(count, sizeof *sols))) {
		rc = CLI_EXIT_INTERNAL;
	} else {
		rc = solve_blocks(&a, solver, bake, edits, edits_path, sols,
		                  &nsol);
		if (rc == CLI_EXIT_OK) {
			cli_signal_hold saved;
			cli_hold_signals(&saved);
			if (drape_solutions_write(
			        (const drape_solution *const *)sols, nsol,
			        a.output, &err))
				rc = cli_fail(&err);
			cli_release_signals(&saved);
		}
	}
done:
	for (size_t i = 0; i < nsol; i++)
		drape_solution_free(sols[i]);
	free(sols);
	drape_solver_free(solver);
	drape_bake_free(bake);
	drape_edit_list_free(edits);
	return rc;
}
