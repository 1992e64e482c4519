/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "atomic_file.h"

#include "error_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

drape_status file_write_atomic(const char *path, const void *data, size_t size,
                               drape_error *err)
{
	size_t len = strlen(path);
	char *tmp = malloc(len + 16);
	if (!tmp)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	memcpy(tmp, path, len);
	memcpy(tmp + len, ".tmp.XXXXXX", 12);
	int fd = mkstemp(tmp);
	if (fd < 0) {
		int e = errno;
		free(tmp);
		return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
		                   "cannot create a file there: %s",
		                   strerror(e));
	}
	/* mkstemp makes 0600; give the file the usual umask-based mode. */
	mode_t mask = umask(0);
	umask(mask);
	fchmod(fd, 0666 & ~mask);

	const char *p = data;
	size_t left = size;
	int e = 0;
	while (left > 0) {
		ssize_t w = write(fd, p, left);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			e = errno;
			break;
		}
		p += w;
		left -= (size_t)w;
	}
	if (!e && fsync(fd) != 0)
		e = errno;
	if (close(fd) != 0 && !e)
		e = errno;
	if (!e && rename(tmp, path) != 0)
		e = errno;
	if (e) {
		unlink(tmp);
		free(tmp);
		return err_fail_at(err, DRAPE_E_IO, path, 0, 0,
		                   "cannot write: %s", strerror(e));
	}
	free(tmp);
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
	size_t len = 0, cap = 0;
	for (;;) {
		if (len + 65536 + 1 > cap) {
			size_t ncap = cap ? cap * 2 : 1 << 16;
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
