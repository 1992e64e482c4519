/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The C face of the only code that includes OpenVDB and CGAL.  Everything
 * crosses this boundary as plain C arrays; no C++ exception escapes.
 */
#ifndef DRAPE_VDB_H
#define DRAPE_VDB_H

#include "../src/bake_internal.h"
#include "../src/mesh.h"
#include "../src/solver_internal.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Builds the narrow-band closest-point grid of all triangles of m into g:
 * voxels within `band` voxels of a surface are active and hold the exact
 * closest surface point (CGAL AABB tree, seeded with the triangle OpenVDB's
 * mesh-to-volume found closest); where that point lies on an open edge, the
 * closest point on the triangle's plane instead.  m->open_edges must be set.
 * threads: 0 for all cores.
 */
drape_status dvdb_build_closest_grid(const mesh *m, double voxel_size,
                                     double band, int threads, offset_grid *g,
                                     drape_error *err);

/*
 * Encodes a bake as the bytes of a .vdb file (grids `band`, a MaskGrid
 * carrying the packed closest points, and `deformation_points`, file
 * metadata), sealed (src/vdb_seal.h): with a checksum, and
 * deterministically, OpenVDB's random file UUID replaced by one derived
 * from the contents.  With float_grid, a Vec3SGrid `closest_point` of world
 * positions replaces `band`, as other tools read it.  *bytes is malloc'ed.
 */
drape_status dvdb_encode_bake(const struct drape_bake *b, int float_grid,
                              void **bytes, size_t *size, drape_error *err);

/* Reads the bytes of a .vdb written by dvdb_encode_bake into b
 * (zero-initialised), its seal verified before OpenVDB parses them; errors
 * name path. */
drape_status dvdb_decode_bake(const void *bytes, size_t size, const char *path,
                              struct drape_bake *b, drape_error *err);

/* Solutions (drape solve) as one PointDataGrid "solution_I" each: P is the
 * deformed position, `rest` the undeformed one, `orient` the rotation. */
drape_status dvdb_encode_solutions(const drape_solution *const *solutions,
                                   size_t count, void **bytes, size_t *size,
                                   drape_error *err);
drape_status dvdb_decode_solutions(const void *bytes, size_t size,
                                   const char *path, drape_solution ***out,
                                   size_t *count, drape_error *err);

#ifdef __cplusplus
}
#endif

#endif
