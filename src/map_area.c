/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * How the inverse map changes area on the surface: the measure behind
 * `drape solve`'s fold report.  At each of the bake's deformation points
 * that the map reaches (blue noise on the surface, so counts of them are
 * shares of area) the map's Jacobian on the surface, from queries a
 * quarter voxel apart along two tangents: its determinant is the rest area
 * that a unit of edited area takes its signal from, and a determinant of 0
 * or less is a fold (the signal mirrored or collapsed there).  Samples
 * within a quarter voxel of a sharp crease are left out: a step across it
 * measures the crease.
 */
#include "drape.h"

#include "bake_internal.h"
#include "error_internal.h"
#include "grid.h"
#include "map_internal.h"
#include "rotation.h"
#include "solver_internal.h"
#include "vec3.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

/* Two unit tangents at unit normal n. */
static void tangents(const double n[3], double t1[3], double t2[3])
{
	double ax[3] = {0, 0, 0};
	int k = fabs(n[0]) < fabs(n[1]) ? (fabs(n[0]) < fabs(n[2]) ? 0 : 2)
	                                : (fabs(n[1]) < fabs(n[2]) ? 1 : 2);
	ax[k] = 1;
	vec3_cross(n, ax, t1);
	vec3_normalize(t1);
	vec3_cross(n, t1, t2);
}

/* b - a, the map's float points as a double vector. */
static void diff3(const float a[3], const float b[3], double o[3])
{
	for (int k = 0; k < 3; k++)
		o[k] = (double)b[k] - a[k];
}

/* The determinant at bake point i, or NAN where it cannot be measured
 * (the map does not reach it, or a step leaves the band). */
static double det_at(const drape_map *m, size_t i)
{
	const struct drape_bake *b = m->bake;
	const float y0[3] = {b->px[i], b->py[i], b->pz[i]};
	float x0[3], q[4];
	if (!drape_map_reaches(m, y0) || !drape_map_eval(m, y0, x0, q))
		return NAN;
	double n[3] = {b->nx[i], b->ny[i], b->nz[i]}, t1[3], t2[3];
	if (!vec3_normalize(n))
		return NAN;
	double e = 0.25 * b->grid.voxel_size;
	tangents(n, t1, t2);
	float y1[3], y2[3], p1[3], p2[3];
	for (int a = 0; a < 3; a++) {
		p1[a] = (float)(y0[a] + e * t1[a]);
		p2[a] = (float)(y0[a] + e * t2[a]);
	}
	if (!grid_project(&b->grid, p1, y1) || !grid_project(&b->grid, p2, y2))
		return NAN;
	/* a step that the surface turned (a crease within a quarter voxel)
	 * measures the crease, not the map: left out */
	double o1[3], o2[3];
	diff3(p1, y1, o1);
	diff3(p2, y2, o2);
	if (vec3_dot(o1, o1) > 0.04 * e * e || vec3_dot(o2, o2) > 0.04 * e * e)
		return NAN;
	float x1[3], x2[3];
	drape_map_eval(m, y1, x1, NULL);
	drape_map_eval(m, y2, x2, NULL);
	double dy1[3], dy2[3], dx1[3], dx2[3], cy[3], cx[3];
	diff3(y0, y1, dy1);
	diff3(y0, y2, dy2);
	diff3(x0, x1, dx1);
	diff3(x0, x2, dx2);
	vec3_cross(dy1, dy2, cy);
	vec3_cross(dx1, dx2, cx);
	/* the normal at x: the map's rotation turns the one at y there */
	const float nf[3] = {(float)n[0], (float)n[1], (float)n[2]};
	float nxf[3];
	quat_rotate(q, nf, nxf);
	const double nx[3] = {nxf[0], nxf[1], nxf[2]};
	double area = vec3_dot(cy, n);
	if (!(area > 0))
		return NAN;
	return vec3_dot(cx, nx) / area;
}

drape_status drape_map_area_report(const drape_map *m, int threads,
                                   drape_map_area *out, drape_error *err)
{
	drape_error_clear(err);
	if (!m || !out)
		return err_fail(err, DRAPE_E_INVALID, "no map");
	memset(out, 0, sizeof *out);
	size_t n = m->bake->point_count;
	double *det = malloc((n ? n : 1) * sizeof *det);
	if (!det)
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory for the map's area report (%zu "
		                "points)",
		                n);
	int nt = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 256) num_threads(nt)
	for (size_t i = 0; i < n; i++)
		det[i] = det_at(m, i);
	/* in point order: the same sums for any thread count */
	double sum = 0;
	out->det_min = INFINITY;
	out->det_max = -INFINITY;
	for (size_t i = 0; i < n; i++) {
		double d = det[i];
		if (isnan(d))
			continue;
		out->samples++;
		out->det_min = d < out->det_min ? d : out->det_min;
		out->det_max = d > out->det_max ? d : out->det_max;
		if (!(d > 0)) {
			out->folded++;
			continue;
		}
		double change = (d > 1 ? d : 1 / d) - 1;
		sum += change;
		out->change_max =
		    change > out->change_max ? change : out->change_max;
	}
	/* the handles: where the map takes each constraint's target from,
	 * against its source (the points a solution adds, level -1) */
	const struct drape_solution *sol = m->solution;
	double hsum = 0;
	for (size_t i = sol->n; i < sol->count; i++) {
		const float y[3] = {sol->x[i], sol->y[i], sol->z[i]};
		float x[3];
		drape_map_eval(m, y, x, NULL);
		double d[3] = {x[0] - sol->rx[i], x[1] - sol->ry[i],
		               x[2] - sol->rz[i]};
		double e = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
		hsum += e;
		out->handle_max = e > out->handle_max ? e : out->handle_max;
		out->handles++;
	}
	out->handle_mean = out->handles ? hsum / (double)out->handles : 0;
	size_t unfolded = out->samples - out->folded;
	out->change_mean = unfolded ? sum / (double)unfolded : 0;
	if (!out->samples)
		out->det_min = out->det_max = 1;
	free(det);
	return DRAPE_OK;
}
