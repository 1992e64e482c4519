/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Rotations: quaternions, and the rotational part of a 3x3 matrix by the
 * iterative method of Müller et al. 2016 ("A robust method to extract the
 * rotational part of deformations").  It maximises tr(R^T A) over proper
 * rotations, so it also handles the rank-2 covariance of points that lie
 * in a plane, where the polar decomposition is not unique.
 */
#ifndef DRAPE_ROTATION_H
#define DRAPE_ROTATION_H

#include <math.h>

/* q = (x, y, z, w); identity (0, 0, 0, 1). */
static inline void quat_to_matrix(const float q[4], float m[9])
{
	float x = q[0], y = q[1], z = q[2], w = q[3];
	/* row-major: m[3*r + c] */
	m[0] = 1 - 2 * (y * y + z * z);
	m[1] = 2 * (x * y - z * w);
	m[2] = 2 * (x * z + y * w);
	m[3] = 2 * (x * y + z * w);
	m[4] = 1 - 2 * (x * x + z * z);
	m[5] = 2 * (y * z - x * w);
	m[6] = 2 * (x * z - y * w);
	m[7] = 2 * (y * z + x * w);
	m[8] = 1 - 2 * (x * x + y * y);
}

/*
 * Refines q towards the rotation of A (row-major), starting from q (a warm
 * start converges in a few steps).  Returns the number of steps taken.
 */
static inline int quat_extract_rotation(const float a[9], float q[4],
                                        int max_iter)
{
	int it;
	for (it = 0; it < max_iter; it++) {
		float r[9];
		quat_to_matrix(q, r);
		/* columns r_c = (r[c], r[3+c], r[6+c]), same for a */
		float ox = 0, oy = 0, oz = 0, dot = 0;
		for (int c = 0; c < 3; c++) {
			float rx = r[c], ry = r[3 + c], rz = r[6 + c];
			float ax = a[c], ay = a[3 + c], az = a[6 + c];
			ox += ry * az - rz * ay;
			oy += rz * ax - rx * az;
			oz += rx * ay - ry * ax;
			dot += rx * ax + ry * ay + rz * az;
		}
		float s = 1.0f / (fabsf(dot) + 1e-20f);
		ox *= s;
		oy *= s;
		oz *= s;
		float angle = sqrtf(ox * ox + oy * oy + oz * oz);
		if (angle < 1e-6f)
			break;
		float h = 0.5f * angle, sh = sinf(h) / angle;
		float dx = ox * sh, dy = oy * sh, dz = oz * sh, dw = cosf(h);
		/* q = dq * q */
		float nx = dw * q[0] + dx * q[3] + dy * q[2] - dz * q[1];
		float ny = dw * q[1] - dx * q[2] + dy * q[3] + dz * q[0];
		float nz = dw * q[2] + dx * q[1] - dy * q[0] + dz * q[3];
		float nw = dw * q[3] - dx * q[0] - dy * q[1] - dz * q[2];
		float inv = 1.0f / sqrtf(nx * nx + ny * ny + nz * nz + nw * nw);
		q[0] = nx * inv;
		q[1] = ny * inv;
		q[2] = nz * inv;
		q[3] = nw * inv;
	}
	return it;
}

/* v' = R v for the rotation of q. */
static inline void quat_rotate(const float q[4], const float v[3], float o[3])
{
	float m[9];
	quat_to_matrix(q, m);
	o[0] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
	o[1] = m[3] * v[0] + m[4] * v[1] + m[5] * v[2];
	o[2] = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
}

#endif
