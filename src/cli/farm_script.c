/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The shell script a farm submission's jobs run (drape-farm/SHOT/N.sh),
 * written out whole so that what each node does can be read, and run by
 * hand.  "N.sh bake" makes the bakes: povray-drape parses each frame,
 * bakes the scene into the cache (or finds it there) and ends there
 * ($DRAPE_BAKE_ONLY: no solve, photons or render); it is the one writer
 * of the cache.  "N.sh frames"
 * is one task of the array: its chunk of frames, each rendered into a
 * folder of its own beside the frames and renamed into place whole, with
 * the cache read only.  A frame already written since the submission
 * began is left alone, so a requeued task goes on where it stopped.
 */
#define _POSIX_C_SOURCE 200809L
#include "farm_script.h"

#include <stdio.h>
#include <string.h>

/* 'text', with every ' in it closed, escaped and opened again. */
static void quoted(FILE *f, const char *text)
{
	fputc('\'', f);
	for (const char *p = text; *p; p++)
		if (*p == '\'')
			fputs("'\\''", f);
		else
			fputc(*p, f);
	fputc('\'', f);
}

static void assign(FILE *f, const char *name, const char *value)
{
	fprintf(f, "%s=", name);
	quoted(f, value);
	fputc('\n', f);
}

int farm_script_write(FILE *f, const farm_script *s)
{
	fprintf(f,
	        "#!/bin/sh\n"
	        "# Written by `drape farm submit`: submission %d of the shot "
	        "%s.\n"
	        "# Usage: %d.sh bake | %d.sh frames (a task of a Slurm "
	        "array)\n"
	        "set -uf\n",
	        s->submission, s->ini, s->submission, s->submission);
	fputs("cd ", f);
	quoted(f, s->workdir);
	fputs(" || exit 1\n", f);
	for (int i = 0; i < s->env_count; i++) {
		fprintf(f, "export ");
		quoted(f, s->env[i]);
		fputc('\n', f);
	}
	fprintf(f, "export SOURCE_DATE_EPOCH=%lld\n", s->epoch);
	assign(f, "povray", s->povray);
	assign(f, "ini", s->ini);
	assign(f, "frames", s->frames);
	char out[4096];
	snprintf(out, sizeof out, "%s", s->out_dir[0] ? s->out_dir : ".");
	size_t n = strlen(out);
	while (n > 1 && out[n - 1] == '/')
		out[--n] = '\0';
	assign(f, "out", out);
	assign(f, "base", s->out_base);
	fprintf(f, "threads=%d\nchunk=%ld\n", s->threads, s->chunk);
	fputs(
	    "\n"
	    "if [ \"${1:-}\" = bake ]; then\n"
	    "\twhile read -r frame name; do\n"
	    "\t\techo \"drape farm: the bake of frame $frame\"\n"
	    "\t\tDRAPE_BAKE_ONLY=1 \"$povray\" \"$ini\" +SF\"$frame\" "
	    "+EF\"$frame\" -D -F +W8 +H8 -GS -GR +WT\"$threads\" ||\n"
	    "\t\t\t{ echo \"drape farm: frame $frame did not bake\" >&2; exit 1; "
	    "}\n"
	    "\tdone <\"$frames\"\n"
	    "\texit 0\n"
	    "fi\n"
	    "[ \"${1:-}\" = frames ] || { echo \"usage: $0 bake | frames\" >&2; "
	    "exit 2; }\n"
	    "task=${SLURM_ARRAY_TASK_ID:?not a task of a Slurm array}\n"
	    "# a folder of this run's own: a requeued run of the task never "
	    "shares it\n"
	    "tmp=$out/.drape-farm-tmp/${SLURM_ARRAY_JOB_ID:-$$}_${task}_"
	    "${SLURM_RESTART_COUNT:-0}\n"
	    "# the frames read the bakes the bake job made, and never write one\n"
	    "export DRAPE_BAKE_OPTIONS=\"${DRAPE_BAKE_OPTIONS:-} cache=read\"\n"
	    "mkdir -p \"$out\" || exit 1\n"
	    "list=$(sed -n \"$((task * chunk + 1)),$((task * chunk + chunk))p\" "
	    "\"$frames\")\n"
	    "set -- $list\n"
	    "while [ $# -ge 2 ]; do\n"
	    "\tframe=$1 name=$2\n"
	    "\tshift 2\n"
	    "\tif [ \"$out/$name\" -nt \"$frames\" ]; then\n"
	    "\t\techo \"drape farm: frame $frame was written already: "
	    "$out/$name\"\n"
	    "\t\tcontinue\n"
	    "\tfi\n"
	    "\trm -rf \"$tmp\" && mkdir -p \"$tmp\" || exit 1\n"
	    "\t\"$povray\" \"$ini\" +SF\"$frame\" +EF\"$frame\" -D "
	    "+WT\"$threads\" +O\"$tmp/$base\" ||\n"
	    "\t\t{ echo \"drape farm: frame $frame failed\" >&2; exit 1; }\n"
	    "\tif [ ! -s \"$tmp/$name\" ]; then\n"
	    "\t\techo \"drape farm: frame $frame: povray-drape wrote no $name "
	    "(it wrote: $(ls \"$tmp\"))\" >&2\n"
	    "\t\texit 1\n"
	    "\tfi\n"
	    "\tmv -f \"$tmp/$name\" \"$out/$name\" || exit 1\n"
	    "\trm -rf \"$tmp\"\n"
	    "\techo \"drape farm: frame $frame done: $out/$name\"\n"
	    "done\n"
	    "rmdir \"$out/.drape-farm-tmp\" 2>/dev/null\n"
	    "exit 0\n",
	    f);
	return ferror(f) ? -1 : 0;
}
