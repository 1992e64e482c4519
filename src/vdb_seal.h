/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The outer layer of a Drape .vdb file, read and written without OpenVDB.
 *
 * OpenVDB's reader trusts every length it meets: one flipped bit in a
 * string's length allocated gigabytes, a truncated file tripped asserts
 * deep inside it.  So before OpenVDB sees a byte, the file's header and
 * metadata are walked against its size, its grids' descriptors are found
 * and named, and a checksum over the whole file is verified.  Sealing is
 * the writer's half: it fills in the reserved metadata entries in place
 * (their lengths are fixed, so nothing moves). */
#ifndef DRAPE_VDB_SEAL_H
#define DRAPE_VDB_SEAL_H

#include "drape.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The reserved metadata: a 16-digit hex checksum, and the byte offset of
 * every grid's descriptor as 16 hex digits each, separated by spaces. */
#define VDB_SEAL_CHECKSUM "drape_checksum"
#define VDB_SEAL_GRIDS "drape_grids"
#define VDB_SEAL_DIGITS 16
#define VDB_SEAL_MAX_GRIDS 65536

/* A grid's descriptor as the file spells it. */
typedef struct vdb_grid_span {
	const char *name, *type;
	size_t name_len, type_len;
	size_t at; /* offset of the descriptor */
} vdb_grid_span;

typedef struct vdb_layout {
	uint32_t file_version;
	size_t meta_at; /* the first metadata entry */
	uint32_t meta_count;
	size_t grids_at; /* the grid count, after the file metadata */
	int32_t grid_count;
	size_t checksum_at; /* value of VDB_SEAL_CHECKSUM, 0 when absent */
	size_t offsets_at;  /* value of VDB_SEAL_GRIDS, 0 when absent */
	size_t offsets_len;
} vdb_layout;

/* The placeholder a writer stores under VDB_SEAL_GRIDS for count grids
 * (count * 17 - 1 characters of '0' and ' '), into buf of at least
 * 17 * count bytes. */
void vdb_seal_placeholder(char *buf, int count);

/* Walks the header and file metadata of bytes against size.  Errors name
 * path and say what is wrong ("the file is damaged: ..."). */
drape_status vdb_walk(const unsigned char *bytes, size_t size, const char *path,
                      vdb_layout *out, drape_error *err);

/* The value of the walked file's metadata entry name; 0 when absent. */
int vdb_find_meta(const unsigned char *bytes, size_t size,
                  const vdb_layout *layout, const char *name,
                  const unsigned char **value, size_t *len);

/* Verifies a sealed file, walked into layout by vdb_walk: the checksum,
 * and each grid's descriptor where VDB_SEAL_GRIDS says it is; grids[]
 * (room for max) receives the descriptors.  A file without a seal is refused,
 * naming drape bake/solve to write it again. */
drape_status vdb_unseal(const unsigned char *bytes, size_t size,
                        const char *path, const vdb_layout *layout,
                        vdb_grid_span *grids, int max, int *count,
                        drape_error *err);

/* Seals bytes written by OpenVDB with the placeholders in place: the grid
 * offsets (found by their names and types, in order), a UUID derived from
 * the content (OpenVDB stamps a random one; the same content must give the
 * same file), and the checksum. */
drape_status vdb_seal(unsigned char *bytes, size_t size,
                      const char *const *names, const char *const *types,
                      int count, drape_error *err);

/* A grid's metadata entry as the file holds it: the entry's extent and
 * its value, and where the grid's metadata count is. */
typedef struct vdb_meta_span {
	size_t count_at; /* the uint32 count of the grid's metadata */
	uint32_t count;
	size_t entry_at, entry_end;
	const unsigned char *value;
	size_t value_len;
} vdb_meta_span;

/* Finds the metadata entry name of type type of grid g (its descriptor
 * found by vdb_unseal) in the bytes that follow the descriptor: the
 * grid's compression flags, then its metadata.  1 when found.  A reader
 * takes a large value from here, in place, and hands OpenVDB the file
 * without it (vdb/vdb_file.cpp): OpenVDB copied a 16 MB value three times
 * over. */
int vdb_find_grid_meta(const unsigned char *bytes, size_t size,
                       const vdb_grid_span *g, const char *name,
                       const char *type, vdb_meta_span *out);

/* Recomputes only the checksum of bytes that walk (1 when done): what a
 * forger would do, for the tests and the fuzzer to reach what lies behind
 * the checksum. */
int vdb_stamp_checksum(unsigned char *bytes, size_t size);

#ifdef __cplusplus
}
#endif

#endif
