/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The scene's triangle soup as the readers build it, one file at a time:
 * vertices checked for NaN, polygons fan-triangulated with their indices
 * checked, degenerate triangles left out and counted.
 */
#include "mesh.h"

#include "error_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void mesh_init(mesh *m)
{
	memset(m, 0, sizeof *m);
}

void mesh_free(mesh *m)
{
	free(m->xyz);
	free(m->tri);
	free(m->object);
	free(m->open_edges);
	free(m->open_vertex);
	mesh_init(m);
}

static int grow(void **p, size_t *capacity, size_t need, size_t elem)
{
	if (need <= *capacity)
		return 0;
	size_t cap = *capacity ? *capacity : 1024;
	while (cap < need) {
		if (cap > SIZE_MAX / 2 / elem)
			return -1;
		cap *= 2;
	}
	void *q = realloc(*p, cap * elem);
	if (!q)
		return -1;
	*p = q;
	*capacity = cap;
	return 0;
}

drape_status mesh_add_vertex(mesh_source *src, double x, double y, double z,
                             int line, drape_error *err)
{
	mesh *m = src->m;
	if (!isfinite(x) || !isfinite(y) || !isfinite(z))
		return err_fail_at(err, DRAPE_E_INPUT, src->path, line, 0,
		                   "vertex %zu has a NaN or infinite "
		                   "coordinate",
		                   m->vertex_count - src->first_vertex + 1);
	if (m->vertex_count >= UINT32_MAX)
		return err_fail_at(err, DRAPE_E_INPUT, src->path, line, 0,
		                   "more than 2^32 vertices");
	if (grow((void **)&m->xyz, &m->vertex_capacity, m->vertex_count + 1,
	         3 * sizeof(double)))
		return err_fail(err, DRAPE_E_NOMEM, "out of memory reading %s",
		                src->path);
	double *v = m->xyz + 3 * m->vertex_count++;
	v[0] = x;
	v[1] = y;
	v[2] = z;
	return DRAPE_OK;
}

int mesh_triangle_degenerate(const double *a, const double *b, const double *c)
{
	double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
	double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
	double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
	               u[0] * v[1] - u[1] * v[0]};
	return n[0] == 0 && n[1] == 0 && n[2] == 0;
}

drape_status mesh_add_polygon(mesh_source *src, const uint32_t *idx, size_t n,
                              int line, drape_error *err)
{
	mesh *m = src->m;
	size_t nv = m->vertex_count - src->first_vertex;
	src->faces++;
	if (n < 3)
		return err_fail_at(err, DRAPE_E_INPUT, src->path, line, 0,
		                   "face %zu has %zu vertices, at least 3 are "
		                   "needed",
		                   src->faces, n);
	for (size_t i = 0; i < n; i++)
		if (idx[i] >= nv)
			return err_fail_at(
			    err, DRAPE_E_INPUT, src->path, line, 0,
			    "face %zu refers to a vertex beyond the %zu "
			    "vertices read",
			    src->faces, nv);
	if (grow((void **)&m->tri, &m->triangle_capacity,
	         m->triangle_count + n - 2, 3 * sizeof(uint32_t)))
		return err_fail(err, DRAPE_E_NOMEM, "out of memory reading %s",
		                src->path);
	/* object[] shares tri's capacity; keep both arrays the same size. */
	void *o = realloc(m->object, m->triangle_capacity * sizeof(uint32_t));
	if (!o)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory reading %s",
		                src->path);
	m->object = o;
	uint32_t base = (uint32_t)src->first_vertex;
	for (size_t k = 1; k + 1 < n; k++) {
		uint32_t a = base + idx[0], b = base + idx[k],
		         c = base + idx[k + 1];
		if (a == b || b == c || a == c ||
		    mesh_triangle_degenerate(m->xyz + 3 * a, m->xyz + 3 * b,
		                             m->xyz + 3 * c)) {
			m->degenerate++;
			continue;
		}
		uint32_t *t = m->tri + 3 * m->triangle_count;
		t[0] = a;
		t[1] = b;
		t[2] = c;
		m->object[m->triangle_count++] = src->object;
	}
	return DRAPE_OK;
}
