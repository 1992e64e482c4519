/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * What `drape farm` asks of a cluster's scheduler: is it there, run this
 * script (once, or as an array of tasks, after another job), and how did
 * a job, or each task of an array, fare, and is a job still in the queue.
 * farm_slurm.c answers for Slurm; another scheduler would answer the same
 * five calls.
 */
#ifndef DRAPE_FARM_SCHEDULER_H
#define DRAPE_FARM_SCHEDULER_H

#include <stddef.h>

typedef enum farm_task_state {
	FARM_TASK_UNKNOWN = 0, /* no record: not started, or forgotten */
	FARM_TASK_QUEUED,
	FARM_TASK_RUNNING,
	FARM_TASK_ENDED, /* ended well */
	FARM_TASK_FAILED /* failed, cancelled, timed out, node lost, ... */
} farm_task_state;

typedef struct farm_task {
	farm_task_state state;
	char name[24]; /* the scheduler's own word, e.g. "TIMEOUT" */
} farm_task;

typedef struct farm_job_request {
	const char *name;    /* the job's name in the queue */
	const char *workdir; /* where the script runs */
	const char *script;  /* the script, and its one argument */
	const char *argument;
	const char *log; /* its output: a pattern in the scheduler's terms */
	const char *partition; /* or NULL */
	int cpus;              /* per task */
	long tasks;            /* an array of this many tasks; 0: one job */
	const char *after;     /* a job that must end well first, or NULL */
	int extra_count;       /* the user's own options for the scheduler */
	char *const *extra;
} farm_job_request;

/* 0 when the scheduler answers; else -1 and why. */
int farm_slurm_reachable(char *why, size_t size);

/* Submits; the job's id in id. */
int farm_slurm_submit(const farm_job_request *req, char *id, size_t id_size,
                      char *why, size_t size);

/* tasks[i] for task i of array job id, i < count: the queue's word for
 * those queued or running, else the scheduler's accounting's last. */
int farm_slurm_tasks(const char *id, farm_task *tasks, size_t count, char *why,
                     size_t size);

/* Whether job id (or a task of array job id) is still in the queue:
 * pending, running or held.  The queue alone answers, no accounting. */
int farm_slurm_queued(const char *id, int *queued, char *why, size_t size);

/* The state of job id (not an array) in *job. */
int farm_slurm_job(const char *id, farm_task *job, char *why, size_t size);

#endif
