/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * Measurements on rendered PNGs for the render tests: differences with a
 * tolerance (and a picture of them), the brightness of a patch, where a
 * scene point lands in a POV-Ray perspective camera's image, and whether
 * an edit changed pixels outside the part of the image it may reach.
 *
 * Exit status: 0 when the check holds, 1 when it does not, 2 when it
 * could not be made (a missing or unreadable image, other sizes, bad
 * arguments).  So a shell test never negates a command: "differs" is its
 * own command, and a missing image fails it.
 *
 *   imgtool diff A.png B.png [--max N] [--mean F] [--over T --count N]
 *                [--out DIFF.png]
 *   imgtool differs A.png B.png [MIN-PIXELS]
 *   imgtool probe IMG.png COL ROW [RADIUS [--rgb]]
 *   imgtool project LX LY LZ  AX AY AZ  ANGLE  W H  X Y Z [--centroid]
 *       (the pixel the point falls in; --centroid: where it falls in the
 *       units of a centroid, pixel i's centre at i, to a thousandth)
 *   imgtool unproject LX LY LZ  AX AY AZ  ANGLE  W H  COL ROW  x|y|z V
 *       (the point of the plane x, y or z = V that image position shows;
 *       COL ROW as a centroid gives them, pixel i spanning [i, i + 1))
 *   imgtool outside A.png B.png COL0 ROW0 COL1 ROW1
 *   imgtool shadow LIT.png UNSHADOWED.png
 *   imgtool gain WITH.png WITHOUT.png [MIN]
 *   imgtool near WITH.png WITHOUT.png COL ROW RADIUS [MIN]
 *   imgtool contrib WITH.png WITHOUT.png|- COL ROW RADIUS   (linear light)
 *   imgtool kept A.png B.png MIN IN1.png IN2.png [OUT1.png OUT2.png]...
 *                [--max N]
 *       (A and B identical, or no channel off by more than N, where IN1
 *       and IN2 differ, leaving out where any OUT pair differs; at least
 *       MIN pixels compared)
 */
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct image {
	int w, h;
	unsigned char *rgb;
} image;

static int load(const char *path, image *img)
{
	png_image p;
	memset(&p, 0, sizeof p);
	p.version = PNG_IMAGE_VERSION;
	if (!png_image_begin_read_from_file(&p, path)) {
		fprintf(stderr, "imgtool: %s: %s\n", path, p.message);
		return -1;
	}
	p.format = PNG_FORMAT_RGB;
	img->w = (int)p.width;
	img->h = (int)p.height;
	img->rgb = malloc(PNG_IMAGE_SIZE(p));
	if (!img->rgb || !png_image_finish_read(&p, NULL, img->rgb, 0, NULL)) {
		fprintf(stderr, "imgtool: %s: %s\n", path, p.message);
		free(img->rgb);
		return -1;
	}
	return 0;
}

static int save(const char *path, const image *img)
{
	png_image p;
	memset(&p, 0, sizeof p);
	p.version = PNG_IMAGE_VERSION;
	p.width = (png_uint_32)img->w;
	p.height = (png_uint_32)img->h;
	p.format = PNG_FORMAT_RGB;
	if (!png_image_write_to_file(&p, path, 0, img->rgb, 0, NULL)) {
		fprintf(stderr, "imgtool: %s: %s\n", path, p.message);
		return -1;
	}
	return 0;
}

static int load_pair(const char *a, const char *b, image *ia, image *ib)
{
	if (load(a, ia))
		return -1;
	if (load(b, ib)) {
		free(ia->rgb);
		return -1;
	}
	if (ia->w != ib->w || ia->h != ib->h) {
		fprintf(stderr, "imgtool: %s is %dx%d, %s is %dx%d\n", a, ia->w,
		        ia->h, b, ib->w, ib->h);
		free(ia->rgb);
		free(ib->rgb);
		return -1;
	}
	return 0;
}

/* The difference picture: the first image greyed, changed pixels red by
 * how much they changed. */
static int cmd_diff(int argc, char **argv)
{
	if (argc < 4)
		return 2;
	int max_ok = 0, over = -1;
	long count_ok = 0;
	double mean_ok = 0;
	const char *out = NULL;
	for (int i = 4; i + 1 < argc; i += 2) {
		if (!strcmp(argv[i], "--max"))
			max_ok = atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--mean"))
			mean_ok = atof(argv[i + 1]);
		else if (!strcmp(argv[i], "--over"))
			over = atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--count"))
			count_ok = atol(argv[i + 1]);
		else if (!strcmp(argv[i], "--out"))
			out = argv[i + 1];
		else
			return 2;
	}
	image a, b;
	if (load_pair(argv[2], argv[3], &a, &b))
		return 2;
	size_t n = (size_t)a.w * a.h, differing = 0, beyond = 0;
	int worst = 0;
	double sum = 0;
	for (size_t i = 0; i < n; i++) {
		int px = 0;
		for (int c = 0; c < 3; c++) {
			int d = abs(a.rgb[3 * i + c] - b.rgb[3 * i + c]);
			sum += d;
			px = d > px ? d : px;
		}
		worst = px > worst ? px : worst;
		differing += px > 0;
		beyond += over >= 0 && px > over;
	}
	double mean = sum / (3.0 * n);
	printf("max %d mean %.4f differing %zu of %zu", worst, mean, differing,
	       n);
	if (over >= 0)
		printf(", %zu by more than %d", beyond, over);
	printf("\n");
	int bad = worst > max_ok || mean > mean_ok ||
	          (over >= 0 && beyond > (size_t)count_ok);
	if (bad && out) {
		for (size_t i = 0; i < n; i++) {
			int px = 0, grey = (a.rgb[3 * i] + a.rgb[3 * i + 1] +
			                    a.rgb[3 * i + 2]) /
			                   6;
			for (int c = 0; c < 3; c++) {
				int d =
				    abs(a.rgb[3 * i + c] - b.rgb[3 * i + c]);
				px = d > px ? d : px;
			}
			int red = px ? 128 + (px > 127 ? 127 : px) : grey;
			a.rgb[3 * i] = (unsigned char)red;
			a.rgb[3 * i + 1] = (unsigned char)(px ? 0 : grey);
			a.rgb[3 * i + 2] = (unsigned char)(px ? 0 : grey);
		}
		save(out, &a);
	}
	free(a.rgb);
	free(b.rgb);
	return bad;
}

/* 0 when at least MIN-PIXELS (1) pixels differ, 1 when fewer do. */
static int cmd_differs(int argc, char **argv)
{
	if (argc < 4)
		return 2;
	long min_pixels = argc > 4 ? atol(argv[4]) : 1;
	image a, b;
	if (min_pixels < 1 || load_pair(argv[2], argv[3], &a, &b))
		return 2;
	size_t n = (size_t)a.w * a.h, differing = 0;
	for (size_t i = 0; i < 3 * n; i += 3)
		differing += a.rgb[i] != b.rgb[i] ||
		             a.rgb[i + 1] != b.rgb[i + 1] ||
		             a.rgb[i + 2] != b.rgb[i + 2];
	printf("differing %zu of %zu\n", differing, n);
	free(a.rgb);
	free(b.rgb);
	return differing >= (size_t)min_pixels ? 0 : 1;
}

/* Whether two pixels of a pair differ in any channel. */
static int pixel_differs(const image *a, const image *b, size_t i)
{
	return a->rgb[3 * i] != b->rgb[3 * i] ||
	       a->rgb[3 * i + 1] != b->rgb[3 * i + 1] ||
	       a->rgb[3 * i + 2] != b->rgb[3 * i + 2];
}

/* What an edit must leave alone: the pixels where one object's signal
 * shows (IN1 against IN2) and no other's does (each OUT pair). */
static int cmd_kept(int argc, char **argv)
{
	int tolerance = 0;
	if (argc >= 9 && !strcmp(argv[argc - 2], "--max")) {
		tolerance = atoi(argv[argc - 1]);
		argc -= 2;
	}
	if (argc < 7 || (argc - 7) % 2 != 0 || tolerance < 0)
		return 2;
	long min_pixels = atol(argv[4]);
	image a, b, in1, in2;
	if (min_pixels < 1 || load_pair(argv[2], argv[3], &a, &b))
		return 2;
	if (load_pair(argv[5], argv[6], &in1, &in2) || in1.w != a.w ||
	    in1.h != a.h)
		return 2;
	size_t n = (size_t)a.w * a.h;
	unsigned char *mask = malloc(n);
	if (!mask)
		return 2;
	for (size_t i = 0; i < n; i++)
		mask[i] = (unsigned char)pixel_differs(&in1, &in2, i);
	for (int k = 7; k + 1 < argc; k += 2) {
		image o1, o2;
		if (load_pair(argv[k], argv[k + 1], &o1, &o2) || o1.w != a.w ||
		    o1.h != a.h)
			return 2;
		for (size_t i = 0; i < n; i++)
			if (pixel_differs(&o1, &o2, i))
				mask[i] = 0;
		free(o1.rgb);
		free(o2.rgb);
	}
	size_t compared = 0, changed = 0;
	int worst = 0;
	for (size_t i = 0; i < n; i++)
		if (mask[i]) {
			compared++;
			changed += (size_t)pixel_differs(&a, &b, i);
			for (int c = 0; c < 3; c++) {
				int d = abs((int)a.rgb[3 * i + c] -
				            (int)b.rgb[3 * i + c]);
				worst = d > worst ? d : worst;
			}
		}
	printf("compared %zu pixels, changed %zu, by at most %d\n", compared,
	       changed, worst);
	free(mask);
	free(a.rgb);
	free(b.rgb);
	free(in1.rgb);
	free(in2.rgb);
	return compared >= (size_t)min_pixels && worst <= tolerance ? 0 : 1;
}

static int cmd_probe(int argc, char **argv)
{
	if (argc < 5)
		return 2;
	image a;
	if (load(argv[2], &a))
		return 2;
	int col = atoi(argv[3]), row = atoi(argv[4]);
	int r = argc > 5 ? atoi(argv[5]) : 1;
	int rgb = argc > 6 && !strcmp(argv[6], "--rgb");
	double sum[3] = {0, 0, 0};
	int count = 0;
	for (int y = row - r; y <= row + r; y++)
		for (int x = col - r; x <= col + r; x++) {
			if (x < 0 || y < 0 || x >= a.w || y >= a.h)
				continue;
			const unsigned char *p =
			    a.rgb + 3 * ((size_t)y * a.w + x);
			for (int c = 0; c < 3; c++)
				sum[c] += p[c];
			count++;
		}
	free(a.rgb);
	if (!count) {
		fprintf(stderr, "imgtool: %d,%d is outside the image\n", col,
		        row);
		return 2;
	}
	if (rgb)
		printf("%.1f %.1f %.1f\n", sum[0] / count, sum[1] / count,
		       sum[2] / count);
	else
		printf("%.1f\n", (sum[0] + sum[1] + sum[2]) / 3.0 / count);
	return 0;
}

static void cross(const double a[3], const double b[3], double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double v[3])
{
	double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
	for (int a = 0; a < 3; a++)
		v[a] /= l;
}

/* POV-Ray's perspective camera with location, look_at, angle and the
 * default right <W/H, 0, 0>-like aspect, up y (left-handed axes), from
 * arguments 2..10: LX LY LZ AX AY AZ ANGLE W H. */
typedef struct camera {
	double loc[3], dir[3], right[3], up[3];
	double half; /* the image spans 2 half across at depth 1 */
	int w, h;
} camera;

static void camera_of(char **argv, camera *c)
{
	double at[3], sky[3] = {0, 1, 0};
	for (int a = 0; a < 3; a++) {
		c->loc[a] = atof(argv[2 + a]);
		at[a] = atof(argv[5 + a]);
		c->dir[a] = at[a] - c->loc[a];
	}
	c->half = tan(atof(argv[8]) * 3.14159265358979323846 / 360.0);
	c->w = atoi(argv[9]);
	c->h = atoi(argv[10]);
	normalize(c->dir);
	cross(sky, c->dir, c->right);
	normalize(c->right);
	cross(c->dir, c->right, c->up);
}

static int cmd_project(int argc, char **argv)
{
	if (argc < 14)
		return 2;
	camera c;
	camera_of(argv, &c);
	double d[3];
	for (int a = 0; a < 3; a++)
		d[a] = atof(argv[11 + a]) - c.loc[a];
	double depth = d[0] * c.dir[0] + d[1] * c.dir[1] + d[2] * c.dir[2];
	if (!(depth > 0)) {
		fprintf(stderr, "imgtool: the point is behind the camera\n");
		return 2;
	}
	double sx =
	    (d[0] * c.right[0] + d[1] * c.right[1] + d[2] * c.right[2]) / depth;
	double sy = (d[0] * c.up[0] + d[1] * c.up[1] + d[2] * c.up[2]) / depth;
	double col = (sx / c.half * 0.5 + 0.5) * c.w;
	double row = (0.5 - sy / c.half * 0.5 * c.w / c.h) * c.h;
	if (argc > 14 && !strcmp(argv[14], "--centroid"))
		printf("%.3f %.3f\n", col - 0.5, row - 0.5);
	else
		printf("%d %d\n", (int)floor(col), (int)floor(row));
	return 0;
}

/* The camera ray through an image position (pixel i spans [i, i + 1), as
 * project floors it), met with the plane of one axis at a value. */
static int cmd_unproject(int argc, char **argv)
{
	if (argc < 15 || !argv[13][0] || argv[13][1] ||
	    !strchr("xyz", argv[13][0]))
		return 2;
	camera c;
	camera_of(argv, &c);
	double col = atof(argv[11]) + 0.5, row = atof(argv[12]) + 0.5;
	int axis = argv[13][0] - 'x';
	double value = atof(argv[14]);
	double sx = (col / c.w - 0.5) * 2 * c.half;
	double sy = (0.5 - row / c.h) * 2 * c.half * c.h / c.w;
	double d[3];
	for (int a = 0; a < 3; a++)
		d[a] = c.dir[a] + sx * c.right[a] + sy * c.up[a];
	double t = (value - c.loc[axis]) / d[axis];
	if (!(fabs(d[axis]) > 1e-12) || !(t > 0)) {
		fprintf(stderr, "imgtool: that pixel does not see the plane\n");
		return 2;
	}
	printf("%.9g %.9g %.9g\n", c.loc[0] + t * d[0], c.loc[1] + t * d[1],
	       c.loc[2] + t * d[2]);
	return 0;
}

static int cmd_outside(int argc, char **argv)
{
	if (argc < 8)
		return 2;
	image a, b;
	if (load_pair(argv[2], argv[3], &a, &b))
		return 2;
	int c0 = atoi(argv[4]), r0 = atoi(argv[5]);
	int c1 = atoi(argv[6]), r1 = atoi(argv[7]);
	size_t inside = 0, outside = 0;
	for (int y = 0; y < a.h; y++)
		for (int x = 0; x < a.w; x++) {
			size_t i = 3 * ((size_t)y * a.w + x);
			if (!memcmp(a.rgb + i, b.rgb + i, 3))
				continue;
			if (x >= c0 && x <= c1 && y >= r0 && y <= r1)
				inside++;
			else
				outside++;
		}
	printf("changed inside %zu outside %zu\n", inside, outside);
	free(a.rgb);
	free(b.rgb);
	return outside != 0;
}

/* A mask of pixels of A against B and its centroid: where A is darker
 * than B by a fifth at least (min < 0: a shadow against the render
 * without shadows), or brighter by min at least (the sum of the three
 * channels: what a component such as a caustic adds), then weighted by
 * that gain.  Prints the mask's size and centroid; 1 if it is empty. */
static int mask_centroid(const char *path_a, const char *path_b, int min)
{
	image a, b;
	if (load_pair(path_a, path_b, &a, &b))
		return 2;
	double sx = 0, sy = 0, sw = 0;
	size_t count = 0;
	for (int y = 0; y < a.h; y++)
		for (int x = 0; x < a.w; x++) {
			size_t i = 3 * ((size_t)y * a.w + x);
			int la = a.rgb[i] + a.rgb[i + 1] + a.rgb[i + 2];
			int lb = b.rgb[i] + b.rgb[i + 1] + b.rgb[i + 2];
			double w = min < 0          ? (5 * la < 4 * lb)
			           : la - lb >= min ? la - lb
			                            : 0;
			if (w > 0) {
				sx += w * x;
				sy += w * y;
				sw += w;
				count++;
			}
		}
	free(a.rgb);
	free(b.rgb);
	if (!count) {
		printf("0 -1 -1\n");
		return 1;
	}
	printf("%zu %.1f %.1f\n", count, sx / sw, sy / sw);
	return 0;
}

/* imgtool shadow LIT UNSHADOWED: the shadow mask. */
static int cmd_shadow(int argc, char **argv)
{
	return argc < 4 ? 2 : mask_centroid(argv[2], argv[3], -1);
}

/* imgtool gain WITH WITHOUT [MIN]: what a component adds (default 30). */
static int cmd_gain(int argc, char **argv)
{
	return argc < 4 ? 2
	                : mask_centroid(argv[2], argv[3],
	                                argc > 4 ? atoi(argv[4]) : 30);
}

/* Over the disc of radius r around col, row: the pixel count, how many
 * differ by min at least in the sum of the channels, and the per-channel
 * sums of a - b.  Frees both images; 2 when the disc misses the image. */
typedef struct disc {
	size_t in, hit;
	double sum[3];
} disc;

/* A channel value of POV-Ray's PNG (sRGB-encoded: File_Gamma's default)
 * in linear light, 0..255: light adds up only there, so a component's
 * contribution is a difference of linear values. */
static double linear(unsigned char v)
{
	double c = v / 255.0;
	return 255.0 *
	       (c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
}

static int disc_of(image *a, image *b, double col, double row, double r,
                   int min, int linear_sum, disc *out)
{
	memset(out, 0, sizeof *out);
	for (int y = 0; y < a->h; y++)
		for (int x = 0; x < a->w; x++) {
			if ((x - col) * (x - col) + (y - row) * (y - row) >
			    r * r)
				continue;
			size_t i = 3 * ((size_t)y * a->w + x);
			int d = 0;
			for (int c = 0; c < 3; c++) {
				unsigned char va = a->rgb[i + c],
				              vb = b->rgb[i + c];
				out->sum[c] += linear_sum
				                   ? linear(va) - linear(vb)
				                   : va - vb;
				d += va - vb;
			}
			out->in++;
			out->hit += abs(d) >= min;
		}
	free(a->rgb);
	free(b->rgb);
	if (!out->in) {
		fprintf(stderr, "imgtool: %g,%g is outside the image\n", col,
		        row);
		return 2;
	}
	return 0;
}

/* imgtool near WITH WITHOUT COL ROW RADIUS [MIN]: how much of the disc of
 * RADIUS pixels around COL, ROW holds the component (WITH differs from
 * WITHOUT by MIN at least, 30 by default, in the sum of the channels):
 * prints "FRACTION PIXELS". */
static int cmd_near(int argc, char **argv)
{
	image a, b;
	disc d;
	if (argc < 7 || load_pair(argv[2], argv[3], &a, &b) ||
	    disc_of(&a, &b, atof(argv[4]), atof(argv[5]), atof(argv[6]),
	            argc > 7 ? atoi(argv[7]) : 30, 0, &d))
		return 2;
	printf("%.3f %zu\n", (double)d.hit / (double)d.in, d.in);
	return 0;
}

/* imgtool contrib WITH WITHOUT|- COL ROW RADIUS: what a component adds
 * there, WITH - WITHOUT per channel in linear light (0..255), averaged
 * over the disc (signed; "-": the colour itself): prints "R G B". */
static int cmd_contrib(int argc, char **argv)
{
	if (argc < 7)
		return 2;
	image a, b;
	if (!strcmp(argv[3], "-")) {
		if (load(argv[2], &a))
			return 2;
		b.w = a.w;
		b.h = a.h;
		if (!(b.rgb = calloc((size_t)3 * a.w * a.h, 1)))
			return 2;
	} else if (load_pair(argv[2], argv[3], &a, &b)) {
		return 2;
	}
	disc d;
	if (disc_of(&a, &b, atof(argv[4]), atof(argv[5]), atof(argv[6]), 1, 1,
	            &d))
		return 2;
	printf("%.1f %.1f %.1f\n", d.sum[0] / d.in, d.sum[1] / d.in,
	       d.sum[2] / d.in);
	return 0;
}

int main(int argc, char **argv)
{
	int rc = 2;
	if (argc >= 2 && !strcmp(argv[1], "diff"))
		rc = cmd_diff(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "differs"))
		rc = cmd_differs(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "probe"))
		rc = cmd_probe(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "project"))
		rc = cmd_project(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "unproject"))
		rc = cmd_unproject(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "outside"))
		rc = cmd_outside(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "gain"))
		rc = cmd_gain(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "shadow"))
		rc = cmd_shadow(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "near"))
		rc = cmd_near(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "kept"))
		rc = cmd_kept(argc, argv);
	else if (argc >= 2 && !strcmp(argv[1], "contrib"))
		rc = cmd_contrib(argc, argv);
	if (rc == 2)
		fprintf(stderr, "usage: see the comment at the top of "
		                "tests/imgtool.c\n");
	return rc;
}
