/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Generated meshes for unit tests, written by tests/mkmesh. */
#ifndef DRAPE_TEST_MESH_FIXTURE_H
#define DRAPE_TEST_MESH_FIXTURE_H

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static char fixture_dir[] = "/tmp/drape-unit-XXXXXX";

/* Path of SHAPE with N quads per side in the fixture folder. */
static const char *fixture(const char *shape, int n, const char *ext)
{
	static char path[8][300];
	static int next;
	char *p = path[next++ % 8];
	if (fixture_dir[sizeof fixture_dir - 2] == 'X' && !mkdtemp(fixture_dir))
		return NULL;
	snprintf(p, 300, "%s/%s%d%s", fixture_dir, shape, n, ext);
	const char *tool = getenv("MKMESH");
	char cmd[800];
	snprintf(cmd, sizeof cmd, "'%s' %s %d '%s'", tool ? tool : "tests/mkmesh",
	         shape, n, p);
	return system(cmd) == 0 ? p : NULL;
}

static void fixture_cleanup(void)
{
	char cmd[300];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", fixture_dir);
	if (system(cmd) != 0)
		fprintf(stderr, "could not remove %s\n", fixture_dir);
}

#endif
