/* SPDX-License-Identifier: GPL-3.0-or-later */
/* Open (boundary) edges: edges that only one triangle of an object uses.
 * Vertices are welded by exact position first, since STL and many OBJ
 * exporters repeat shared vertices. */
#include "mesh.h"

#include "error_internal.h"
#include "hash.h"

#include <stdlib.h>
#include <string.h>

static size_t table_size_for(size_t n)
{
	size_t s = 16;
	while (s < 2 * n)
		s *= 2;
	return s;
}

void mesh_triangle_cross(const mesh *m, size_t t, double out[3])
{
	const double *a = m->xyz + 3 * m->tri[3 * t];
	const double *b = m->xyz + 3 * m->tri[3 * t + 1];
	const double *c = m->xyz + 3 * m->tri[3 * t + 2];
	double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
	double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
	out[0] = u[1] * v[2] - u[2] * v[1];
	out[1] = u[2] * v[0] - u[0] * v[2];
	out[2] = u[0] * v[1] - u[1] * v[0];
}

uint32_t *mesh_weld(const mesh *m)
{
	size_t n = m->vertex_count, size = table_size_for(n);
	uint32_t *canon = malloc(n * sizeof *canon);
	uint32_t *slot = malloc(size * sizeof *slot);
	if (!canon || !slot) {
		free(canon);
		free(slot);
		return NULL;
	}
	memset(slot, 0xff, size * sizeof *slot);
	for (size_t i = 0; i < n; i++) {
		const double *p = m->xyz + 3 * i;
		/* +0.0 so that -0 and 0 weld together */
		double q[3] = {p[0] + 0.0, p[1] + 0.0, p[2] + 0.0};
		size_t h = (size_t)hash_fnv1a64(q, sizeof q) & (size - 1);
		for (;; h = (h + 1) & (size - 1)) {
			uint32_t s = slot[h];
			if (s == UINT32_MAX) {
				slot[h] = (uint32_t)i;
				canon[i] = (uint32_t)i;
				break;
			}
			const double *o = m->xyz + 3 * s;
			if (o[0] == q[0] && o[1] == q[1] && o[2] == q[2]) {
				canon[i] = s;
				break;
			}
		}
	}
	free(slot);
	return canon;
}

typedef struct edge_slot {
	uint32_t object, lo, hi, count;
} edge_slot;

drape_status mesh_find_open_edges(mesh *m, drape_error *err)
{
	size_t nt = m->triangle_count;
	free(m->open_edges);
	free(m->open_vertex);
	m->open_edges = calloc(nt ? nt : 1, 1);
	m->open_vertex = calloc(m->vertex_count ? m->vertex_count : 1, 1);
	uint32_t *canon = mesh_weld(m);
	size_t size = table_size_for(3 * nt);
	edge_slot *table = malloc(size * sizeof *table);
	if (!m->open_edges || !m->open_vertex || !canon || !table) {
		free(canon);
		free(table);
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory finding open edges");
	}
	for (size_t i = 0; i < size; i++)
		table[i].count = 0;

	/* Two passes: count every edge, then flag those counted once. */
	for (int pass = 0; pass < 2; pass++) {
		for (size_t t = 0; t < nt; t++) {
			for (int k = 0; k < 3; k++) {
				uint32_t a = canon[m->tri[3 * t + k]];
				uint32_t b = canon[m->tri[3 * t + (k + 1) % 3]];
				edge_slot key = {m->object[t], a < b ? a : b,
				                 a < b ? b : a, 0};
				uint64_t h64 = hash_mix64(
				    ((uint64_t)key.lo << 32 | key.hi) ^
				    hash_mix64(key.object));
				size_t h = (size_t)h64 & (size - 1);
				for (;; h = (h + 1) & (size - 1)) {
					edge_slot *s = &table[h];
					if (s->count == 0) {
						*s = key;
						s->count = 1;
						break;
					}
					if (s->object == key.object &&
					    s->lo == key.lo &&
					    s->hi == key.hi) {
						if (pass == 0)
							s->count++;
						break;
					}
				}
				if (pass == 1 && table[h].count == 1) {
					m->open_edges[t] |= (uint8_t)(1u << k);
					m->open_vertex[a] = m->open_vertex[b] =
					    1;
				}
			}
		}
	}
	/* the flags were set on welded ids; give them to every copy */
	for (size_t v = 0; v < m->vertex_count; v++)
		m->open_vertex[v] = m->open_vertex[canon[v]];
	free(canon);
	free(table);
	return DRAPE_OK;
}
