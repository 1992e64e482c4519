/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Solutions in files: one PointDataGrid per edit block (vdb/vdb_file.cpp
 * encodes and decodes them), written atomically. */
#include "solver_internal.h"

#include "../vdb/drape_vdb.h"
#include "atomic_file.h"
#include "error_internal.h"

#include <stdlib.h>
#include <string.h>

drape_status drape_solutions_write(const drape_solution *const *solutions,
                                   size_t count, const char *path,
                                   drape_error *err)
{
	drape_error_clear(err);
	if (!solutions || !path)
		return err_fail(err, DRAPE_E_INVALID, "no solutions or path");
	void *bytes = NULL;
	size_t size = 0;
	drape_status st =
	    dvdb_encode_solutions(solutions, count, &bytes, &size, err);
	if (!st)
		st = file_write_atomic(path, bytes, size, err);
	free(bytes);
	return st;
}

drape_status drape_solutions_read(const char *path, drape_solution ***out,
                                  size_t *count, drape_error *err)
{
	drape_error_clear(err);
	if (!path || !out || !count)
		return err_fail(err, DRAPE_E_INVALID, "no path");
	char *bytes = NULL;
	size_t size = 0;
	drape_status st = file_read_all(path, &bytes, &size, err);
	if (!st)
		st = dvdb_decode_solutions(bytes, size, path, out, count, err);
	free(bytes);
	return st;
}
