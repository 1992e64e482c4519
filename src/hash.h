/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Deterministic hashing and counter-based random numbers. */
#ifndef DRAPE_HASH_H
#define DRAPE_HASH_H

#include <stddef.h>
#include <stdint.h>

#define HASH_FNV1A64_START 0xcbf29ce484222325ull

/* FNV-1a 64 continued over more bytes: start from HASH_FNV1A64_START. */
static inline uint64_t hash_fnv1a64_update(uint64_t h, const void *data,
                                           size_t size)
{
	const unsigned char *p = (const unsigned char *)data;
	for (size_t i = 0; i < size; i++) {
		h ^= p[i];
		h *= 0x100000001b3ull;
	}
	return h;
}

static inline uint64_t hash_fnv1a64(const void *data, size_t size)
{
	return hash_fnv1a64_update(HASH_FNV1A64_START, data, size);
}

/* SplitMix64's finaliser: a good 64-bit mix, used as a counter-based
 * generator so that parallel sampling stays deterministic. */
static inline uint64_t hash_mix64(uint64_t x)
{
	x += 0x9e3779b97f4a7c15ull;
	x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
	x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
	return x ^ (x >> 31);
}

/* Random value in [0, 1) from a key. */
static inline double hash_unit(uint64_t key)
{
	return (double)(hash_mix64(key) >> 11) * 0x1.0p-53;
}

#endif
