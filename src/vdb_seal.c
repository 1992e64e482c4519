/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The outer layer of a Drape .vdb file: walked, checked and sealed without
 * OpenVDB (see vdb_seal.h for why).
 *
 * What OpenVDB writes through io::Stream (file format 222 and later):
 *
 *   header    int64 magic, uint32 file version, uint32 library major and
 *             minor, one byte "has grid offsets", 36 characters of UUID
 *   metadata  uint32 count, then per entry: string name, string type,
 *             uint32 size, size bytes of value      (string: uint32 length
 *             + characters)
 *   grids     int32 count, then per grid its descriptor (string unique
 *             name, string type, string instance parent, three int64
 *             offsets, all 0 in a stream) and its content
 *
 * A typed metadata value is read by OpenVDB as sizeof(T) bytes whatever its
 * size field says, so a size that disagrees with the type would desynchronise
 * the two readers: the walk admits only the types Drape writes, each at its
 * own size. */
#include "vdb_seal.h"

#include "error_internal.h"
#include "hash.h"

#include <stdio.h>
#include <string.h>

enum { HEADER_BYTES = 8 + 4 + 4 + 4 + 1 + 36, UUID_AT = 21 };

/* the oldest layout the walk knows (per-grid compression, no header flag) */
enum { OLDEST_FILE_VERSION = 222, NEWEST_FILE_VERSION = 1000 };

static const unsigned char vdb_magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};

typedef struct walker {
	const unsigned char *p;
	size_t size, at;
} walker;

static int take_u32(walker *w, uint32_t *v)
{
	if (w->size - w->at < 4)
		return 0;
	memcpy(v, w->p + w->at, 4);
	w->at += 4;
	return 1;
}

static int take_bytes(walker *w, size_t n, const unsigned char **out)
{
	if (w->size - w->at < n)
		return 0;
	if (out)
		*out = w->p + w->at;
	w->at += n;
	return 1;
}

static int take_string(walker *w, const char **s, size_t *len)
{
	uint32_t n;
	const unsigned char *b;
	if (!take_u32(w, &n) || !take_bytes(w, n, &b))
		return 0;
	*s = (const char *)b;
	*len = n;
	return 1;
}

/* One metadata entry: name, type and value. */
typedef struct meta_entry {
	const char *name, *type;
	size_t name_len, type_len;
	const unsigned char *value;
	uint32_t value_len;
} meta_entry;

static int take_entry(walker *w, meta_entry *m)
{
	return take_string(w, &m->name, &m->name_len) &&
	       take_string(w, &m->type, &m->type_len) &&
	       take_u32(w, &m->value_len) &&
	       take_bytes(w, m->value_len, &m->value);
}

static int is(const char *s, size_t len, const char *word)
{
	return len == strlen(word) && memcmp(s, word, len) == 0;
}

/* The size a metadata type of Drape's is stored at; 0 for a string (any
 * size), -1 for a type Drape does not write. */
static long value_size(const char *type, size_t len)
{
	static const struct {
		const char *name;
		long size;
	} types[] = {{"int32", 4}, {"int64", 8}, {"double", 8}, {"vec3d", 24},
	             {"float", 4}, {"bool", 1},  {"string", 0}};
	for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
		if (is(type, len, types[i].name))
			return types[i].size;
	return -1;
}

static drape_status damaged(drape_error *err, const char *path,
                            const char *what, size_t at)
{
	return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
	                   "the file is damaged: %s at byte %zu", what, at);
}

drape_status vdb_walk(const unsigned char *bytes, size_t size, const char *path,
                      vdb_layout *out, drape_error *err)
{
	memset(out, 0, sizeof *out);
	if (size < 8 || memcmp(bytes, vdb_magic, 8) != 0)
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "not an OpenVDB file");
	if (size < HEADER_BYTES + 8)
		return damaged(err, path, "the header is cut short", size);
	memcpy(&out->file_version, bytes + 8, 4);
	if (out->file_version < OLDEST_FILE_VERSION ||
	    out->file_version > NEWEST_FILE_VERSION)
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "OpenVDB file format %u: not one drape "
		                   "writes (or the file is damaged)",
		                   out->file_version);
	walker w = {bytes, size, HEADER_BYTES};
	uint32_t entries;
	take_u32(&w, &entries);
	/* an entry is at least three lengths */
	if (entries > (size - w.at) / 12)
		return damaged(err, path, "the metadata count exceeds the file",
		               w.at - 4);
	for (uint32_t i = 0; i < entries; i++) {
		const size_t entry_at = w.at;
		meta_entry m;
		if (!take_entry(&w, &m))
			return damaged(err, path,
			               "a metadata entry runs past the end",
			               entry_at);
		const long want = value_size(m.type, m.type_len);
		if (want < 0 || (want > 0 && m.value_len != (uint32_t)want))
			return damaged(
			    err, path,
			    "a metadata entry of an unexpected type or "
			    "size",
			    entry_at);
		const size_t value_at = (size_t)(m.value - bytes);
		if (is(m.name, m.name_len, VDB_SEAL_CHECKSUM) && want == 0 &&
		    m.value_len == VDB_SEAL_DIGITS)
			out->checksum_at = value_at;
		else if (is(m.name, m.name_len, VDB_SEAL_GRIDS) && want == 0) {
			out->offsets_at = value_at;
			out->offsets_len = m.value_len;
		}
	}
	out->meta_at = HEADER_BYTES + 4;
	out->meta_count = entries;
	out->grids_at = w.at;
	uint32_t grids;
	if (!take_u32(&w, &grids))
		return damaged(err, path, "the grid count is missing", w.at);
	/* a descriptor is at least three lengths and three offsets */
	if (grids > VDB_SEAL_MAX_GRIDS || grids > (size - w.at) / 36)
		return damaged(err, path, "the grid count exceeds the file",
		               w.at - 4);
	out->grid_count = (int32_t)grids;
	return DRAPE_OK;
}

int vdb_find_meta(const unsigned char *bytes, size_t size,
                  const vdb_layout *layout, const char *name,
                  const unsigned char **value, size_t *len)
{
	walker w = {bytes, size, layout->meta_at};
	for (uint32_t i = 0; i < layout->meta_count; i++) {
		meta_entry m;
		if (!take_entry(&w, &m))
			return 0;
		if (is(m.name, m.name_len, name)) {
			*value = m.value;
			*len = m.value_len;
			return 1;
		}
	}
	return 0;
}

/* ---- the checksum --------------------------------------------------------
 * Four independent multiply-rotate lanes over 32-byte blocks, so that a
 * bake of tens of megabytes is verified in milliseconds (FNV-1a, one byte
 * at a time, took 60 ms on 70 MB).  Little-endian, as the file itself. */

static uint64_t rotl64(uint64_t x, int r)
{
	return x << r | x >> (64 - r);
}

static uint64_t load64(const unsigned char *p)
{
	uint64_t v;
	memcpy(&v, p, 8);
	return v;
}

static uint64_t hash_block_lanes(const unsigned char *p, size_t n)
{
	const uint64_t k1 = 0x9e3779b185ebca87ull, k2 = 0xc2b2ae3d27d4eb4full;
	uint64_t lane[4] = {k1 + k2, k2, 0, 0 - k1};
	size_t i = 0;
	for (; i + 32 <= n; i += 32)
		for (int l = 0; l < 4; l++)
			lane[l] =
			    rotl64(lane[l] + load64(p + i + 8 * l) * k2, 31) *
			    k1;
	uint64_t h = rotl64(lane[0], 1) + rotl64(lane[1], 7) +
	             rotl64(lane[2], 12) + rotl64(lane[3], 18);
	h = hash_fnv1a64_update(h ^ (uint64_t)n, p + i, n - i);
	return hash_mix64(h);
}

/* Over everything but the checksum's own digits. */
static uint64_t file_checksum(const unsigned char *bytes, size_t size,
                              size_t checksum_at)
{
	const size_t after = checksum_at + VDB_SEAL_DIGITS;
	const uint64_t a = hash_block_lanes(bytes, checksum_at);
	const uint64_t b = hash_block_lanes(bytes + after, size - after);
	return hash_mix64(a ^ rotl64(b, 29) ^ (uint64_t)size);
}

static int parse_hex64(const unsigned char *s, uint64_t *out)
{
	uint64_t v = 0;
	for (int i = 0; i < VDB_SEAL_DIGITS; i++) {
		const unsigned char c = s[i];
		int d = c >= '0' && c <= '9'   ? c - '0'
		        : c >= 'a' && c <= 'f' ? c - 'a' + 10
		                               : -1;
		if (d < 0)
			return 0;
		v = v << 4 | (uint64_t)d;
	}
	*out = v;
	return 1;
}

static void write_hex64(unsigned char *s, uint64_t v)
{
	char buf[VDB_SEAL_DIGITS + 1];
	snprintf(buf, sizeof buf, "%016llx", (unsigned long long)v);
	memcpy(s, buf, VDB_SEAL_DIGITS);
}

void vdb_seal_placeholder(char *buf, int count)
{
	size_t at = 0;
	for (int k = 0; k < count; k++) {
		if (k)
			buf[at++] = ' ';
		memset(buf + at, '0', VDB_SEAL_DIGITS);
		at += VDB_SEAL_DIGITS;
	}
	buf[at] = '\0';
}

/* The descriptor at offset at: its name, type and an empty instance
 * parent (Drape never writes instances), inside the file. */
static int read_descriptor(const unsigned char *bytes, size_t size, size_t at,
                           vdb_grid_span *g)
{
	walker w = {bytes, size, at};
	const char *parent;
	size_t parent_len;
	if (at >= size || !take_string(&w, &g->name, &g->name_len) ||
	    !take_string(&w, &g->type, &g->type_len) ||
	    !take_string(&w, &parent, &parent_len) || parent_len != 0 ||
	    !take_bytes(&w, 24, NULL))
		return 0;
	g->at = at;
	return 1;
}

int vdb_find_grid_meta(const unsigned char *bytes, size_t size,
                       const vdb_grid_span *g, const char *name,
                       const char *type, vdb_meta_span *out)
{
	vdb_grid_span d;
	if (!read_descriptor(bytes, size, g->at, &d))
		return 0;
	walker w = {bytes, size, g->at};
	const char *s;
	size_t len;
	uint32_t flags;
	/* past the descriptor: name, type, parent, three offsets */
	for (int k = 0; k < 3; k++)
		if (!take_string(&w, &s, &len))
			return 0;
	if (!take_bytes(&w, 24, NULL) || !take_u32(&w, &flags))
		return 0;
	out->count_at = w.at;
	if (!take_u32(&w, &out->count))
		return 0;
	for (uint32_t i = 0; i < out->count; i++) {
		const size_t at = w.at;
		meta_entry m;
		if (!take_entry(&w, &m))
			return 0;
		if (is(m.name, m.name_len, name) &&
		    is(m.type, m.type_len, type)) {
			out->entry_at = at;
			out->entry_end = w.at;
			out->value = m.value;
			out->value_len = m.value_len;
			return 1;
		}
	}
	return 0;
}

drape_status vdb_unseal(const unsigned char *bytes, size_t size,
                        const char *path, const vdb_layout *layout,
                        vdb_grid_span *grids, int max, int *count,
                        drape_error *err)
{
	*count = 0;
	const vdb_layout l = *layout;
	if (!l.checksum_at || !l.offsets_at)
		return err_fail_at(
		    err, DRAPE_E_INPUT, path, 0, 0,
		    "no Drape checksum: the file was written by an older drape "
		    "or rewritten by another program; write it again with "
		    "drape bake (or drape solve)");
	uint64_t stored;
	if (!parse_hex64(bytes + l.checksum_at, &stored) ||
	    stored != file_checksum(bytes, size, l.checksum_at))
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "the file is damaged: its checksum does not "
		                   "match its content (cut short, or changed "
		                   "since it was written); write it again with "
		                   "drape bake (or drape solve)");
	if (l.grid_count > max ||
	    l.offsets_len != (size_t)l.grid_count * (VDB_SEAL_DIGITS + 1) -
	                         (l.grid_count > 0))
		return damaged(err, path,
		               "the grid offsets disagree with the "
		               "grid count",
		               l.offsets_at);
	size_t next = l.grids_at + 4;
	for (int k = 0; k < l.grid_count; k++) {
		const unsigned char *hex =
		    bytes + l.offsets_at + (size_t)k * (VDB_SEAL_DIGITS + 1);
		uint64_t at = 0;
		if (!parse_hex64(hex, &at) || (k == 0 && at != next) ||
		    at < next || !read_descriptor(bytes, size, at, &grids[k]))
			return damaged(err, path,
			               "a grid descriptor is not "
			               "where the file says",
			               (size_t)at);
		next = at + 1;
	}
	*count = l.grid_count;
	return DRAPE_OK;
}

/* The first descriptor named name of type type at or after from; 0 when
 * none. */
static size_t find_descriptor(const unsigned char *bytes, size_t size,
                              size_t from, const char *name, const char *type)
{
	const size_t nl = strlen(name), tl = strlen(type);
	for (size_t at = from; at + 12 + nl + tl <= size; at++) {
		vdb_grid_span g;
		if (bytes[at] == (unsigned char)nl &&
		    read_descriptor(bytes, size, at, &g) &&
		    is(g.name, g.name_len, name) &&
		    is(g.type, g.type_len, type))
			return at;
	}
	return 0;
}

drape_status vdb_seal(unsigned char *bytes, size_t size,
                      const char *const *names, const char *const *types,
                      int count, drape_error *err)
{
	vdb_layout l;
	drape_status st = vdb_walk(bytes, size, NULL, &l, err);
	if (st)
		return st;
	if (!l.checksum_at || !l.offsets_at || l.grid_count != count ||
	    l.offsets_len !=
	        (size_t)count * (VDB_SEAL_DIGITS + 1) - (count > 0))
		return err_fail(err, DRAPE_E_INTERNAL,
		                "the file to seal lacks its placeholders");
	size_t at = l.grids_at + 4;
	for (int k = 0; k < count; k++) {
		size_t found =
		    find_descriptor(bytes, size, at, names[k], types[k]);
		if (!found || (k == 0 && found != at))
			return err_fail(err, DRAPE_E_INTERNAL,
			                "grid '%s' not found to seal",
			                names[k]);
		write_hex64(bytes + l.offsets_at +
		                (size_t)k * (VDB_SEAL_DIGITS + 1),
		            (uint64_t)found);
		at = found + 1;
	}
	/* the UUID from everything after it, the checksum still zeros */
	const uint64_t h1 =
	    hash_block_lanes(bytes + UUID_AT + 36, size - UUID_AT - 36);
	const uint64_t h2 = hash_mix64(h1);
	char uuid[37];
	snprintf(uuid, sizeof uuid, "%08x-%04x-4%03x-8%03x-%012llx",
	         (unsigned)(h1 >> 32), (unsigned)(h1 >> 16 & 0xffff),
	         (unsigned)(h1 & 0xfff), (unsigned)(h2 >> 52 & 0xfff),
	         (unsigned long long)(h2 & 0xffffffffffffull));
	memcpy(bytes + UUID_AT, uuid, 36);
	write_hex64(bytes + l.checksum_at,
	            file_checksum(bytes, size, l.checksum_at));
	return DRAPE_OK;
}

int vdb_stamp_checksum(unsigned char *bytes, size_t size)
{
	vdb_layout l;
	if (vdb_walk(bytes, size, NULL, &l, NULL) || !l.checksum_at)
		return 0;
	write_hex64(bytes + l.checksum_at,
	            file_checksum(bytes, size, l.checksum_at));
	return 1;
}
