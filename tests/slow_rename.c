/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A test shim, preloaded (LD_PRELOAD) into a run whose write window a test
 * must hit for sure: rename(), the last step of every atomic write, first
 * creates the file $SLOW_RENAME_MARK, so the test knows the temporary file
 * is complete, then waits $SLOW_RENAME_SECONDS (a signal that only
 * interrupts the wait does not shorten it), then renames.
 */
#define _GNU_SOURCE

#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

int rename(const char *from, const char *to)
{
	/* POSIX's way from dlsym's object pointer to a function pointer */
	int (*next)(const char *, const char *);
	void *sym = dlsym(RTLD_NEXT, "rename");
	memcpy(&next, &sym, sizeof next);
	if (!sym) {
		errno = ENOSYS;
		return -1;
	}
	const char *mark = getenv("SLOW_RENAME_MARK");
	const char *wait = getenv("SLOW_RENAME_SECONDS");
	if (mark) {
		int fd = open(mark, O_WRONLY | O_CREAT, 0644);
		if (fd >= 0)
			close(fd);
	}
	if (wait) {
		double s = atof(wait);
		struct timespec left = {(time_t)s,
		                        (long)((s - (double)(time_t)s) * 1e9)};
		while (nanosleep(&left, &left) != 0 && errno == EINTR)
			;
	}
	return next(from, to);
}
