/* SPDX-License-Identifier: GPL-3.0-or-later */
/* PNG files through libpng, encoded in memory and written atomically. */
#include "drape.h"

#include "atomic_file.h"
#include "error_internal.h"

#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

typedef struct png_buffer {
	unsigned char *data;
	size_t size, cap;
	int failed;
} png_buffer;

static void buffer_write(png_structp png, png_bytep data, png_size_t n)
{
	png_buffer *b = png_get_io_ptr(png);
	if (b->failed)
		return;
	if (b->size + n > b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 65536;
		while (cap < b->size + n)
			cap *= 2;
		unsigned char *d = realloc(b->data, cap);
		if (!d) {
			b->failed = 1;
			return;
		}
		b->data = d;
		b->cap = cap;
	}
	memcpy(b->data + b->size, data, n);
	b->size += n;
}

static void buffer_flush(png_structp png)
{
	(void)png;
}

/* libpng reports errors by longjmp; keep its message for ours */
static void on_error(png_structp png, png_const_charp msg)
{
	char *out = png_get_error_ptr(png);
	snprintf(out, DRAPE_ERROR_TEXT, "%s", msg);
	png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
	(void)png;
	(void)msg;
}

/* The encoding, apart so that nothing setjmp may clobber is live here. */
static int encode(png_structp png, png_infop info, const unsigned char *rgb,
                  int width, int height)
{
	if (setjmp(png_jmpbuf(png)))
		return -1;
	png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8,
	             PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
	             PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_write_info(png, info);
	for (int y = 0; y < height; y++)
		png_write_row(png, rgb + (size_t)3 * (size_t)width * (size_t)y);
	png_write_end(png, NULL);
	return 0;
}

drape_status drape_png_write(const char *path, const unsigned char *rgb,
                             int width, int height, drape_error *err)
{
	drape_error_clear(err);
	if (!path || !rgb || width <= 0 || height <= 0)
		return err_fail(err, DRAPE_E_INVALID, "no image to write");
	char message[DRAPE_ERROR_TEXT] = "";
	png_buffer buf = {NULL, 0, 0, 0};
	png_structp png = png_create_write_struct(
	    PNG_LIBPNG_VER_STRING, message, on_error, on_warning);
	png_infop info = png ? png_create_info_struct(png) : NULL;
	if (!png || !info) {
		png_destroy_write_struct(&png, NULL);
		return err_fail(err, DRAPE_E_NOMEM, "out of memory for a PNG");
	}
	png_set_write_fn(png, &buf, buffer_write, buffer_flush);
	int bad = encode(png, info, rgb, width, height);
	png_destroy_write_struct(&png, &info);
	drape_status st = DRAPE_OK;
	if (bad || buf.failed)
		st =
		    err_fail(err, buf.failed ? DRAPE_E_NOMEM : DRAPE_E_INTERNAL,
		             "encoding %s: %s", path,
		             message[0] ? message : "out of memory");
	else
		st = file_write_atomic(path, buf.data, buf.size, err);
	free(buf.data);
	return st;
}
