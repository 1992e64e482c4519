/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "cli.h"

#include <string.h>
#include <unistd.h>

static double seconds_between(const struct timespec *a,
                              const struct timespec *b)
{
	return (double)(b->tv_sec - a->tv_sec) +
	       1e-9 * (double)(b->tv_nsec - a->tv_nsec);
}

static void format_duration(char *buf, size_t size, double s)
{
	if (s < 0 || s > 99 * 3600) {
		snprintf(buf, size, "--:--");
		return;
	}
	long t = (long)(s + 0.5);
	if (t >= 3600)
		snprintf(buf, size, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60,
		         t % 60);
	else
		snprintf(buf, size, "%ld:%02ld", t / 60, t % 60);
}

static int draw(void *user, const char *phase, uint64_t done, uint64_t total)
{
	cli_progress *p = user;
	struct timespec now;
	clock_gettime(CLOCK_MONOTONIC, &now);
	int new_phase = strncmp(p->phase, phase, sizeof p->phase - 1) != 0;
	if (new_phase) {
		if (p->drawn)
			fputc('\n', stderr);
		snprintf(p->phase, sizeof p->phase, "%s", phase);
		p->phase_start = now;
		p->drawn = 0;
	} else if (seconds_between(&p->last_draw, &now) < 0.1 &&
	           !(total && done >= total)) {
		return 0;
	}
	p->last_draw = now;
	p->drawn = 1;

	double elapsed = seconds_between(&p->phase_start, &now);
	char eta[32], spent[32];
	format_duration(spent, sizeof spent, elapsed);
	if (total) {
		double f = done >= total ? 1.0 : (double)done / (double)total;
		int width = 30, fill = (int)(f * width);
		char bar[31];
		memset(bar, '#', (size_t)fill);
		memset(bar + fill, '.', (size_t)(width - fill));
		bar[width] = '\0';
		format_duration(eta, sizeof eta,
		                f > 0 ? elapsed * (1 - f) / f : -1);
		fprintf(stderr, "\r%-10s [%s] %3d%%  %s  ETA %s   ", phase, bar,
		        (int)(f * 100), spent, eta);
	} else {
		fprintf(stderr, "\r%-10s %llu  %s   ", phase,
		        (unsigned long long)done, spent);
	}
	fflush(stderr);
	return 0;
}

void cli_progress_init(cli_progress *p, int quiet)
{
	memset(p, 0, sizeof *p);
	p->enabled = !quiet && isatty(STDERR_FILENO);
}

drape_progress cli_progress_hook(cli_progress *p)
{
	drape_progress hook = {p->enabled ? draw : NULL, p};
	return hook;
}

void cli_progress_end(cli_progress *p)
{
	if (p->enabled && p->drawn)
		fputc('\n', stderr);
	p->drawn = 0;
	p->phase[0] = '\0';
}
