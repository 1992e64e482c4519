/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The C ABI between povray-drape and drape-povray.so.
 *
 * POV-Ray owns the scene's tokens; libdrape owns the drape { } block's
 * grammar.  So POV-Ray hands the plug-in a drape_reader (drape.h) over its
 * own parser (expressions, #declare, macros, clock) and libdrape reads the
 * block through it; positions in errors are the scene's.  After parsing,
 * the plug-in bakes the scene's own surfaces where a block names no bake
 * (through POV-Ray's rays: drape_surfaces), loads the bakes, solves every
 * block, binds each component (each light's shadow) to the block that moves it,
 * and then answers the render threads' shading queries: where a shading point
 * takes its signal from, lifted off its surface, or which ray a remapped
 * reflection sends. POV-Ray keeps only what needs its own types.
 *
 * The renderer asks for the table with drape_povray_entry(ABI) and refuses
 * a plug-in whose abi differs: any change to this struct, or to drape.h's
 * drape_reader, bumps the number.  The queries are read-only and may come
 * from any number of threads.
 */
#ifndef DRAPE_POVRAY_H
#define DRAPE_POVRAY_H

#include <stddef.h>

#include "drape.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DRAPE_POVRAY_ABI 7
#define DRAPE_POVRAY_ENTRY "drape_povray_entry"

/* All drape { } blocks of one frame. */
typedef struct drape_povray_scene drape_povray_scene;

/* A failure or a warning: the block (0-based; -1 when none), the
 * position in the scene the reader reported for the element at fault
 * (line 0: the block as a whole), and a message. */
typedef struct drape_povray_failure {
	int block;
	int line, column;
	char message[512];
} drape_povray_failure;

typedef struct drape_povray_api {
	unsigned abi;        /* DRAPE_POVRAY_ABI */
	const char *version; /* libdrape's version, for the render log */

	drape_povray_scene *(*scene_new)(void);
	void (*scene_free)(drape_povray_scene *scene);

	/* Reads one block through reader, from its '{' (the word "drape" was
	 * at `at`).  dir: the folder of the scene file that holds it, where a
	 * relative bake path is looked up when it is not found from the
	 * working folder.  Returns the block's index, or -1 (a reader that
	 * failed on its own gets its own status back: its failure, not the
	 * plug-in's, is the one to report). */
	int (*read_block)(drape_povray_scene *scene, const drape_reader *reader,
	                  drape_source_pos at, const char *dir,
	                  drape_povray_failure *failure);

	/* 1 when a block names no bake: it wants the scene's own. */
	int (*wants_scene_bake)(const drape_povray_scene *scene);

	/*
	 * Bakes the scene's surfaces, every object POV-Ray can intersect.
	 * idents[i]: the identifier object i was #declared with ("": none).
	 * options: drape bake's, as "resolution=N band=V r0=R levels=L
	 * points=N seed=S threads=N box=x0,y0,z0,x1,y1,z1 only=A,B
	 * exclude=C,D" (any of them; NULL: the defaults).  With output (drape
	 * bake SCENE.pov) the bake is written there.  Without, it is the bake
	 * of the blocks that name none: read from cache_dir, where its file
	 * is named by the scan's key (drape_scan_key), baked and written
	 * there first when missing.  log: one line on what was done.  Returns
	 * 0, or -1.
	 */
	int (*bake_scene)(drape_povray_scene *scene,
	                  const drape_surfaces *surfaces,
	                  const char *const *idents, const char *options,
	                  const char *output, const char *cache_dir, char *log,
	                  size_t log_size, drape_povray_failure *failure);

	/* Loads the bakes and solves every block (threads: 0 for all cores;
	 * the result does not depend on it).  cache_prefix ("DIR/stem", as
	 * for bake_scene; NULL: none): a block's solution is read from
	 * DIR/stem-solve-KEY.vdb, KEY a hash of its bake's identity, its
	 * canonical form and the solver's version, or solved and kept there
	 * (plugin/solve_cache.h); log: a line per block on which it was.
	 * Returns 0, or -1. */
	int (*solve)(drape_povray_scene *scene, int threads,
	             const char *cache_prefix, char *log, size_t log_size,
	             drape_povray_failure *failure);

	/* Binds each component, and the shadow of each of the scene's
	 * light_count lights, to the one block that moves it, or to the
	 * blocks that move it for named objects; an edit of
	 * light the scene does not compute (photons, radiosity: 0 when it
	 * has none) is a warning.  Returns 0, or -1. */
	int (*bind)(drape_povray_scene *scene, int light_count, int photons,
	            int radiosity, drape_povray_failure *failure);
	/* What bind warned of, each at its element: count, and the list. */
	size_t (*warnings)(const drape_povray_scene *scene,
	                   const drape_povray_failure **list);

	/* The block that moves a component after bind, or -1; for
	 * DRAPE_SHADOW the shadow of light (0-based, in scene order). */
	int (*block_of)(const drape_povray_scene *scene, unsigned component,
	                int light);

	/* The blocks that move a component (DRAPE_SHADOW: the shadow of
	 * light, 0-based) for named objects only, after bind: how many, and
	 * part i's block, with its objects' names and where each was
	 * written (the arrays belong to the scene).  A component is moved
	 * whole by block_of's block or in parts, never both; no object is
	 * in two parts. */
	size_t (*part_count)(const drape_povray_scene *scene,
	                     unsigned component, int light);
	int (*part)(const drape_povray_scene *scene, unsigned component,
	            int light, size_t i, const char *const **names,
	            const drape_source_pos **pos, size_t *count);

	/* x = g^-1(y) for the block; with a normal n (not NULL) at y, x is
	 * lifted one voxel along R^-1 n, off its surface, where a shadow ray
	 * may leave it.  Returns 1 where the map moves y; 0 where it is the
	 * identity or y is not on a baked surface (x untouched). */
	int (*map_point)(const drape_povray_scene *scene, int block,
	                 const double y[3], const double n[3], double x[3]);

	/* As map_point for photons (lift 0) and radiosity (lift 1: gathered
	 * a voxel off x, as shadow rays leave): x, and the two normals at y
	 * turned by R^-1 into x's frame. */
	int (*gather_point)(const drape_povray_scene *scene, int block,
	                    int lift, const double y[3], double x[3],
	                    double n1[3], double n2[3]);

	/* A reflected (ior 0) or refracted (relative ior; 1: a plain
	 * transmission) ray leaving origin, for the eye at from looking along
	 * incoming, about normal: replaced by the ray x = g^-1(origin) sends
	 * for the same eye (plugin/ray_turn.h).  Returns 1 when it did. */
	int (*turn_ray)(const drape_povray_scene *scene, int block, double ior,
	                const double from[3], const double incoming[3],
	                const double normal[3], double origin[3],
	                double direction[3]);

	/* 1 when block `block` names no bake and so maps with the scene's
	 * own (an animation's reference frame: its queries on a moving object
	 * are carried by that object's motion); 0 otherwise. */
	int (*block_uses_scene_bake)(const drape_povray_scene *scene,
	                             int block);

	/* The object block `block` follows (`follow Car`: its positions
	 * move with that object), NULL when none; *pos: where it was named. */
	const char *(*block_follow)(const drape_povray_scene *scene, int block,
	                            drape_source_pos *pos);
	/* Carries the block's positions by the affine map m (row-major
	 * 3x4, drape_edit_carry), before solve. */
	void (*carry_block)(drape_povray_scene *scene, int block,
	                    const double m[12]);
} drape_povray_api;

typedef const drape_povray_api *(*drape_povray_api_fn)(unsigned abi);

/* The plug-in's one exported symbol; NULL when it cannot serve abi. */
const drape_povray_api *drape_povray_entry(unsigned abi);

#ifdef __cplusplus
}
#endif

#endif /* DRAPE_POVRAY_H */
