/* SPDX-License-Identifier: GPL-3.0-or-later */
/* libFuzzer target: the OBJ, OFF, PLY and STL readers.  The first byte
 * picks the format; the rest is the file. */
#include "mesh.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	drape_status (*readers[4])(mesh_source *, drape_error *) = {
	    mesh_read_obj, mesh_read_off, mesh_read_ply, mesh_read_stl};
	/* the readers get what mesh_read_file gives them: a NUL-terminated
	 * copy */
	char *copy = malloc(size);
	memcpy(copy, data + 1, size - 1);
	copy[size - 1] = '\0';
	mesh m;
	mesh_init(&m);
	mesh_source src = {
	    .path = "fuzz", .data = copy, .size = size - 1, .m = &m};
	drape_error e;
	if (readers[data[0] & 3](&src, &e) == DRAPE_OK && m.triangle_count)
		mesh_find_open_edges(&m, &e);
	mesh_free(&m);
	free(copy);
	return 0;
}
