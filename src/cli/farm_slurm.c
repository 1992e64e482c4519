/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Slurm, through its own commands: `scontrol ping` (is the controller up),
 * `sbatch --parsable` (submit; an array with --array, after another job
 * with --dependency=afterok), `squeue -r` (tasks queued or running) and the
 * accounting for the ended ones: `sacct` where slurmdbd keeps it, else the
 * job completion log (JobCompType=jobcomp/filetxt, JobCompLoc), which is
 * what a cluster without a database keeps.
 */
#define _POSIX_C_SOURCE 200809L
#include "farm_scheduler.h"

#include "cli.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void first_line(const char *text, char *out, size_t size)
{
	size_t n = strcspn(text, "\n");
	if (n >= size)
		n = size - 1;
	memcpy(out, text, n);
	out[n] = '\0';
}

int farm_slurm_reachable(char *why, size_t size)
{
	const char *argv[] = {"scontrol", "ping", NULL};
	char *out = NULL;
	int rc = cli_run_capture(argv, &out);
	if (rc == 127)
		snprintf(why, size,
		         "no Slurm here: scontrol is not on the PATH "
		         "(install slurm-client, or run on a node of "
		         "the cluster)");
	else if (rc != 0) {
		char line[256];
		first_line(out ? out : "", line, sizeof line);
		snprintf(why, size, "Slurm's controller does not answer (%s)",
		         line);
	}
	free(out);
	return rc == 0 ? 0 : -1;
}

int farm_slurm_submit(const farm_job_request *req, char *id, size_t id_size,
                      char *why, size_t size)
{
	char name[300], chdir[4200], output[4200], array[64], after[96],
	    part[300], cpus[48];
	snprintf(name, sizeof name, "--job-name=%s", req->name);
	snprintf(chdir, sizeof chdir, "--chdir=%s", req->workdir);
	snprintf(output, sizeof output, "--output=%s", req->log);
	snprintf(array, sizeof array, "--array=0-%ld", req->tasks - 1);
	snprintf(after, sizeof after, "--dependency=afterok:%s",
	         req->after ? req->after : "");
	snprintf(part, sizeof part, "--partition=%s",
	         req->partition ? req->partition : "");
	snprintf(cpus, sizeof cpus, "--cpus-per-task=%d", req->cpus);
	const char **argv = calloc((size_t)req->extra_count + 17, sizeof *argv);
	if (!argv) {
		snprintf(why, size, "out of memory");
		return -1;
	}
	int n = 0;
	argv[n++] = "sbatch";
	argv[n++] = "--parsable";
	argv[n++] = "--requeue";
	argv[n++] = name;
	argv[n++] = chdir;
	argv[n++] = output;
	argv[n++] = cpus;
	if (req->tasks > 0)
		argv[n++] = array;
	if (req->after) {
		/* a bake job that failed cancels the frames, rather than
		 * leaving them queued for a dependency that never comes */
		argv[n++] = after;
		argv[n++] = "--kill-on-invalid-dep=yes";
	}
	if (req->partition)
		argv[n++] = part;
	for (int i = 0; i < req->extra_count; i++)
		argv[n++] = req->extra[i];
	argv[n++] = req->script;
	argv[n++] = req->argument;
	argv[n] = NULL;
	char *out = NULL;
	int rc = cli_run_capture(argv, &out);
	free(argv);
	char line[512];
	first_line(out ? out : "", line, sizeof line);
	/* "123" or "123;cluster", possibly after warnings */
	const char *last = out ? out : "";
	for (const char *p = last; *p; p++)
		if (p[0] == '\n' && p[1])
			last = p + 1;
	size_t digits = strspn(last, "0123456789");
	if (rc != 0 || digits == 0 || digits >= id_size) {
		snprintf(why, size, "sbatch refused the job: %s",
		         line[0] ? line : "(it said nothing)");
		free(out);
		return -1;
	}
	memcpy(id, last, digits);
	id[digits] = '\0';
	free(out);
	return 0;
}

static farm_task_state state_of(const char *word)
{
	static const char *const queued[] = {
	    "PENDING",     "CONFIGURING", "REQUEUED",  "REQUEUE_HOLD",
	    "REQUEUE_FED", "RESIZING",    "SUSPENDED", NULL};
	for (int i = 0; queued[i]; i++)
		if (!strcmp(word, queued[i]))
			return FARM_TASK_QUEUED;
	if (!strcmp(word, "RUNNING") || !strcmp(word, "COMPLETING"))
		return FARM_TASK_RUNNING;
	if (!strcmp(word, "COMPLETED"))
		return FARM_TASK_ENDED;
	return FARM_TASK_FAILED;
}

/* live: the word is the queue's, and whatever it says, the task is not
 * over (RESV_DEL_HOLD, STOPPED, SPECIAL_EXIT ...) */
static void set_task(farm_task *tasks, size_t count, long task,
                     const char *word, size_t word_len, int live)
{
	if (task < 0 || (size_t)task >= count)
		return;
	farm_task *t = &tasks[task];
	if (word_len >= sizeof t->name)
		word_len = sizeof t->name - 1;
	memcpy(t->name, word, word_len);
	t->name[word_len] = '\0';
	t->state = state_of(t->name);
	if (live && t->state != FARM_TASK_RUNNING)
		t->state = FARM_TASK_QUEUED;
}

/* squeue's answer for job id; -1 when the queue cannot be read.  A job
 * the controller has forgotten is no error: it is over. */
static int read_queue(const char *const *argv, char **out, char *why,
                      size_t size)
{
	int rc = cli_run_capture(argv, out);
	if (rc == 0)
		return 0;
	if (rc > 0 && *out && strstr(*out, "Invalid job id")) {
		(*out)[0] = '\0';
		return 0;
	}
	char line[256];
	first_line(*out ? *out : "", line, sizeof line);
	snprintf(why, size, "squeue failed (%s)", line[0] ? line : "no output");
	free(*out);
	*out = NULL;
	return -1;
}

/* "KEY=VALUE" in a job completion record: the value's start and length. */
static const char *field(const char *line, const char *key, size_t *len)
{
	size_t kl = strlen(key);
	for (const char *p = line; (p = strstr(p, key)) != NULL; p += kl)
		if ((p == line || p[-1] == ' ') && p[kl] == '=') {
			const char *v = p + kl + 1;
			*len = strcspn(v, " \n");
			return v;
		}
	return NULL;
}

/* The job completion log's path, when the cluster keeps one as text. */
static int completion_log(char *path, size_t size)
{
	const char *argv[] = {"scontrol", "show", "config", NULL};
	char *out = NULL;
	int rc = cli_run_capture(argv, &out);
	int found = 0, text = 0;
	for (char *save = NULL,
	          *line = rc == 0 ? strtok_r(out, "\n", &save) : NULL;
	     line; line = strtok_r(NULL, "\n", &save)) {
		char key[64], value[4096];
		if (sscanf(line, "%63s = %4095s", key, value) != 2)
			continue;
		if (!strcmp(key, "JobCompType"))
			text = !strcmp(value, "jobcomp/filetxt");
		else if (!strcmp(key, "JobCompLoc")) {
			snprintf(path, size, "%s", value);
			found = 1;
		}
	}
	free(out);
	return found && text ? 0 : -1;
}

/* Array job id's tasks; or (count 0) job id itself, into tasks[0]. */
static int from_completion_log(const char *id, farm_task *tasks, size_t count,
                               char *why, size_t size)
{
	char path[4096];
	if (completion_log(path, sizeof path)) {
		snprintf(why, size,
		         "the cluster keeps no accounting drape farm "
		         "can read (neither sacct nor a jobcomp/filetxt "
		         "log)");
		return -1;
	}
	FILE *f = fopen(path, "r");
	if (!f)
		return 0; /* no job has ended yet */
	char line[8192];
	while (fgets(line, sizeof line, f)) {
		size_t len = 0, tl = 0, sl = 0;
		const char *job =
		    field(line, count ? "ArrayJobId" : "JobId", &len);
		const char *task = field(line, "ArrayTaskId", &tl);
		const char *state = field(line, "JobState", &sl);
		if (!job || !state || len != strlen(id) ||
		    strncmp(job, id, len))
			continue;
		if (count && task)
			set_task(tasks, count, strtol(task, NULL, 10), state,
			         sl, 0);
		else if (!count && !task)
			set_task(tasks, 1, 0, state, sl, 0);
	}
	fclose(f);
	return 0;
}

int farm_slurm_tasks(const char *id, farm_task *tasks, size_t count, char *why,
                     size_t size)
{
	memset(tasks, 0, count * sizeof *tasks);
	/* the ended tasks, from the accounting */
	const char *sacct[] = {"sacct", "-n", "-P",          "-X", "-j",
	                       id,      "-o", "JobID,State", NULL};
	char *out = NULL;
	int rc = cli_run_capture(sacct, &out);
	if (rc == 0) {
		for (char *save = NULL, *line = strtok_r(out, "\n", &save);
		     line; line = strtok_r(NULL, "\n", &save)) {
			/* "123_4|COMPLETED", "123_4|CANCELLED by 0" */
			char *us = strchr(line, '_'), *bar = strchr(line, '|');
			if (!us || !bar || us > bar || us[1] == '[')
				continue;
			set_task(tasks, count, strtol(us + 1, NULL, 10),
			         bar + 1, strcspn(bar + 1, " "), 0);
		}
	}
	free(out);
	if (rc != 0 && from_completion_log(id, tasks, count, why, size))
		return -1;
	/* the live ones, from the queue */
	const char *squeue[] = {"squeue", "-h", "-r",    "-j",
	                        id,       "-o", "%K|%T", NULL};
	if (read_queue(squeue, &out, why, size))
		return -1;
	for (char *save = NULL, *line = strtok_r(out, "\n", &save); line;
	     line = strtok_r(NULL, "\n", &save)) {
		char *bar = strchr(line, '|');
		if (bar)
			set_task(tasks, count, strtol(line, NULL, 10), bar + 1,
			         strcspn(bar + 1, " "), 1);
	}
	free(out);
	return 0;
}

int farm_slurm_queued(const char *id, int *queued, char *why, size_t size)
{
	const char *squeue[] = {"squeue", "-h", "-r", "-j",
	                        id,       "-o", "%T", NULL};
	char *out = NULL;
	*queued = 0;
	if (read_queue(squeue, &out, why, size))
		return -1;
	*queued = out[0] != '\0' && out[0] != '\n';
	free(out);
	return 0;
}

int farm_slurm_job(const char *id, farm_task *job, char *why, size_t size)
{
	memset(job, 0, sizeof *job);
	const char *squeue[] = {"squeue", "-h", "-j", id, "-o", "%T", NULL};
	char *out = NULL;
	if (read_queue(squeue, &out, why, size))
		return -1;
	if (out[0] && out[0] != '\n') {
		set_task(job, 1, 0, out, strcspn(out, " \n"), 1);
		free(out);
		return 0;
	}
	free(out);
	const char *sacct[] = {"sacct", "-n", "-P",          "-X", "-j",
	                       id,      "-o", "JobID,State", NULL};
	int rc = cli_run_capture(sacct, &out);
	if (rc == 0)
		for (char *save = NULL, *line = strtok_r(out, "\n", &save);
		     line; line = strtok_r(NULL, "\n", &save)) {
			char *bar = strchr(line, '|');
			if (bar && (size_t)(bar - line) == strlen(id) &&
			    !strncmp(line, id, strlen(id)))
				set_task(job, 1, 0, bar + 1,
				         strcspn(bar + 1, " "), 0);
		}
	free(out);
	return rc == 0 ? 0 : from_completion_log(id, job, 0, why, size);
}
