/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape_viz_render: what the picture of an edit shows, by pixel counts. */
#include "harness.h"
#include "mesh_fixture.h"
#include "solve_fixture.h"

#include "drape.h"

#include <stdlib.h>

typedef struct counts {
	size_t ink, red, green, surface;
} counts;

static counts count_pixels(const unsigned char *rgb, int w, int h)
{
	counts c = {0, 0, 0, 0};
	for (size_t k = 0; k < (size_t)w * (size_t)h; k++) {
		int r = rgb[3 * k], g = rgb[3 * k + 1], b = rgb[3 * k + 2];
		c.ink += b > r + 60 && b > g + 40;
		c.red += r > 190 && g < 70 && b < 70;
		c.green += g > 140 && r < 60 && b < 80;
		/* the warm surface colour, not the cool grey background */
		c.surface += r > b + 15;
	}
	return c;
}

TEST(the_picture_shows_lines_where_points_moved)
{
	drape_bake *b;
	drape_solve_report r;
	drape_solution_points p;
	drape_solution *s = solve_scene(
	    "plane", 4, 96, 4000,
	    "drape { texture drag <0.5, 0.5, 0>, <0.6, 0.5, 0> region { "
	    "<0.5, 0.5, 0>, 0.3 } }",
	    &b, &r, &p);
	CHECK(s != NULL);
	if (!s)
		return;
	drape_viz_options o;
	drape_viz_options_init(&o);
	o.width = 400;
	o.height = 300;
	unsigned char *with = NULL, *without = NULL;
	int w1 = 0, h1 = 0, w2 = 0, h2 = 0;
	size_t lines = 0, none = 1;
	drape_error e;
	CHECK(drape_viz_render(b, s, &o, &with, &w1, &h1, &lines, &e) == 0);
	CHECK(drape_viz_render(b, NULL, &o, &without, &w2, &h2, &none, &e) ==
	      0);
	CHECK(w1 == 400 && h1 == 300 && w2 == 400 && h2 == 300);
	if (with && without) {
		counts a = count_pixels(with, w1, h1),
		       c = count_pixels(without, w2, h2);
		printf(
		    "# with the edit: %zu lines drawn, %zu ink, %zu red, %zu "
		    "green, %zu surface pixels; without: %zu ink, %zu "
		    "surface\n",
		    lines, a.ink, a.red, a.green, a.surface, c.ink, c.surface);
		CHECK(lines > 100 && none == 0);
		CHECK(a.ink > 500 && c.ink == 0);
		CHECK(a.red > 10 && a.green > 10 && c.red == 0 && c.green == 0);
		CHECK(c.surface > 400 * 300 / 10);
	}
	free(with);
	free(without);
	drape_solution_free(s);
	drape_bake_free(b);
}

int main(void)
{
	RUN(the_picture_shows_lines_where_points_moved);
	fixture_cleanup();
	return harness_done();
}
