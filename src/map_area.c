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

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

static void cross3(const float a[3], const float b[3], float o[3])
{
	o[0] = a[1] * b[2] - a[2] * b[1];
	o[1] = a[2] * b[0] - a[0] * b[2];
	o[2] = a[0] * b[1] - a[1] * b[0];
}

static float dot3(const float a[3], const float b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Two unit tangents at unit normal n. */
static void tangents(const float n[3], float t1[3], float t2[3])
{
	float ax[3] = {0, 0, 0};
	int k = fabsf(n[0]) < fabsf(n[1]) ? (fabsf(n[0]) < fabsf(n[2]) ? 0 : 2)
	                                  : (fabsf(n[1]) < fabsf(n[2]) ? 1 : 2);
	ax[k] = 1;
	cross3(n, ax, t1);
	float l = sqrtf(dot3(t1, t1));
	for (int a = 0; a < 3; a++)
		t1[a] /= l;
	cross3(n, t1, t2);
}

/* The determinant at bake point i, or NAN where it cannot be measured
 * (the map does not reach it, or a step leaves the band). */
static double det_at(const drape_map *m, size_t i)
{
	const struct drape_bake *b = m->bake;
	const float y0[3] = {b->px[i], b->py[i], b->pz[i]};
	if (!drape_map_reaches(m, y0))
		return NAN;
	float n[3] = {b->nx[i], b->ny[i], b->nz[i]};
	float len = sqrtf(dot3(n, n));
	if (!(len > 0))
		return NAN;
	for (int a = 0; a < 3; a++)
		n[a] /= len;
	float t1[3], t2[3], e = 0.25f * (float)b->grid.voxel_size;
	tangents(n, t1, t2);
	float y1[3], y2[3], p1[3], p2[3];
	for (int a = 0; a < 3; a++) {
		p1[a] = y0[a] + e * t1[a];
		p2[a] = y0[a] + e * t2[a];
	}
	if (!grid_project(&b->grid, p1, y1) || !grid_project(&b->grid, p2, y2))
		return NAN;
	/* a step that the surface turned (a crease within a quarter voxel)
	 * measures the crease, not the map: left out */
	float o1[3] = {y1[0] - p1[0], y1[1] - p1[1], y1[2] - p1[2]},
	      o2[3] = {y2[0] - p2[0], y2[1] - p2[1], y2[2] - p2[2]};
	if (dot3(o1, o1) > 0.04f * e * e || dot3(o2, o2) > 0.04f * e * e)
		return NAN;
	float x0[3], x1[3], x2[3], q[4];
	int moved = drape_map_eval(m, y0, x0, q);
	drape_map_eval(m, y1, x1, NULL);
	drape_map_eval(m, y2, x2, NULL);
	if (!moved)
		return NAN;
	float dy1[3], dy2[3], dx1[3], dx2[3], cy[3], cx[3], nx[3];
	for (int a = 0; a < 3; a++) {
		dy1[a] = y1[a] - y0[a];
		dy2[a] = y2[a] - y0[a];
		dx1[a] = x1[a] - x0[a];
		dx2[a] = x2[a] - x0[a];
	}
	cross3(dy1, dy2, cy);
	cross3(dx1, dx2, cx);
	quat_rotate(q, n, nx);
	double area = dot3(cy, n);
	if (!(area > 0))
		return NAN;
	return dot3(cx, nx) / area;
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
