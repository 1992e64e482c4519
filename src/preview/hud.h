/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview's text: lines set in a built-in 5x7 pixel font (capitals,
 * digits and punctuation; small letters are set as capitals) on a dark
 * translucent box, as an RGBA image the renderer lays over the frame.
 */
#ifndef DRAPE_PREVIEW_HUD_H
#define DRAPE_PREVIEW_HUD_H

typedef struct hud_image {
	int w, h;
	unsigned char *rgba; /* w * h * 4, top row first */
} hud_image;

/* Sets count lines at the given pixel scale into img (reallocating it),
 * wrapping at spaces any line wider than max_width pixels.  Returns 0, or
 * -1 out of memory. */
int hud_set(hud_image *img, const char *const *lines, int count, int scale, int max_width);
void hud_free(hud_image *img);

#endif
