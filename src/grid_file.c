/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The packed grid as a bake file keeps it: the bricks' codes and residuals,
 * rearranged so that what repeats lies together, then compressed with
 * zstd in pieces that threads pack and unpack at once.  Origins and masks are
 * not here: the file's mask grid holds them, in the order the bricks are
 * written.
 *
 * Before compression, for B bricks:
 *   B bytes       1 where the brick's residuals take 16 bits
 *   13 planes     model[0..11] and unit, each the B floats' four byte
 *                 planes in turn (bits as IEEE-754, low byte first)
 *   the residuals brick after brick: per axis, the differences of
 *                 consecutive voxels' steps (the first from 0), modulo
 *                 256; a 16-bit brick the differences' low bytes, then
 *                 their high bytes.  The residuals of a smooth surface vary
 *                 slowly from voxel to voxel, so the differences are small.
 * The stored form: "DRPG", the layout version, B, the size before
 * compression and the piece count (little-endian uint32, uint32, uint64,
 * uint64, uint32), each piece's compressed size (uint32), then the pieces:
 * the bytes cut every GRID_FILE_PIECE bytes, each compressed alone (a zstd
 * frame, level ZSTD_LEVEL).  The same grid gives the same bytes for any
 * thread count.
 */
#include "grid.h"

#include "error_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#define GRID_FILE_LAYOUT 1
#define GRID_FILE_PIECE (1u << 20)
#define HEADER_BYTES 28
#define ZSTD_LEVEL                                                             \
	9 /* 20.3 MB for the elephant at 1024; 19 gave 19.7 in 3x the time */
#define MODEL_PLANES 13 /* model[12] and unit */
/* a code's numbers as read are within this: offsets stay finite */
#define CODE_LIMIT 1e6f

static void put32(uint8_t *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}

static void put64(uint8_t *p, uint64_t v)
{
	for (int i = 0; i < 8; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}

static uint32_t get32(const uint8_t *p)
{
	uint32_t v = 0;
	for (int i = 0; i < 4; i++)
		v |= (uint32_t)p[i] << (8 * i);
	return v;
}

static uint64_t get64(const uint8_t *p)
{
	uint64_t v = 0;
	for (int i = 0; i < 8; i++)
		v |= (uint64_t)p[i] << (8 * i);
	return v;
}

/* Piece p's length of the raw_size bytes before compression. */
static size_t piece_len(size_t raw_size, size_t p)
{
	const size_t from = p * GRID_FILE_PIECE;
	return raw_size - from < GRID_FILE_PIECE ? raw_size - from
	                                         : GRID_FILE_PIECE;
}

static size_t brick_active(const offset_grid *g, size_t b)
{
	size_t n = 0;
	for (unsigned w = 0; w < 8; w++)
		n += grid_popcount64(g->mask[8 * b + w]);
	return n;
}

static int brick_wide(const grid_code *c)
{
	return (c->start & GRID_WIDE_START) != 0;
}

/*
 * Between a brick's residuals as the grid keeps them (`held`: 3 steps a
 * voxel, 8 or 16 bits each) and as a file stores them (`stored`: per axis,
 * each voxel's step less the one before, modulo 2^8 or 2^16, the 16-bit
 * ones as low bytes then high bytes); `to_file` says which way.  (Predicting
 * each step from its neighbours in x, y and z as well left 5.6 bits of
 * entropy a byte rather than 6.6, yet the compressed file came out no
 * smaller, and reading took 0.1 s longer.)
 */
static void convert_residuals(size_t n, int wide, uint8_t *held,
                              uint8_t *stored, int to_file)
{
	for (int a = 0; a < 3; a++) {
		uint8_t *lo = stored + (wide ? 2 : 1) * (size_t)a * n,
		        *hi = lo + n;
		if (!wide && to_file) {
			uint8_t prev = 0;
			for (size_t r = 0; r < n; r++) {
				lo[r] = (uint8_t)(held[3 * r + a] - prev);
				prev = held[3 * r + a];
			}
		} else if (!wide) {
			uint8_t sum = 0;
			for (size_t r = 0; r < n; r++) {
				sum = (uint8_t)(sum + lo[r]);
				held[3 * r + a] = sum;
			}
		} else if (to_file) {
			uint16_t prev = 0;
			for (size_t r = 0; r < n; r++) {
				uint16_t w;
				memcpy(&w, held + 6 * r + 2 * a, sizeof w);
				const uint16_t e = (uint16_t)(w - prev);
				lo[r] = (uint8_t)e;
				hi[r] = (uint8_t)(e >> 8);
				prev = w;
			}
		} else {
			uint16_t sum = 0;
			for (size_t r = 0; r < n; r++) {
				sum = (uint16_t)(sum + (lo[r] | hi[r] << 8));
				memcpy(held + 6 * r + 2 * a, &sum, sizeof sum);
			}
		}
	}
}

static float code_number(const grid_code *c, int k)
{
	return k < 12 ? c->model[k] : c->unit;
}

drape_status grid_encode(const offset_grid *g, const uint32_t *order,
                         uint8_t **bytes, size_t *size, drape_error *err)
{
	*bytes = NULL;
	*size = 0;
	const size_t nb = g->brick_count;
	/* the residuals keep their size */
	const size_t raw_size = nb * (1 + 4 * MODEL_PLANES) + g->data_bytes;
	uint8_t *raw = malloc(raw_size ? raw_size : 1);
	const size_t pieces =
	    (raw_size + GRID_FILE_PIECE - 1) / GRID_FILE_PIECE;
	const size_t bound = ZSTD_compressBound(GRID_FILE_PIECE);
	uint8_t *packed = malloc(pieces ? pieces * bound : 1);
	size_t *packed_size = calloc(pieces ? pieces : 1, sizeof *packed_size);
	if (!raw || !packed || !packed_size) {
		free(raw);
		free(packed);
		free(packed_size);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory writing the grid");
	}
	uint8_t *at = raw + nb * (1 + 4 * MODEL_PLANES);
	for (size_t i = 0; i < nb; i++) {
		const size_t b = order ? order[i] : i;
		const grid_code *c = g->code + b;
		raw[i] = (uint8_t)brick_wide(c);
		for (int k = 0; k < MODEL_PLANES; k++) {
			uint32_t bits;
			float v = code_number(c, k);
			memcpy(&bits, &v, sizeof bits);
			for (int j = 0; j < 4; j++)
				raw[nb * (1 + 4 * k + j) + i] =
				    (uint8_t)(bits >> (8 * j));
		}
		const size_t n = brick_active(g, b);
		convert_residuals(n, brick_wide(c),
		                  g->data + (c->start & ~GRID_WIDE_START), at,
		                  1);
		at += n * (brick_wide(c) ? 6 : 3);
	}
	int failed = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(| : failed)
	for (size_t p = 0; p < pieces; p++) {
		packed_size[p] = ZSTD_compress(
		    packed + p * bound, bound, raw + p * GRID_FILE_PIECE,
		    piece_len(raw_size, p), ZSTD_LEVEL);
		failed |= ZSTD_isError(packed_size[p]) != 0;
	}
	free(raw);
	size_t total = HEADER_BYTES + 4 * pieces;
	for (size_t p = 0; p < pieces; p++)
		total += packed_size[p];
	uint8_t *out = failed ? NULL : malloc(total);
	if (!out) {
		free(packed);
		free(packed_size);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory writing the grid");
	}
	memcpy(out, "DRPG", 4);
	put32(out + 4, GRID_FILE_LAYOUT);
	put64(out + 8, nb);
	put64(out + 16, raw_size);
	put32(out + 24, (uint32_t)pieces);
	uint8_t *w = out + HEADER_BYTES + 4 * pieces;
	for (size_t p = 0; p < pieces; p++) {
		put32(out + HEADER_BYTES + 4 * p, (uint32_t)packed_size[p]);
		memcpy(w, packed + p * bound, packed_size[p]);
		w += packed_size[p];
	}
	free(packed);
	free(packed_size);
	*bytes = out;
	*size = total;
	return DRAPE_OK;
}

static drape_status damaged(drape_error *err, const char *what)
{
	return err_fail(err, DRAPE_E_INPUT,
	                "the packed closest points are damaged: %s", what);
}

/* Decompresses the pieces of bytes into raw (raw_size bytes). */
static drape_status unpack_pieces(const uint8_t *bytes, size_t size,
                                  size_t pieces, uint8_t *raw, size_t raw_size,
                                  drape_error *err)
{
	if (pieces != (raw_size + GRID_FILE_PIECE - 1) / GRID_FILE_PIECE ||
	    pieces > (size - HEADER_BYTES) / 4)
		return damaged(err, "wrong piece count");
	size_t *from = malloc((pieces + 1) * sizeof *from);
	if (!from)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory reading the grid");
	from[0] = HEADER_BYTES + 4 * pieces;
	for (size_t p = 0; p < pieces; p++)
		from[p + 1] = from[p] + get32(bytes + HEADER_BYTES + 4 * p);
	if (from[pieces] != size) {
		free(from);
		return damaged(err, "the pieces do not fill it");
	}
	int failed = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(| : failed)
	for (size_t p = 0; p < pieces; p++) {
		const size_t len = piece_len(raw_size, p);
		const size_t got =
		    ZSTD_decompress(raw + p * GRID_FILE_PIECE, len,
		                    bytes + from[p], from[p + 1] - from[p]);
		failed |= ZSTD_isError(got) || got != len;
	}
	free(from);
	return failed ? damaged(err, "a piece does not decompress") : DRAPE_OK;
}

drape_status grid_decode(offset_grid *g, const uint8_t *bytes, size_t size,
                         drape_error *err)
{
	const size_t nb = g->brick_count;
	if (size < HEADER_BYTES || memcmp(bytes, "DRPG", 4))
		return damaged(err, "no header");
	if (get32(bytes + 4) != GRID_FILE_LAYOUT)
		return err_fail(err, DRAPE_E_INPUT,
		                "packed closest points of layout %u, this "
		                "drape reads %u; bake again",
		                (unsigned)get32(bytes + 4), GRID_FILE_LAYOUT);
	if (get64(bytes + 8) != nb)
		return damaged(err, "its brick count is not the band's");
	drape_status st = grid_pack_begin(g, err);
	if (st)
		return st;
	size_t data_bytes = 0;
	/* the size before compression follows from the masks and the wide
	 * flags, known only once unpacked: bound it by the widest first */
	const size_t head = nb * (1 + 4 * MODEL_PLANES);
	const uint64_t raw_size = get64(bytes + 16);
	if (raw_size < head || raw_size - head > 6 * g->active_count)
		return damaged(err, "wrong size");
	uint8_t *raw = malloc(raw_size ? raw_size : 1);
	if (!raw)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory reading the grid");
	st = unpack_pieces(bytes, size, get32(bytes + 24), raw, raw_size, err);
	for (size_t b = 0; !st && b < nb; b++) {
		grid_code *c = g->code + b;
		if (raw[b] > 1) {
			st =
			    damaged(err, "a brick's width is neither 8 nor 16");
			break;
		}
		for (int k = 0; k < MODEL_PLANES; k++) {
			uint32_t bits = 0;
			for (int j = 0; j < 4; j++)
				bits |= (uint32_t)raw[nb * (1 + 4 * k + j) + b]
				        << (8 * j);
			float v;
			memcpy(&v, &bits, sizeof v);
			if (!(fabsf(v) <= CODE_LIMIT) || (k == 12 && !(v > 0)))
				st = damaged(err,
				             "a brick's fit is out of range");
			if (k < 12)
				c->model[k] = v;
			else
				c->unit = v;
		}
		c->start =
		    (uint32_t)data_bytes | (raw[b] ? GRID_WIDE_START : 0);
		data_bytes += brick_active(g, b) * (raw[b] ? 6 : 3);
	}
	if (!st && head + data_bytes != raw_size)
		st = damaged(err, "its size is not its bricks'");
	if (st) {
		free(raw);
		return st;
	}
	/* a brick's residuals sit at the same offset as in the grid, past
	 * the codes */
#pragma omp parallel for schedule(static)
	for (size_t b = 0; b < nb; b++) {
		const grid_code *c = g->code + b;
		const size_t at = c->start & ~GRID_WIDE_START;
		convert_residuals(brick_active(g, b), brick_wide(c),
		                  g->data + at, raw + head + at, 0);
	}
	free(raw);
	g->data_bytes = data_bytes;
	grid_pack_end(g);
	return DRAPE_OK;
}
