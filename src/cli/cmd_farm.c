/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape farm submit | status | resume: an edited animation rendered on a
 * cluster.  A shot's record lives in drape-farm/NAME/ in the folder the
 * shot is submitted from (the cluster's shared file system):
 *
 *   shot       the INI, the working folder, the frames asked for, the
 *              render date, povray-drape and the environment of the nodes
 *   jobs       one line a submission: N, frames job, bake job, tasks, chunk
 *   N.frames   "FRAME NAME" lines, the frames submission N renders
 *   N.sh       the script its jobs run (farm_script.c)
 *   log/       Slurm's output of every job and task
 *
 * What a frame's state is comes from the frames' folder (a whole file is
 * done) and, for the rest, from the scheduler (farm_scheduler.h).
 */
#define _GNU_SOURCE
#include "cli.h"
#include "farm_scheduler.h"
#include "farm_script.h"
#include "farm_shot.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define FARM_DIR "drape-farm"
#define FARM_ENV_MAX 8
#define FARM_SBATCH_MAX 32

static const char *const forwarded_env[] = {"DRAPE_POVRAY_PLUGIN",
                                            "DRAPE_CACHE", "DRAPE_BAKE_OPTIONS",
                                            "POV_INCLUDE_PATH", NULL};

/* snprintf for texts whose parts are bounded by PATH_MAX each: a cut
 * path then fails to open, loudly, rather than naming another file. */
static void format_text(char *out, size_t size, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static void format_text(char *out, size_t size, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(out, size, fmt, ap);
	va_end(ap);
}

static void print_usage(FILE *out)
{
	fprintf(
	    out,
	    "usage: drape farm submit SHOT.ini [--frames LIST] [--chunk N]\n"
	    "                         [--partition P] [--threads N] [--dry-run]\n"
	    "                         [-- SBATCH-OPTIONS...]\n"
	    "       drape farm status [JOB | SHOT.ini]\n"
	    "       drape farm resume [JOB | SHOT.ini] [--partition P]\n"
	    "                         [-- SBATCH-OPTIONS...]\n"
	    "\n"
	    "Renders a POV-Ray animation with drape { } edits on a Slurm\n"
	    "cluster, each frame as povray-drape renders it locally.\n"
	    "\n"
	    "submit   one job bakes the scene (each frame's bake, into the\n"
	    "         cache), then a job array renders the frames after it:\n"
	    "         CHUNK frames a task, each written whole (a temporary\n"
	    "         file, then a rename).  Prints both job ids.\n"
	    "status   frames done, running, queued, failed and left, from\n"
	    "         the frames' folder and Slurm's accounting.\n"
	    "resume   submits again only the frames missing or incomplete\n"
	    "         (none that is queued or running).\n"
	    "\n"
	    "SHOT.ini is an ordinary POV-Ray INI of an animation\n"
	    "(Input_File_Name, Initial_Frame/Final_Frame or +KFI/+KFF, the\n"
	    "clocks, Output_File_Name ...); SHOT.ini[Section] reads a section.\n"
	    "JOB is a job id that submit printed; without one, the shot\n"
	    "submitted last from this folder.  The record of a shot is kept\n"
	    "in " FARM_DIR "/NAME/ here, and must be on the file system the\n"
	    "nodes share.\n"
	    "\n"
	    "options:\n"
	    "  --frames LIST     frames of the shot: 1-240, or 1-8,12,20-24\n"
	    "                    (default: all, or the INI's subset)\n"
	    "  --chunk N         frames a task renders (default 1)\n"
	    "  --partition P     Slurm's partition (default: its own)\n"
	    "  --threads N       render threads a frame, and CPUs a task\n"
	    "                    (default 1: +WT1, bitwise reproducible with\n"
	    "                    radiosity and jittered area lights too)\n"
	    "  --dry-run         print the frames and their files; submit\n"
	    "                    nothing\n"
	    "  -- OPTIONS        passed to sbatch as they are (--time=,\n"
	    "                    --mem=, --account= ...)\n"
	    "\n"
	    "Every frame carries the shot's render date, SOURCE_DATE_EPOCH\n"
	    "(yours when set, else the time of the submit; status prints\n"
	    "it): SOURCE_DATE_EPOCH=E povray-drape SHOT.ini +WT1 renders the\n"
	    "same files, byte for byte.  Exit status 2: the INI names no\n"
	    "animation, the frames are not the shot's, or Slurm does not\n"
	    "answer; nothing is submitted then.  See doc/farm.md.\n");
}

static int farm_usage(const char *fmt, const char *arg)
{
	fprintf(stderr, "drape farm: ");
	fprintf(stderr, fmt, arg);
	fprintf(stderr, "\n(drape farm --help for usage)\n");
	return CLI_EXIT_USAGE;
}

static int input_error(const char *why)
{
	fprintf(stderr, "drape farm: %s\n", why);
	return CLI_EXIT_INPUT;
}

static int out_of_memory(void)
{
	fprintf(stderr, "drape farm: out of memory\n");
	return CLI_EXIT_INTERNAL;
}

/* --- the record of a shot ------------------------------------------------ */

typedef struct shot_record {
	char dir[PATH_MAX + 32]; /* absolute: WORKDIR/drape-farm/NAME */
	char workdir[PATH_MAX];
	char ini[PATH_MAX];
	char frames[4096]; /* the list asked for, "" for all */
	char povray[PATH_MAX];
	long long epoch;
	int threads;
	int env_count;
	char env[FARM_ENV_MAX][2048];
	char partition[256]; /* "" for Slurm's default */
	int sbatch_count;    /* the user's own options for sbatch */
	char sbatch[FARM_SBATCH_MAX][512];
} shot_record;

typedef struct submission {
	int number;
	char job[32], bake[32];
	long tasks, chunk;
} submission;

typedef struct submissions {
	submission *at;
	size_t count;
} submissions;

/* Writes path whole: a temporary file beside it, then a rename. */
static int write_whole(const char *path, const char *text, mode_t mode)
{
	char tmp[PATH_MAX + 64];
	snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
	FILE *f = fopen(tmp, "w");
	if (!f)
		return -1;
	int bad = fputs(text, f) < 0;
	bad |= fclose(f) != 0;
	if (!bad)
		bad = chmod(tmp, mode) != 0 || rename(tmp, path) != 0;
	if (bad)
		unlink(tmp);
	return bad ? -1 : 0;
}

static char *read_all(const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f)
		return NULL;
	size_t cap = 4096, len = 0;
	char *buf = malloc(cap);
	size_t n;
	while (buf && (n = fread(buf + len, 1, cap - len - 1, f)) > 0) {
		len += n;
		if (cap - len < 2) {
			char *grown = realloc(buf, cap * 2);
			if (!grown) {
				free(buf);
				buf = NULL;
				break;
			}
			buf = grown;
			cap *= 2;
		}
	}
	fclose(f);
	if (buf)
		buf[len] = '\0';
	return buf;
}

static int save_record(const shot_record *r)
{
	char text[sizeof(shot_record) + 512], path[sizeof r->dir + 16];
	int n = snprintf(text, sizeof text,
	                 "ini=%s\nworkdir=%s\nframes=%s\npovray=%s\n"
	                 "epoch=%lld\nthreads=%d\n",
	                 r->ini, r->workdir, r->frames, r->povray, r->epoch,
	                 r->threads);
	for (int i = 0; i < r->env_count && n > 0 && (size_t)n < sizeof text;
	     i++)
		n += snprintf(text + n, sizeof text - (size_t)n, "env=%s\n",
		              r->env[i]);
	if (r->partition[0] && n > 0 && (size_t)n < sizeof text)
		n += snprintf(text + n, sizeof text - (size_t)n,
		              "partition=%s\n", r->partition);
	for (int i = 0; i < r->sbatch_count && n > 0 && (size_t)n < sizeof text;
	     i++)
		n += snprintf(text + n, sizeof text - (size_t)n, "sbatch=%s\n",
		              r->sbatch[i]);
	snprintf(path, sizeof path, "%s/shot", r->dir);
	return write_whole(path, text, 0644);
}

static int load_record(const char *dir, shot_record *r)
{
	memset(r, 0, sizeof *r);
	snprintf(r->dir, sizeof r->dir, "%s", dir);
	char path[sizeof r->dir + 16];
	snprintf(path, sizeof path, "%s/shot", dir);
	char *text = read_all(path);
	if (!text)
		return -1;
	for (char *save = NULL, *line = strtok_r(text, "\n", &save); line;
	     line = strtok_r(NULL, "\n", &save)) {
		char *eq = strchr(line, '=');
		if (!eq)
			continue;
		*eq = '\0';
		const char *v = eq + 1;
		if (!strcmp(line, "ini"))
			snprintf(r->ini, sizeof r->ini, "%s", v);
		else if (!strcmp(line, "workdir"))
			snprintf(r->workdir, sizeof r->workdir, "%s", v);
		else if (!strcmp(line, "frames"))
			snprintf(r->frames, sizeof r->frames, "%s", v);
		else if (!strcmp(line, "povray"))
			snprintf(r->povray, sizeof r->povray, "%s", v);
		else if (!strcmp(line, "epoch"))
			r->epoch = strtoll(v, NULL, 10);
		else if (!strcmp(line, "threads"))
			r->threads = (int)strtol(v, NULL, 10);
		else if (!strcmp(line, "env") && r->env_count < FARM_ENV_MAX)
			snprintf(r->env[r->env_count++], sizeof r->env[0], "%s",
			         v);
		else if (!strcmp(line, "partition"))
			snprintf(r->partition, sizeof r->partition, "%s", v);
		else if (!strcmp(line, "sbatch") &&
		         r->sbatch_count < FARM_SBATCH_MAX)
			snprintf(r->sbatch[r->sbatch_count++],
			         sizeof r->sbatch[0], "%s", v);
	}
	free(text);
	return r->ini[0] && r->workdir[0] ? 0 : -1;
}

static int all_digits(const char *t)
{
	return t[0] && strspn(t, "0123456789") == strlen(t);
}

/* The submissions of a shot, oldest first (none without a jobs file);
 * -1 when the file is damaged. */
static int load_submissions(const char *dir, submissions *out)
{
	out->at = NULL;
	out->count = 0;
	char path[PATH_MAX + 64];
	snprintf(path, sizeof path, "%s/jobs", dir);
	FILE *f = fopen(path, "r");
	if (!f)
		return 0;
	size_t room = 0;
	int bad = 0;
	char line[256];
	while (!bad && fgets(line, sizeof line, f)) {
		submission s;
		char extra;
		if (sscanf(line, "%d %31s %31s %ld %ld %c", &s.number, s.job,
		           s.bake, &s.tasks, &s.chunk, &extra) != 5 ||
		    s.number < 1 || s.tasks < 1 || s.chunk < 1 ||
		    !all_digits(s.job) || !all_digits(s.bake) ||
		    (out->count &&
		     s.number <= out->at[out->count - 1].number)) {
			bad = 1;
			break;
		}
		if (out->count == room) {
			room = room ? 2 * room : 16;
			submission *grown =
			    realloc(out->at, room * sizeof *grown);
			if (!grown) {
				bad = 2;
				break;
			}
			out->at = grown;
		}
		out->at[out->count++] = s;
	}
	fclose(f);
	if (bad) {
		free(out->at);
		out->at = NULL;
		out->count = 0;
		return bad == 2 ? -2 : -1;
	}
	return 0;
}

static int add_submission(const char *dir, const submission *s)
{
	char path[PATH_MAX + 64];
	snprintf(path, sizeof path, "%s/jobs", dir);
	char *old = read_all(path);
	size_t len = old ? strlen(old) : 0;
	char *text = malloc(len + 128);
	if (!text) {
		free(old);
		return -1;
	}
	snprintf(text, len + 128, "%s%d %s %s %ld %ld\n", old ? old : "",
	         s->number, s->job, s->bake, s->tasks, s->chunk);
	free(old);
	int rc = write_whole(path, text, 0644);
	free(text);
	return rc;
}

/* The shot a JOB argument names: a job id of a submission, an INI's
 * record, or (NULL) the shot submitted last from here. */
static int find_shot(const char *job, char *dir, size_t size)
{
	char cwd[PATH_MAX];
	if (!getcwd(cwd, sizeof cwd))
		return -1;
	if (job && strchr(job, '.')) { /* an INI */
		const char *slash = strrchr(job, '/');
		char name[256];
		snprintf(name, sizeof name, "%s", slash ? slash + 1 : job);
		char *dot = strrchr(name, '.');
		if (dot)
			*dot = '\0';
		format_text(dir, size, "%s/" FARM_DIR "/%s", cwd, name);
		char record[PATH_MAX + 64];
		snprintf(record, sizeof record, "%s/shot", dir);
		struct stat st;
		return stat(record, &st) == 0 ? 0 : -1;
	}
	DIR *d = opendir(FARM_DIR);
	if (!d)
		return -1;
	struct dirent *e;
	time_t newest = 0;
	int found = 0;
	while ((e = readdir(d)) != NULL) {
		if (e->d_name[0] == '.')
			continue;
		char path[PATH_MAX];
		format_text(path, sizeof path, "%s/" FARM_DIR "/%s", cwd,
		            e->d_name);
		submissions subs;
		load_submissions(path, &subs);
		int match = 0;
		for (size_t i = 0; i < subs.count && job; i++)
			match |= !strcmp(subs.at[i].job, job) ||
			         !strcmp(subs.at[i].bake, job);
		free(subs.at);
		char jobs[PATH_MAX + 8];
		snprintf(jobs, sizeof jobs, "%s/jobs", path);
		struct stat st;
		if (stat(jobs, &st) != 0)
			continue;
		if (job ? match : (!found || st.st_mtime >= newest)) {
			snprintf(dir, size, "%s", path);
			newest = st.st_mtime;
			found = 1;
			if (job)
				break;
		}
	}
	closedir(d);
	return found ? 0 : -1;
}

/* --- frames and their states --------------------------------------------- */

enum { FRAME_LEFT, FRAME_DONE, FRAME_RUNNING, FRAME_QUEUED, FRAME_FAILED };

typedef struct frame_state {
	long frame;
	int state;
	const submission *by; /* the last submission of the frame, or NULL */
	long task;
	char word[24];
	struct timespec listed; /* when that submission listed it */
} frame_state;

static void frame_path(const farm_shot *shot, long frame, char *out,
                       size_t size)
{
	char name[512];
	farm_frame_name(shot, frame, name, sizeof name);
	format_text(out, size, "%s%s", shot->out_dir, name);
}

static int later(struct timespec a, struct timespec b)
{
	return a.tv_sec > b.tv_sec ||
	       (a.tv_sec == b.tv_sec && a.tv_nsec > b.tv_nsec);
}

static int frame_index(const frame_state *out, size_t count, long frame)
{
	size_t lo = 0, hi = count; /* the frames are sorted */
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (out[mid].frame < frame)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < count && out[lo].frame == frame ? (int)lo : -1;
}

/* Each frame's state; the working folder is the shot's.  A frame is done
 * when its file is whole and newer than the list of the last submission
 * that asked for it (an older file is the render of another version of the
 * shot); one not done that is queued or running in any submission is
 * live, whatever a later one says.  -1, said, when Slurm or the record
 * cannot be read; -2 when out of memory. */
static int frame_states(const shot_record *r, const farm_shot *shot,
                        const long *frames, size_t count, frame_state *out,
                        const submissions *subs)
{
	static const int from_task[] = {FRAME_LEFT, FRAME_QUEUED, FRAME_RUNNING,
	                                FRAME_FAILED, FRAME_FAILED};
	for (size_t i = 0; i < count; i++) {
		memset(&out[i], 0, sizeof out[i]);
		out[i].frame = frames[i];
		out[i].state = FRAME_LEFT;
	}
	for (size_t s = 0; s < subs->count; s++) {
		const submission *sub = &subs->at[s];
		char path[PATH_MAX + 64];
		snprintf(path, sizeof path, "%s/%d.frames", r->dir,
		         sub->number);
		FILE *f = fopen(path, "r");
		struct stat st;
		if (!f || fstat(fileno(f), &st)) {
			if (f)
				fclose(f);
			continue;
		}
		farm_task *tasks = calloc((size_t)sub->tasks, sizeof *tasks);
		char why[512];
		if (!tasks) {
			fclose(f);
			return -2;
		}
		if (farm_slurm_tasks(sub->job, tasks, (size_t)sub->tasks, why,
		                     sizeof why)) {
			fprintf(stderr, "drape farm: %s\n", why);
			free(tasks);
			fclose(f);
			return -1;
		}
		long frame, line = 0;
		char name[512];
		int bad = 0;
		while (fscanf(f, "%ld %511s", &frame, name) == 2) {
			long task = line++ / sub->chunk;
			if (task >= sub->tasks) {
				bad = 1;
				break;
			}
			int i = frame_index(out, count, frame);
			if (i < 0)
				continue;
			int state = from_task[tasks[task].state];
			int live = out[i].state == FRAME_RUNNING ||
			           out[i].state == FRAME_QUEUED;
			if (live && state != FRAME_RUNNING &&
			    state != FRAME_QUEUED)
				continue;
			out[i].by = sub;
			out[i].task = task;
			out[i].listed = st.st_mtim;
			snprintf(out[i].word, sizeof out[i].word, "%s",
			         tasks[task].name);
			out[i].state = state;
		}
		free(tasks);
		fclose(f);
		if (bad) {
			fprintf(stderr,
			        "drape farm: %s: damaged: more frames than its "
			        "submission's %ld tasks of %ld\n",
			        path, sub->tasks, sub->chunk);
			return -1;
		}
	}
	for (size_t i = 0; i < count; i++) {
		char path[PATH_MAX + 512];
		struct stat st;
		frame_path(shot, out[i].frame, path, sizeof path);
		if (farm_frame_complete(path) && stat(path, &st) == 0 &&
		    (!out[i].by || later(st.st_mtim, out[i].listed)))
			out[i].state = FRAME_DONE;
	}
	return 0;
}

/* --- submitting ------------------------------------------------------------
 */

typedef struct submit_options {
	int dry_run;
	const char *partition;
	long chunk;
	int extra_count;
	char **extra;
} submit_options;

/* Submits the frames as the shot's next submission, and then records the
 * shot (r) and the submission; nothing is recorded when Slurm refuses. */
static int submit_frames(shot_record *r, const farm_shot *shot,
                         const long *frames, size_t count,
                         const submit_options *o)
{
	submissions subs;
	int loaded = load_submissions(r->dir, &subs);
	if (loaded == -2)
		return out_of_memory();
	if (loaded) {
		fprintf(stderr, "drape farm: %s/jobs: damaged\n", r->dir);
		return CLI_EXIT_INPUT;
	}
	submission s;
	memset(&s, 0, sizeof s);
	s.number = subs.count ? subs.at[subs.count - 1].number + 1 : 1;
	free(subs.at);
	s.chunk = o->chunk;
	s.tasks = ((long)count + o->chunk - 1) / o->chunk;

	char path[PATH_MAX + 64], script[PATH_MAX + 64], logdir[PATH_MAX + 64];
	snprintf(logdir, sizeof logdir, "%s/log", r->dir);
	mkdir(logdir, 0777);
	size_t cap = count * 300 + 1;
	char *list = malloc(cap);
	if (!list)
		return out_of_memory();
	size_t len = 0;
	for (size_t i = 0; i < count; i++) {
		char name[256];
		farm_frame_name(shot, frames[i], name, sizeof name);
		len += (size_t)snprintf(list + len, cap - len, "%ld %s\n",
		                        frames[i], name);
	}
	snprintf(path, sizeof path, "%s/%d.frames", r->dir, s.number);
	int bad = write_whole(path, list, 0644);
	free(list);

	const char *env[FARM_ENV_MAX];
	for (int i = 0; i < r->env_count; i++)
		env[i] = r->env[i];
	farm_script fs = {s.number,   r->ini,        r->workdir,     r->povray,
	                  path,       shot->out_dir, shot->out_base, r->epoch,
	                  r->threads, s.chunk,       r->env_count,   env};
	snprintf(script, sizeof script, "%s/%d.sh", r->dir, s.number);
	char *text = NULL;
	size_t text_len = 0;
	FILE *mem = open_memstream(&text, &text_len);
	if (!mem || farm_script_write(mem, &fs) || fclose(mem))
		bad = 1;
	if (!bad)
		bad = write_whole(script, text, 0755);
	free(text);
	if (bad) {
		fprintf(stderr, "drape farm: cannot write %s: %s\n", r->dir,
		        strerror(errno));
		return CLI_EXIT_INPUT;
	}

	const char *slash = strrchr(r->dir, '/');
	char name[300], log[PATH_MAX + 64], why[1024];
	format_text(name, sizeof name, "drape-%s", slash ? slash + 1 : r->dir);
	format_text(log, sizeof log, "%s/%%j.bake.out", logdir);
	/* the user's sbatch options: this call's, else the shot's */
	char *recorded[FARM_SBATCH_MAX];
	for (int i = 0; i < r->sbatch_count; i++)
		recorded[i] = r->sbatch[i];
	int extra_count = o->extra ? o->extra_count : r->sbatch_count;
	char *const *extra = o->extra ? o->extra : recorded;
	const char *partition = o->partition
	                            ? o->partition
	                            : (r->partition[0] ? r->partition : NULL);
	farm_job_request bake = {name, r->workdir,  script,     "bake",
	                         log,  partition,   r->threads, 0,
	                         NULL, extra_count, extra};
	if (farm_slurm_submit(&bake, s.bake, sizeof s.bake, why, sizeof why))
		return input_error(why);
	format_text(log, sizeof log, "%s/%%A_%%a.out", logdir);
	farm_job_request array = bake;
	array.argument = "frames";
	array.log = log;
	array.tasks = s.tasks;
	array.after = s.bake;
	if (farm_slurm_submit(&array, s.job, sizeof s.job, why, sizeof why)) {
		const char *cancel[] = {"scancel", s.bake, NULL};
		char *out = NULL;
		cli_run_capture(cancel, &out);
		free(out);
		fprintf(stderr,
		        "drape farm: %s (the bake job %s is cancelled)\n", why,
		        s.bake);
		return CLI_EXIT_INPUT;
	}
	if (save_record(r) || add_submission(r->dir, &s)) {
		fprintf(stderr,
		        "drape farm: cannot record the jobs in %s/jobs: "
		        "%s (frames job %s, bake job %s)\n",
		        r->dir, strerror(errno), s.job, s.bake);
		return CLI_EXIT_INTERNAL;
	}
	char first[512], last[512];
	frame_path(shot, frames[0], first, sizeof first);
	frame_path(shot, frames[count - 1], last, sizeof last);
	printf("drape farm: %s: %zu frame%s in %ld task%s of %ld; bake job "
	       "%s, frames job %s after it\n"
	       "  frames: %s%s%s\n"
	       "  render date: SOURCE_DATE_EPOCH=%lld\n"
	       "  follow:  drape farm status %s\n",
	       r->ini, count, count == 1 ? "" : "s", s.tasks,
	       s.tasks == 1 ? "" : "s", s.chunk, s.bake, s.job, first,
	       count > 1 ? " ... " : "", count > 1 ? last : "", r->epoch,
	       s.job);
	return CLI_EXIT_OK;
}

/* povray-drape as a path every node can run. */
static int absolute_povray(char *out, size_t size)
{
	char found[PATH_MAX];
	cli_find_povray(found, sizeof found);
	if (strchr(found, '/')) {
		if (!realpath(found, out) || access(out, X_OK))
			return -1;
		return 0;
	}
	const char *path = getenv("PATH");
	for (const char *p = path ? path : ""; *p;) {
		size_t n = strcspn(p, ":");
		char cand[PATH_MAX + 64];
		snprintf(cand, sizeof cand, "%.*s/%s", (int)n, p, found);
		if (n && access(cand, X_OK) == 0 && realpath(cand, out))
			return (void)size, 0;
		p += n + (p[n] == ':');
	}
	return -1;
}

static int parse_common(int argc, char **argv, int *i, submit_options *o,
                        long *threads, const char **frames, int submit)
{
	for (; *i < argc; (*i)++) {
		const char *a = argv[*i];
		const char *v = *i + 1 < argc ? argv[*i + 1] : NULL;
		if (submit && !strcmp(a, "--dry-run")) {
			o->dry_run = 1;
			continue;
		}
		if (!strcmp(a, "--")) {
			o->extra = argv + *i + 1;
			o->extra_count = argc - *i - 1;
			*i = argc;
			return 0;
		}
		int takes = !strcmp(a, "--partition") ||
		            (submit &&
		             (!strcmp(a, "--frames") || !strcmp(a, "--chunk") ||
		              !strcmp(a, "--threads")));
		if (!takes)
			return a[0] == '-'
			           ? farm_usage("unknown option %s", a)
			           : farm_usage("unexpected argument %s", a);
		if (!v)
			return farm_usage("%s needs a value", a);
		(*i)++;
		if (!strcmp(a, "--partition"))
			o->partition = v;
		else if (!strcmp(a, "--frames"))
			*frames = v;
		else if (!strcmp(a, "--chunk")) {
			if (cli_parse_long(v, 1, 100000, &o->chunk))
				return farm_usage(
				    "--chunk: '%s' is not a "
				    "number of frames (1 or more)",
				    v);
		} else if (cli_parse_long(v, 1, 1024, threads))
			return farm_usage("--threads: '%s' is not 1 to 1024",
			                  v);
	}
	return 0;
}

/* One submit or resume of a shot at a time: the lock is the shot's own,
 * held until this process ends.  -1 when it cannot be taken. */
static int lock_shot(const char *dir)
{
	char path[PATH_MAX + 64];
	snprintf(path, sizeof path, "%s/lock", dir);
	int fd = open(path, O_CREAT | O_RDWR | O_CLOEXEC, 0644);
	if (fd < 0)
		return -1;
	if (flock(fd, LOCK_EX)) {
		close(fd);
		return -1;
	}
	return fd;
}

/* POV-Ray reads each of its arguments as a command line of its own, so a
 * path it is given must hold none of the characters that split one. */
static int plain_for_povray(const char *what, const char *text)
{
	size_t bad = strcspn(text, " \t\n;#[]=\"'*?\\");
	if (text[bad] == '\0')
		return 0;
	fprintf(stderr,
	        "drape farm: %s '%s' holds '%c', which POV-Ray's command line "
	        "splits at; name it without one\n",
	        what, text,
	        text[bad] == '\t' || text[bad] == '\n' ? ' ' : text[bad]);
	return CLI_EXIT_INPUT;
}

/* A job of an earlier submission still in the queue: its id, else NULL
 * (and *failed when the queue cannot be read).  The queue alone tells:
 * a cluster without accounting can still submit a shot again. */
static const char *live_job(const submissions *subs, char *why, size_t size,
                            int *failed)
{
	*failed = 0;
	for (size_t i = 0; i < subs->count; i++) {
		const submission *sub = &subs->at[i];
		const char *ids[2] = {sub->bake, sub->job};
		for (int k = 0; k < 2; k++) {
			int queued = 0;
			if (farm_slurm_queued(ids[k], &queued, why, size)) {
				*failed = 1;
				return NULL;
			}
			if (queued)
				return ids[k];
		}
	}
	return NULL;
}

static int cmd_submit(int argc, char **argv)
{
	if (argc < 3 || argv[2][0] == '-')
		return farm_usage("submit needs the shot's INI%s", "");
	const char *ini = argv[2];
	submit_options o = {0, NULL, 1, 0, NULL};
	long threads = 1;
	const char *list = NULL;
	int i = 3;
	int rc = parse_common(argc, argv, &i, &o, &threads, &list, 1);
	if (rc)
		return rc;
	farm_shot shot;
	char why[4096 + 512];
	if (farm_shot_read(ini, &shot, why, sizeof why))
		return input_error(why);
	if (list && strlen(list) >= sizeof(((shot_record *)0)->frames))
		return farm_usage("--frames: the list is too long (%.40s...); "
		                  "give ranges",
		                  list);
	if (o.extra_count > FARM_SBATCH_MAX)
		return farm_usage("more than 32 options for sbatch%s", "");
	for (int k = 0; k < o.extra_count; k++)
		if (strlen(o.extra[k]) >= sizeof(((shot_record *)0)->sbatch[0]))
			return farm_usage("an option for sbatch is too long: "
			                  "%.40s...",
			                  o.extra[k]);
	if ((rc = plain_for_povray("the INI file", shot.ini_file)) ||
	    (rc = plain_for_povray("the frames' folder (Output_File_Name)",
	                           shot.out_dir)) ||
	    (rc = plain_for_povray("the frames' name (Output_File_Name)",
	                           shot.out_base)))
		return rc;
	const char *epoch = getenv("SOURCE_DATE_EPOCH");
	if (epoch && *epoch && !all_digits(epoch))
		return input_error("SOURCE_DATE_EPOCH is not a number of "
		                   "seconds since 1970");
	long *frames = NULL;
	size_t count = 0;
	rc = farm_frames_parse(&shot, list, &frames, &count, why, sizeof why);
	if (rc == -2)
		return out_of_memory();
	if (rc)
		return input_error(why);
	struct stat st;
	if (stat(shot.scene, &st) != 0) {
		format_text(why, sizeof why,
		            "%s: the scene %s is not there (from %s's "
		            "Input_File_Name; submit from the folder the shot "
		            "renders in)",
		            shot.ini_file, shot.scene, shot.ini_file);
		free(frames);
		return input_error(why);
	}
	shot_record r;
	memset(&r, 0, sizeof r);
	if (absolute_povray(r.povray, sizeof r.povray)) {
		free(frames);
		return input_error("povray-drape is not found (set "
		                   "DRAPE_POVRAY, or put it on the PATH)");
	}
	if (o.dry_run) {
		long tasks = ((long)count + o.chunk - 1) / o.chunk;
		printf(
		    "drape farm: %s: %zu frame%s in %ld task%s of %ld (a dry "
		    "run: nothing is submitted)\n",
		    ini, count, count == 1 ? "" : "s", tasks,
		    tasks == 1 ? "" : "s", o.chunk);
		for (size_t k = 0; k < count; k++) {
			char path[PATH_MAX + 512];
			frame_path(&shot, frames[k], path, sizeof path);
			printf("  frame %ld: %s\n", frames[k], path);
		}
		printf("  renderer: %s\n", r.povray);
		free(frames);
		return CLI_EXIT_OK;
	}
	if (farm_slurm_reachable(why, sizeof why)) {
		free(frames);
		return input_error(why);
	}
	if (!getcwd(r.workdir, sizeof r.workdir)) {
		free(frames);
		return input_error("cannot tell the working folder");
	}
	snprintf(r.ini, sizeof r.ini, "%s", ini);
	snprintf(r.frames, sizeof r.frames, "%s", list ? list : "");
	r.threads = (int)threads;
	r.epoch =
	    epoch && *epoch ? strtoll(epoch, NULL, 10) : (long long)time(NULL);
	snprintf(r.partition, sizeof r.partition, "%s",
	         o.partition ? o.partition : "");
	r.sbatch_count = o.extra_count;
	for (int k = 0; k < o.extra_count; k++)
		snprintf(r.sbatch[k], sizeof r.sbatch[0], "%s", o.extra[k]);
	for (int k = 0; forwarded_env[k]; k++) {
		const char *v = getenv(forwarded_env[k]);
		if (v && r.env_count < FARM_ENV_MAX)
			snprintf(r.env[r.env_count++], sizeof r.env[0], "%s=%s",
			         forwarded_env[k], v);
	}
	const char *slash = strrchr(shot.ini_file, '/');
	char name[256];
	format_text(name, sizeof name, "%s", slash ? slash + 1 : shot.ini_file);
	char *dot = strrchr(name, '.');
	if (dot && dot != name)
		*dot = '\0';
	mkdir(FARM_DIR, 0777);
	format_text(r.dir, sizeof r.dir, "%s/" FARM_DIR "/%s", r.workdir, name);
	mkdir(r.dir, 0777);
	if (lock_shot(r.dir) < 0) {
		fprintf(stderr, "drape farm: cannot write in %s: %s\n", r.dir,
		        strerror(errno));
		free(frames);
		return CLI_EXIT_INPUT;
	}
	shot_record *old = malloc(sizeof *old);
	if (!old) {
		free(frames);
		return out_of_memory();
	}
	if (load_record(r.dir, old) == 0) {
		if (strcmp(old->ini, r.ini)) {
			format_text(
			    why, sizeof why,
			    "%s holds the shot %s; submit %s from another "
			    "folder, or rename it",
			    r.dir, old->ini, r.ini);
			free(old);
			free(frames);
			return input_error(why);
		}
		/* the shot's render date stays its first submit's */
		if (!(epoch && *epoch))
			r.epoch = old->epoch;
	}
	free(old);
	submissions subs;
	int loaded = load_submissions(r.dir, &subs);
	if (loaded) {
		if (loaded == -2)
			fprintf(stderr, "drape farm: out of memory\n");
		else
			fprintf(stderr, "drape farm: %s/jobs: damaged\n",
			        r.dir);
		free(frames);
		return loaded == -2 ? CLI_EXIT_INTERNAL : CLI_EXIT_INPUT;
	}
	int failed = 0;
	const char *live = live_job(&subs, why, sizeof why, &failed);
	if (live || failed) {
		if (live)
			format_text(
			    why, sizeof why,
			    "the shot's job %s is still queued or running: "
			    "wait for it, or cancel it (scancel %s), "
			    "before submitting the shot again",
			    live, live);
		free(subs.at);
		free(frames);
		return input_error(why);
	}
	free(subs.at);
	rc = submit_frames(&r, &shot, frames, count, &o);
	free(frames);
	return rc;
}

/* The record, the shot and its frames' states, for status and resume. */
typedef struct shot_view {
	shot_record r;
	farm_shot shot;
	submissions subs;
	long *frames;
	size_t count;
	frame_state *states;
	int tally[5];
} shot_view;

static int open_view(const char *job, shot_view *v)
{
	memset(v, 0, sizeof *v);
	char dir[PATH_MAX + 32], why[4096 + 512];
	if (find_shot(job, dir, sizeof dir)) {
		if (job && strchr(job, '.'))
			snprintf(why, sizeof why,
			         "no shot of %s was submitted from here (%s/)",
			         job, FARM_DIR);
		else if (job)
			snprintf(
			    why, sizeof why,
			    "no shot submitted from here (%s/) has the job "
			    "%s",
			    FARM_DIR, job);
		else
			snprintf(why, sizeof why,
			         "no shot was submitted from here (no %s/)",
			         FARM_DIR);
		return input_error(why);
	}
	if (load_record(dir, &v->r)) {
		snprintf(why, sizeof why, "%s/shot: unreadable or damaged",
		         dir);
		return input_error(why);
	}
	if (chdir(v->r.workdir)) {
		snprintf(why, sizeof why, "%s: %s", v->r.workdir,
		         strerror(errno));
		return input_error(why);
	}
	if (farm_shot_read(v->r.ini, &v->shot, why, sizeof why))
		return input_error(why);
	int rc =
	    farm_frames_parse(&v->shot, v->r.frames[0] ? v->r.frames : NULL,
	                      &v->frames, &v->count, why, sizeof why);
	if (rc == -2)
		return out_of_memory();
	if (rc)
		return input_error(why);
	if (farm_slurm_reachable(why, sizeof why))
		return input_error(why);
	rc = load_submissions(dir, &v->subs);
	if (rc == -2)
		return out_of_memory();
	if (rc) {
		snprintf(why, sizeof why, "%s/jobs: damaged", dir);
		return input_error(why);
	}
	v->states = calloc(v->count, sizeof *v->states);
	if (!v->states)
		return out_of_memory();
	rc = frame_states(&v->r, &v->shot, v->frames, v->count, v->states,
	                  &v->subs);
	if (rc == -2)
		return out_of_memory();
	if (rc)
		return CLI_EXIT_INPUT;
	for (size_t i = 0; i < v->count; i++)
		v->tally[v->states[i].state]++;
	return 0;
}

static void close_view(shot_view *v)
{
	free(v->frames);
	free(v->states);
	free(v->subs.at);
}

static int cmd_status(int argc, char **argv)
{
	if (argc > 3)
		return farm_usage("unexpected argument %s", argv[3]);
	shot_view v;
	int rc = open_view(argc == 3 ? argv[2] : NULL, &v);
	if (rc) {
		close_view(&v);
		return rc;
	}
	printf("drape farm: %s: %zu frames: %d done, %d running, %d queued, "
	       "%d failed, %d left\n",
	       v.r.ini, v.count, v.tally[FRAME_DONE], v.tally[FRAME_RUNNING],
	       v.tally[FRAME_QUEUED], v.tally[FRAME_FAILED],
	       v.tally[FRAME_LEFT]);
	for (size_t s = 0; s < v.subs.count; s++) {
		farm_task bake;
		char why[512];
		if (farm_slurm_job(v.subs.at[s].bake, &bake, why, sizeof why))
			bake.name[0] = '\0';
		printf("  submission %d: bake job %s (%s), frames job %s (%ld "
		       "task%s of %ld)\n",
		       v.subs.at[s].number, v.subs.at[s].bake,
		       bake.name[0] ? bake.name : "no record", v.subs.at[s].job,
		       v.subs.at[s].tasks, v.subs.at[s].tasks == 1 ? "" : "s",
		       v.subs.at[s].chunk);
		if (bake.state == FARM_TASK_FAILED)
			printf("  the bake failed, and its frames with it: see "
			       "%s/log/%s.bake.out\n",
			       v.r.dir, v.subs.at[s].bake);
	}
	for (size_t i = 0; i < v.count; i++) {
		const frame_state *f = &v.states[i];
		if (f->state != FRAME_FAILED)
			continue;
		printf("  failed: frame %ld (task %s_%ld: %s; log %s/log/"
		       "%s_%ld.out)\n",
		       f->frame, f->by->job, f->task,
		       strcmp(f->word, "COMPLETED") ? f->word
		                                    : "ended without its frame",
		       v.r.dir, f->by->job, f->task);
	}
	printf("  render date: SOURCE_DATE_EPOCH=%lld\n", v.r.epoch);
	if (v.tally[FRAME_FAILED] + v.tally[FRAME_LEFT] &&
	    !v.tally[FRAME_RUNNING] && !v.tally[FRAME_QUEUED])
		printf("  again:  drape farm resume %s\n",
		       v.subs.count ? v.subs.at[v.subs.count - 1].job
		                    : v.r.ini);
	close_view(&v);
	return CLI_EXIT_OK;
}

static int cmd_resume(int argc, char **argv)
{
	const char *job = argc > 2 && argv[2][0] != '-' ? argv[2] : NULL;
	submit_options o = {0, NULL, 1, 0, NULL};
	long threads = 1;
	const char *list = NULL;
	int i = job ? 3 : 2;
	int rc = parse_common(argc, argv, &i, &o, &threads, &list, 0);
	if (rc)
		return rc;
	char dir[PATH_MAX + 32];
	if (find_shot(job, dir, sizeof dir) == 0 && lock_shot(dir) < 0) {
		fprintf(stderr, "drape farm: cannot write in %s: %s\n", dir,
		        strerror(errno));
		return CLI_EXIT_INPUT;
	}
	shot_view v;
	rc = open_view(job, &v);
	if (rc) {
		close_view(&v);
		return rc;
	}
	long *missing = malloc((v.count + 1) * sizeof *missing);
	size_t n = 0;
	for (size_t k = 0; missing && k < v.count; k++)
		if (v.states[k].state == FRAME_LEFT ||
		    v.states[k].state == FRAME_FAILED)
			missing[n++] = v.states[k].frame;
	if (!missing) {
		close_view(&v);
		return out_of_memory();
	}
	if (n == 0) {
		printf("drape farm: %s: nothing to resume: %d frames done, %d "
		       "running or queued\n",
		       v.r.ini, v.tally[FRAME_DONE],
		       v.tally[FRAME_RUNNING] + v.tally[FRAME_QUEUED]);
		free(missing);
		close_view(&v);
		return CLI_EXIT_OK;
	}
	if (v.subs.count)
		o.chunk = v.subs.at[v.subs.count - 1].chunk;
	rc = submit_frames(&v.r, &v.shot, missing, n, &o);
	free(missing);
	close_view(&v);
	return rc;
}

int cli_farm(int argc, char **argv)
{
	if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
		print_usage(argc < 2 ? stderr : stdout);
		return argc < 2 ? CLI_EXIT_USAGE : CLI_EXIT_OK;
	}
	for (int i = 2; i < argc && strcmp(argv[i], "--"); i++)
		if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
			print_usage(stdout);
			return CLI_EXIT_OK;
		}
	if (!strcmp(argv[1], "submit"))
		return cmd_submit(argc, argv);
	if (!strcmp(argv[1], "status"))
		return cmd_status(argc, argv);
	if (!strcmp(argv[1], "resume"))
		return cmd_resume(argc, argv);
	return farm_usage("unknown farm command %s (submit, status, resume)",
	                  argv[1]);
}
