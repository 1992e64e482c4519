/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's camera: an eye looking at a centre of interest, moved
 * as in DCC tools (orbit about the centre, pan it across the view, dolly
 * towards it), and the matrices GL takes.  POV-Ray's handedness (right =
 * sky x direction), so that a camera copied from a scene shows what
 * povray-drape renders from it.
 */
#ifndef DRAPE_PREVIEW_CAMERA_H
#define DRAPE_PREVIEW_CAMERA_H

typedef struct camera {
	double eye[3], at[3];
	double hfov; /* horizontal, degrees */
	int width, height;
	double znear, zfar;
} camera;

/* Column-major 4x4 matrices, as GL takes them. */
void camera_matrix(const camera *c, float view_projection[16]);
void camera_look(const double eye[3], const double at[3], float view[16]);
void camera_perspective(double fovy, double aspect, double znear, double zfar, float m[16]);
void camera_multiply(const float a[16], const float b[16], float out[16]);

/* Drags by (dx, dy) pixels. */
void camera_orbit(camera *c, double dx, double dy);
void camera_pan(camera *c, double dx, double dy);
/* steps > 0 moves towards the centre of interest. */
void camera_dolly(camera *c, double steps);
/* The whole box [lo, hi] in view, from the current direction. */
void camera_frame(camera *c, const double lo[3], const double hi[3]);

/* Where world point p lands in the window (pixels, top-left origin):
 * 0 when it lies behind the eye. */
int camera_project(const camera *c, const double p[3], double *x, double *y);

#endif
