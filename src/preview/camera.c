/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-preview's camera (camera.h). */
#include "camera.h"

#include "vec3.h"

#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846

/* The view's frame: forward f, right s, up t. */
static void frame_of(const double eye[3], const double at[3], double f[3], double s[3], double t[3])
{
	double u[3] = {0, 1, 0};
	for (int a = 0; a < 3; a++)
		f[a] = at[a] - eye[a];
	vec3_normalize(f);
	if (fabs(f[1]) > 0.99) {
		u[1] = 0;
		u[2] = 1;
	}
	/* POV-Ray's handedness: right = sky x direction */
	vec3_cross(u, f, s);
	vec3_normalize(s);
	vec3_cross(f, s, t);
}

void camera_look(const double eye[3], const double at[3], float m[16])
{
	double f[3], s[3], t[3];
	frame_of(eye, at, f, s, t);
	memset(m, 0, 16 * sizeof *m);
	for (int a = 0; a < 3; a++) {
		m[4 * a + 0] = (float)s[a];
		m[4 * a + 1] = (float)t[a];
		m[4 * a + 2] = (float)-f[a];
	}
	m[12] = (float)-vec3_dot(s, eye);
	m[13] = (float)-vec3_dot(t, eye);
	m[14] = (float)vec3_dot(f, eye);
	m[15] = 1;
}

void camera_perspective(double fovy, double aspect, double znear, double zfar, float m[16])
{
	double f = 1 / tan(fovy / 2);
	memset(m, 0, 16 * sizeof *m);
	m[0] = (float)(f / aspect);
	m[5] = (float)f;
	m[10] = (float)((zfar + znear) / (znear - zfar));
	m[11] = -1;
	m[14] = (float)(2 * zfar * znear / (znear - zfar));
}

void camera_multiply(const float a[16], const float b[16], float out[16])
{
	for (int c = 0; c < 4; c++)
		for (int r = 0; r < 4; r++) {
			float v = 0;
			for (int k = 0; k < 4; k++)
				v += a[4 * k + r] * b[4 * c + k];
			out[4 * c + r] = v;
		}
}

static double fovy_of(const camera *c)
{
	return 2 * atan(tan(c->hfov * PI / 360) * c->height / c->width);
}

void camera_matrix(const camera *c, float vp[16])
{
	float view[16], proj[16];
	camera_look(c->eye, c->at, view);
	camera_perspective(fovy_of(c), (double)c->width / c->height, c->znear, c->zfar, proj);
	camera_multiply(proj, view, vp);
}

void camera_orbit(camera *c, double dx, double dy)
{
	double v[3], r;
	for (int a = 0; a < 3; a++)
		v[a] = c->eye[a] - c->at[a];
	r = sqrt(vec3_dot(v, v));
	double yaw = atan2(v[0], v[2]) - dx * PI / c->width;
	double pitch = asin(fmax(-1, fmin(1, v[1] / r))) + dy * PI / c->height;
	/* short of the poles, where the up vector would flip */
	pitch = fmax(-1.5, fmin(1.5, pitch));
	c->eye[0] = c->at[0] + r * cos(pitch) * sin(yaw);
	c->eye[1] = c->at[1] + r * sin(pitch);
	c->eye[2] = c->at[2] + r * cos(pitch) * cos(yaw);
}

void camera_pan(camera *c, double dx, double dy)
{
	double f[3], s[3], t[3], v[3];
	frame_of(c->eye, c->at, f, s, t);
	for (int a = 0; a < 3; a++)
		v[a] = c->eye[a] - c->at[a];
	/* a pixel at the centre of interest's depth */
	double px = 2 * sqrt(vec3_dot(v, v)) * tan(c->hfov * PI / 360) / c->width;
	for (int a = 0; a < 3; a++) {
		double m = (-dx * s[a] + dy * t[a]) * px;
		c->eye[a] += m;
		c->at[a] += m;
	}
}

void camera_dolly(camera *c, double steps)
{
	double k = pow(0.9, steps);
	for (int a = 0; a < 3; a++)
		c->eye[a] = c->at[a] + (c->eye[a] - c->at[a]) * k;
}

void camera_frame(camera *c, const double lo[3], const double hi[3])
{
	double centre[3], radius = 0, f[3], s[3], t[3];
	for (int a = 0; a < 3; a++) {
		centre[a] = 0.5 * (lo[a] + hi[a]);
		radius += 0.25 * (hi[a] - lo[a]) * (hi[a] - lo[a]);
	}
	radius = sqrt(radius);
	frame_of(c->eye, c->at, f, s, t);
	double half = fmin(fovy_of(c), c->hfov * PI / 180) / 2;
	double d = radius / sin(half);
	for (int a = 0; a < 3; a++) {
		c->at[a] = centre[a];
		c->eye[a] = centre[a] - d * f[a];
	}
	c->znear = 0.01 * d;
	c->zfar = d + 4 * radius;
}

int camera_project(const camera *c, const double p[3], double *x, double *y)
{
	float vp[16];
	camera_matrix(c, vp);
	double clip[4];
	for (int r = 0; r < 4; r++)
		clip[r] = vp[r] * p[0] + vp[4 + r] * p[1] + vp[8 + r] * p[2] + vp[12 + r];
	if (!(clip[3] > 0))
		return 0;
	*x = (clip[0] / clip[3] * 0.5 + 0.5) * c->width;
	*y = (0.5 - clip[1] / clip[3] * 0.5) * c->height;
	return 1;
}
