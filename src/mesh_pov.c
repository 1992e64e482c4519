/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A mesh as a POV-Ray mesh2 { }, read by the same reader as the bake so
 * that the scene renders the geometry that was baked.
 *
 * Normals are per corner: the area-weighted mean of the normals of the
 * faces around the corner's position that bend away from the corner's
 * own face by less than the crease angle.  Box edges stay sharp, scanned
 * rocks shade smooth.  Vertices are welded by exact position for this
 * (STL repeats them), never moved.
 */
#include "drape.h"

#include "error_internal.h"
#include "mesh.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void drape_mesh_pov_options_init(drape_mesh_pov_options *opt)
{
	opt->name = NULL;
	opt->crease_degrees = 30.0;
}

/* room.obj -> room_mesh; anything but letters, digits and _ becomes _. */
static void name_from_path(const char *path, char *out, size_t size)
{
	const char *base = strrchr(path, '/');
	base = base ? base + 1 : path;
	size_t n = 0;
	if (!isalpha((unsigned char)base[0]) && size > 1)
		out[n++] = 'm';
	for (const char *c = base; *c && *c != '.' && n + 6 < size; c++)
		out[n++] = (isalnum((unsigned char)*c) || *c == '_') ? *c : '_';
	snprintf(out + n, size - n, "_mesh");
}

static int valid_name(const char *s)
{
	if (!isalpha((unsigned char)s[0]))
		return 0;
	for (; *s; s++)
		if (!isalnum((unsigned char)*s) && *s != '_')
			return 0;
	return 1;
}

static double length3(const double v[3])
{
	return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* The corner normals, 3 per triangle, unit length. */
static double *corner_normals(const mesh *m, double crease_degrees)
{
	size_t nv = m->vertex_count, nt = m->triangle_count;
	uint32_t *canon = mesh_weld(m);
	double *face = malloc((3 * nt + 1) * sizeof *face);
	double *out = malloc((9 * nt + 1) * sizeof *out);
	uint32_t *first = calloc(nv + 1, sizeof *first);
	uint32_t *around = malloc((3 * nt + 1) * sizeof *around);
	uint32_t *fill = malloc((nv + 1) * sizeof *fill);
	if (!canon || !face || !out || !first || !around || !fill) {
		free(out);
		out = NULL;
		goto done;
	}
	/* the faces around each welded vertex, as one compressed list */
	for (size_t t = 0; t < nt; t++)
		for (int k = 0; k < 3; k++)
			first[canon[m->tri[3 * t + k]] + 1]++;
	for (size_t v = 0; v < nv; v++)
		first[v + 1] += first[v];
	memcpy(fill, first, (nv + 1) * sizeof *fill);
	for (size_t t = 0; t < nt; t++) {
		mesh_triangle_cross(m, t, face + 3 * t);
		for (int k = 0; k < 3; k++)
			around[fill[canon[m->tri[3 * t + k]]]++] = (uint32_t)t;
	}

	double cos_crease =
	    cos(crease_degrees * (3.14159265358979323846 / 180.0));
	for (size_t t = 0; t < nt; t++) {
		const double *own = face + 3 * t;
		double own_len = length3(own);
		for (int k = 0; k < 3; k++) {
			uint32_t v = canon[m->tri[3 * t + k]];
			double sum[3] = {0, 0, 0};
			for (uint32_t i = first[v]; i < first[v + 1]; i++) {
				const double *f = face + 3 * around[i];
				double c = (f[0] * own[0] + f[1] * own[1] +
				            f[2] * own[2]) /
				           (length3(f) * own_len);
				if (around[i] == t || c >= cos_crease)
					for (int a = 0; a < 3; a++)
						sum[a] += f[a];
			}
			double len = length3(sum);
			if (!(len > 0)) { /* faces that cancel (crease 180) */
				memcpy(sum, own, sizeof sum);
				len = own_len;
			}
			double *n = out + 9 * t + 3 * k;
			for (int a = 0; a < 3; a++)
				n[a] = sum[a] / len;
		}
	}
done:
	free(canon);
	free(face);
	free(first);
	free(around);
	free(fill);
	return out;
}

drape_status drape_mesh_pov(const char *path, const drape_mesh_pov_options *opt,
                            char **text, size_t *size, drape_error *err)
{
	drape_error_clear(err);
	drape_mesh_pov_options defaults;
	if (!opt) {
		drape_mesh_pov_options_init(&defaults);
		opt = &defaults;
	}
	if (!path || !text || !size)
		return err_fail(err, DRAPE_E_INVALID, "drape_mesh_pov: NULL");
	char name[128];
	if (opt->name) {
		if (!valid_name(opt->name) || strlen(opt->name) >= sizeof name)
			return err_fail(
			    err, DRAPE_E_INPUT,
			    "'%s' is not a POV-Ray identifier "
			    "(letters, digits and _, a letter first)",
			    opt->name);
		snprintf(name, sizeof name, "%s", opt->name);
	} else
		name_from_path(path, name, sizeof name);
	if (!(opt->crease_degrees >= 0 && opt->crease_degrees <= 180))
		return err_fail(err, DRAPE_E_INPUT,
		                "the crease angle must be within 0..180 "
		                "degrees");

	mesh m;
	mesh_init(&m);
	mesh_file_stats stats;
	drape_status st = mesh_read_file(&m, path, 0, &stats, err);
	if (st) {
		mesh_free(&m);
		return st;
	}
	if (m.triangle_count == 0) {
		mesh_free(&m);
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "the mesh has no triangles");
	}
	double *normals = corner_normals(&m, opt->crease_degrees);
	char *buf = NULL;
	size_t len = 0;
	FILE *f = normals ? open_memstream(&buf, &len) : NULL;
	if (!f) {
		free(normals);
		mesh_free(&m);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	size_t nv = m.vertex_count, nt = m.triangle_count;
	const char *base = strrchr(path, '/');
	fprintf(
	    f,
	    "// %s: %zu vertices, %zu triangles, written by drape mesh2pov\n"
	    "// (normals per corner, crease angle %g degrees)\n"
	    "#declare %s = mesh2 {\n  vertex_vectors { %zu",
	    base ? base + 1 : path, nv, nt, opt->crease_degrees, name, nv);
	/* %.17g: POV-Ray reads the same doubles the bake read */
	for (size_t v = 0; v < nv; v++)
		fprintf(f, ",\n    <%.17g, %.17g, %.17g>", m.xyz[3 * v],
		        m.xyz[3 * v + 1], m.xyz[3 * v + 2]);
	fprintf(f, "\n  }\n  normal_vectors { %zu", 3 * nt);
	for (size_t i = 0; i < 3 * nt; i++)
		fprintf(f, ",\n    <%.9g, %.9g, %.9g>", normals[3 * i],
		        normals[3 * i + 1], normals[3 * i + 2]);
	fprintf(f, "\n  }\n  face_indices { %zu", nt);
	for (size_t t = 0; t < nt; t++)
		fprintf(f, ",\n    <%u, %u, %u>", m.tri[3 * t],
		        m.tri[3 * t + 1], m.tri[3 * t + 2]);
	fprintf(f, "\n  }\n  normal_indices { %zu", nt);
	for (size_t t = 0; t < nt; t++)
		fprintf(f, ",\n    <%zu, %zu, %zu>", 3 * t, 3 * t + 1,
		        3 * t + 2);
	fprintf(f, "\n  }\n}\n");
	int bad = ferror(f);
	fclose(f);
	free(normals);
	mesh_free(&m);
	if (bad) {
		free(buf);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	}
	*text = buf;
	*size = len;
	return DRAPE_OK;
}
