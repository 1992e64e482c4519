/* SPDX-License-Identifier: GPL-3.0-or-later */
/* libFuzzer target: the bake and solution readers (vdb/vdb_file.cpp behind
 * src/vdb_seal.c).  The first byte picks the reader and whether the
 * checksum is stamped again over the mutated bytes: without, the seal must
 * refuse every change; with, the mutation reaches OpenVDB's parser and
 * Drape's checks behind it, as a forged file would.  What reads must
 * write again and read back the same. */
#include "../../vdb/drape_vdb.h"
#include "bake_internal.h"
#include "solver_internal.h"
#include "vdb_seal.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void bake_round_trip(const unsigned char *bytes, size_t size)
{
	drape_error e;
	struct drape_bake *b = calloc(1, sizeof *b);
	if (dvdb_decode_bake(bytes, size, "fuzz", b, &e) == DRAPE_OK) {
		bake_set_identity(b);
		void *again = NULL;
		size_t again_size = 0;
		if (dvdb_encode_bake(b, 0, &again, &again_size, &e))
			abort();
		struct drape_bake *c = calloc(1, sizeof *c);
		if (dvdb_decode_bake(again, again_size, "fuzz-out", c, &e))
			abort();
		bake_set_identity(c);
		if (c->identity != b->identity)
			abort();
		drape_bake_free(c);
		free(again);
	}
	drape_bake_free(b);
}

static void solutions_round_trip(const unsigned char *bytes, size_t size)
{
	drape_error e;
	drape_solution **s = NULL;
	size_t n = 0;
	if (dvdb_decode_solutions(bytes, size, "fuzz", &s, &n, &e))
		return;
	void *again = NULL;
	size_t again_size = 0;
	if (dvdb_encode_solutions((const drape_solution *const *)s, n, &again,
	                          &again_size, &e))
		abort();
	drape_solution **t = NULL;
	size_t m = 0;
	if (dvdb_decode_solutions(again, again_size, "fuzz-out", &t, &m, &e) ||
	    m != n)
		abort();
	for (size_t k = 0; k < n; k++) {
		if (t[k]->count != s[k]->count ||
		    memcmp(t[k]->x, s[k]->x, s[k]->count * sizeof *s[k]->x))
			abort();
		drape_solution_free(s[k]);
		drape_solution_free(t[k]);
	}
	free(s);
	free(t);
	free(again);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	const int mode = data[0] & 3;
	unsigned char *copy = malloc(size);
	memcpy(copy, data + 1, size - 1);
	if (mode & 2)
		vdb_stamp_checksum(copy, size - 1);
	if (mode & 1)
		solutions_round_trip(copy, size - 1);
	else
		bake_round_trip(copy, size - 1);
	free(copy);
	return 0;
}
