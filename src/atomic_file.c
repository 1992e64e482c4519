/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Whole-file reads, and the one way Drape writes a file: to a temporary
 * file beside the target, flushed, then renamed over it.  A reader sees
 * the old file or the new one, never a part; an output never destroys
 * what it must not:
 *
 *  - only a regular file is replaced (or a new one created): a FIFO, a
 *    device, a socket or a folder at the path is refused, and so is a
 *    dangling link; a link to a regular file is followed, so the link
 *    stays and its target gets the new content;
 *  - a replaced file keeps its permission bits; a new one gets the
 *    umask's (the temporary file is created with 0666 and O_EXCL, so the
 *    kernel applies the umask: the process-wide umask is never touched);
 *  - the temporary file is named TARGET.tmp.PID.N: a later writer of the
 *    same target removes those of writers that died (SIGKILL, a power
 *    cut) before it writes its own.
 */
/* realpath is XSI */
#define _XOPEN_SOURCE 700

#include "atomic_file.h"

#include "error_internal.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

static const char *kind_of(mode_t m)
{
	return S_ISDIR(m)    ? "a folder"
	       : S_ISFIFO(m) ? "a FIFO"
	       : S_ISCHR(m)  ? "a character device"
	       : S_ISBLK(m)  ? "a block device"
	       : S_ISSOCK(m) ? "a socket"
	                     : "not a regular file";
}

/* The file to replace: path itself, or the regular file a link at path
 * leads to (malloc'ed into *target); *mode its permission bits, or -1
 * when it does not exist yet. */
static drape_status resolve_target(const char *path, char **target, int *mode,
                                   drape_error *err)
{
	struct stat sb;
	*mode = -1;
	*target = NULL;
	if (lstat(path, &sb) != 0) {
		if (errno != ENOENT)
			return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
			                   "cannot write: %s", strerror(errno));
		*target = strdup(path);
		return *target ? DRAPE_OK
		               : err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	if (S_ISLNK(sb.st_mode)) {
		*target = realpath(path, NULL);
		if (!*target || stat(*target, &sb) != 0) {
			free(*target);
			*target = NULL;
			return err_fail_at(
			    err, DRAPE_E_IO, path, 0, 0,
			    "a link that leads nowhere: not written");
		}
	} else if (!(*target = strdup(path))) {
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	if (!S_ISREG(sb.st_mode)) {
		free(*target);
		*target = NULL;
		return err_fail_at(
		    err, DRAPE_E_IO, path, 0, 0,
		    "%s, not a regular file: Drape writes a file by "
		    "replacing it and will not replace this",
		    kind_of(sb.st_mode));
	}
	*mode = (int)(sb.st_mode & 07777);
	return DRAPE_OK;
}

/* The folder and the name of path, into dir (size bytes) and *base. */
static int split_path(const char *path, char *dir, size_t size,
                      const char **base)
{
	const char *slash = strrchr(path, '/');
	*base = slash ? slash + 1 : path;
	int n = slash
	            ? snprintf(dir, size, "%.*s", (int)(slash - path + 1), path)
	            : snprintf(dir, size, "./");
	return n > 0 && (size_t)n < size ? 0 : -1;
}

/* Removes BASE.tmp.PID.N files beside path whose writer is no longer
 * running.  Best effort: what cannot be removed is left. */
static void remove_stale_temporaries(const char *path)
{
	char dir[PATH_MAX];
	const char *base;
	if (split_path(path, dir, sizeof dir, &base))
		return;
	size_t blen = strlen(base);
	DIR *d = opendir(dir);
	if (!d)
		return;
	for (struct dirent *e; (e = readdir(d));) {
		const char *n = e->d_name;
		if (strncmp(n, base, blen) != 0 ||
		    strncmp(n + blen, ".tmp.", 5) != 0)
			continue;
		char *end;
		long pid = strtol(n + blen + 5, &end, 10);
		if (end == n + blen + 5 || *end != '.' || pid <= 0 ||
		    pid == (long)getpid())
			continue;
		if (kill((pid_t)pid, 0) == 0 || errno != ESRCH)
			continue; /* alive, or not ours to judge */
		char stale[PATH_MAX];
		if (snprintf(stale, sizeof stale, "%s%s", dir, n) <
		    (int)sizeof stale)
			unlink(stale);
	}
	closedir(d);
}

/* A new temporary file beside target: TARGET.tmp.PID.N, N counting up
 * from a value that differs between calls (concurrent writers of one
 * process pick different ones and O_EXCL settles any clash). */
static int create_temporary(const char *target, char **tmp)
{
	size_t len = strlen(target) + 64;
	*tmp = malloc(len);
	if (!*tmp)
		return -1;
	struct timespec now;
	clock_gettime(CLOCK_MONOTONIC, &now);
	unsigned long n =
	    (unsigned long)now.tv_nsec ^ (unsigned long)(uintptr_t)tmp;
	for (int tries = 0; tries < 1000; tries++, n++) {
		snprintf(*tmp, len, "%s.tmp.%ld.%lu", target, (long)getpid(),
		         n % 1000000);
		int fd =
		    open(*tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
		if (fd >= 0 || errno != EEXIST)
			return fd;
	}
	return -1;
}

static int write_all(int fd, const void *data, size_t size)
{
	const char *p = data;
	while (size > 0) {
		ssize_t w = write(fd, p, size);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			return errno;
		}
		p += w;
		size -= (size_t)w;
	}
	return 0;
}

drape_status file_write_atomic(const char *path, const void *data, size_t size,
                               drape_error *err)
{
	char *target = NULL, *tmp = NULL;
	int mode;
	drape_status st = resolve_target(path, &target, &mode, err);
	if (st)
		return st;
	remove_stale_temporaries(target);
	int fd = create_temporary(target, &tmp);
	if (fd < 0) {
		int e = errno;
		free(tmp);
		free(target);
		return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
		                   "cannot create a file there: %s",
		                   strerror(e));
	}
	int e = write_all(fd, data, size);
	/* a replaced file keeps its permissions */
	if (!e && mode >= 0 && fchmod(fd, (mode_t)mode) != 0)
		e = errno;
	if (!e && fsync(fd) != 0)
		e = errno;
	if (close(fd) != 0 && !e)
		e = errno;
	if (!e && rename(tmp, target) != 0)
		e = errno;
	if (e)
		unlink(tmp);
	free(tmp);
	free(target);
	if (e)
		return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
		                   "cannot write: %s", strerror(e));
	return DRAPE_OK;
}

drape_status file_read_all(const char *path, char **data, size_t *size,
                           drape_error *err)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
		                   "cannot open: %s", strerror(errno));
	char *buf = NULL;
	size_t len = 0, cap = 0, hint = 0;
	/* a regular file's size, so that a bake of tens of megabytes is
	 * read into one buffer of its size rather than doubled into one of
	 * up to twice it */
	struct stat st;
	if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) &&
	    st.st_size > 0 && (uintmax_t)st.st_size < SIZE_MAX / 2)
		hint = (size_t)st.st_size + 1;
	for (;;) {
		if (len + 65536 + 1 > cap) {
			size_t ncap = cap    ? cap * 2
			              : hint ? hint + 65536 + 1
			                     : 1 << 16;
			char *nb = realloc(buf, ncap);
			if (!nb) {
				free(buf);
				fclose(f);
				return err_fail(err, DRAPE_E_NOMEM,
				                "out of memory reading %s",
				                path);
			}
			buf = nb;
			cap = ncap;
		}
		size_t got = fread(buf + len, 1, cap - len - 1, f);
		len += got;
		if (got == 0)
			break;
	}
	int failed = ferror(f);
	fclose(f);
	if (failed) {
		free(buf);
		return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
		                   "read error (is it a directory?)");
	}
	buf[len] = '\0';
	*data = buf;
	*size = len;
	return DRAPE_OK;
}

drape_status file_map(const char *path, file_view *out, drape_error *err)
{
	memset(out, 0, sizeof *out);
	int fd = open(path, O_RDONLY | O_CLOEXEC);
	struct stat st;
	if (fd >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
	    st.st_size > 0 && (uintmax_t)st.st_size < SIZE_MAX / 2) {
		void *p = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_PRIVATE,
		               fd, 0);
		if (p != MAP_FAILED) {
			close(fd);
			out->bytes = p;
			out->size = (size_t)st.st_size;
			out->mapped = 1;
			return DRAPE_OK;
		}
	}
	if (fd >= 0)
		close(fd);
	char *data;
	drape_status s = file_read_all(path, &data, &out->size, err);
	if (!s)
		out->bytes = (const unsigned char *)data;
	return s;
}

void file_unmap(file_view *view)
{
	if (view->mapped)
		munmap((void *)view->bytes, view->size);
	else
		free((void *)view->bytes);
	memset(view, 0, sizeof *view);
}
