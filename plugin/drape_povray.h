/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The C ABI between povray-drape and drape-povray.so.
 *
 * POV-Ray parses each drape { } block of a scene with its own parser
 * (expressions, #declare, macros, clock), evaluates it and hands the
 * plug-in the block in Drape's canonical literal form, one element per
 * line.  The plug-in loads the bakes, solves every block once per frame
 * and answers the render threads' queries x = g^-1(y).
 *
 * The renderer asks for the table with drape_povray_api(ABI) and refuses a
 * plug-in whose abi differs: any change to this struct bumps the number.
 * Queries (map) are read-only and may come from any number of threads.
 */
#ifndef DRAPE_POVRAY_H
#define DRAPE_POVRAY_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DRAPE_POVRAY_ABI 2
#define DRAPE_POVRAY_ENTRY "drape_povray_entry"

/* All drape { } blocks of one frame. */
typedef struct drape_povray_scene drape_povray_scene;

/* Why a call failed: the block (0-based) and the line of its canonical
 * text (1-based; 0 when no one element is at fault) and a message. */
typedef struct drape_povray_failure {
	int block;
	int line;
	char message[512];
} drape_povray_failure;

typedef struct drape_povray_api {
	unsigned abi;        /* DRAPE_POVRAY_ABI */
	const char *version; /* libdrape's version, for the render log */

	drape_povray_scene *(*scene_new)(void);
	void (*scene_free)(drape_povray_scene *scene);

	/* Adds one block.  dir: the folder of the scene file that holds it,
	 * where a relative bake path is looked up when it is not found from
	 * the working folder.  Returns the block's index, or -1. */
	int (*add_block)(drape_povray_scene *scene, const char *text,
	                 const char *dir, drape_povray_failure *failure);

	/* Loads the bakes and solves every block (threads: 0 for all cores;
	 * the result does not depend on it).  Returns 0, or -1. */
	int (*solve)(drape_povray_scene *scene, int threads,
	             drape_povray_failure *failure);

	/* What a block moves: a bit set of drape_component (drape.h), and
	 * the lights whose shadow it moves (1-based; count 0 with the shadow
	 * bit set: every light). */
	unsigned (*components)(const drape_povray_scene *scene, int block);
	size_t (*shadow_lights)(const drape_povray_scene *scene, int block,
	                        const int **lights);

	/* The bake's voxel size: how far a remapped point is lifted off its
	 * surface before a shadow ray leaves it. */
	double (*voxel)(const drape_povray_scene *scene, int block);

	/* x = g^-1(y) for the block's solution, and (q not NULL) R^-1 as a
	 * unit quaternion (x, y, z, w): it turns a direction at y (a normal,
	 * a ray) into the matching one at x.  Returns 1 where the map moves
	 * y; 0 where it is the identity or y is not on a baked surface (x, q
	 * untouched). */
	int (*map)(const drape_povray_scene *scene, int block,
	           const double y[3], double x[3], double q[4]);
} drape_povray_api;

typedef const drape_povray_api *(*drape_povray_api_fn)(unsigned abi);

/* The plug-in's one exported symbol; NULL when it cannot serve abi. */
const drape_povray_api *drape_povray_entry(unsigned abi);

#ifdef __cplusplus
}
#endif

#endif /* DRAPE_POVRAY_H */
