/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Generated meshes for unit tests, written by tests/mkmesh's code run in
 * this process (not through system(), whose fork can fail under
 * AddressSanitizer when the suite runs in parallel). */
#ifndef DRAPE_TEST_MESH_FIXTURE_H
#define DRAPE_TEST_MESH_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#define main mkmesh_main
#include "../mkmesh.c"
#undef main

static char fixture_dir[] = "/tmp/drape-unit-XXXXXX";
/* Whether fixture_dir was made: its name can't tell, since mkdtemp's
 * random part may itself end in 'X'. */
static int fixture_dir_made;

/* Path of SHAPE with N quads per side in the fixture folder. */
static const char *fixture(const char *shape, int n, const char *ext)
{
	static char path[8][300];
	static int next;
	char *p = path[next++ % 8];
	if (!fixture_dir_made) {
		if (!mkdtemp(fixture_dir))
			return NULL;
		fixture_dir_made = 1;
	}
	snprintf(p, 300, "%s/%s%d%s", fixture_dir, shape, n, ext);
	char name[16], count[16];
	snprintf(name, sizeof name, "%s", shape);
	snprintf(count, sizeof count, "%d", n);
	char *argv[] = {name, name, count, p, NULL};
	nv = nf = 0; /* mkmesh's shape buffers start empty */
	return mkmesh_main(4, argv) == 0 ? p : NULL;
}

static void fixture_cleanup(void)
{
	if (fixture_dir_made && harness_remove_dir(fixture_dir) != 0)
		fprintf(stderr, "could not remove %s\n", fixture_dir);
}

#endif
