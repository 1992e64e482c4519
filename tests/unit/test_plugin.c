/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-povray.so's C ABI, called as povray-drape calls it. */
#include "harness.h"
#include "mesh_fixture.h"

#include "drape.h"
#include "drape_povray.h"

static char bake_path[400];

static drape_bake *bake_plane(void)
{
	const char *paths[1] = {fixture("plane", 4, ".obj")};
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = 64;
	o.points = 3000;
	drape_bake *b = NULL;
	drape_error e;
	if (drape_bake_meshes(paths, 1, &o, NULL, &b, &e))
		printf("# bake: %s\n", e.message);
	return b;
}

static const drape_povray_api *api(void)
{
	return drape_povray_entry(DRAPE_POVRAY_ABI);
}

/* A block on the plane z = 0, [0, 1]^2, with BODY after the bake line. */
static char *block(const char *body)
{
	static char text[2000];
	snprintf(text, sizeof text, "drape {\n  bake \"%s\"\n%s}\n", bake_path,
	         body);
	return text;
}

TEST(abi_is_versioned)
{
	CHECK(api() != NULL);
	CHECK(api()->abi == DRAPE_POVRAY_ABI);
	CHECK(drape_povray_entry(DRAPE_POVRAY_ABI + 1) == NULL);
	CHECK_STR_CONTAINS(api()->version, ".");
}

TEST(a_solved_block_maps_the_target_to_the_source)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	int b = a->add_block(s, block("  shadow light 2\n  texture\n"
	                              "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"
	                              "  region { <0.5, 0.5, 0>, 0.3 }\n"),
	                     "", &f);
	CHECK(b == 0);
	CHECK(a->solve(s, 2, &f) == 0);
	CHECK(a->components(s, 0) == (DRAPE_SHADOW | DRAPE_TEXTURE));
	const int *lights = NULL;
	CHECK(a->shadow_lights(s, 0, &lights) == 1 && lights[0] == 2);
	CHECK(a->voxel(s, 0) > 0);
	double y[3] = {0.6, 0.5, 0}, x[3], q[4];
	CHECK(a->map(s, 0, y, x, q) == 1);
	CHECK_NEAR(x[0], 0.5, 0.01);
	CHECK_NEAR(x[1], 0.5, 0.01);
	/* on a plane the cloth turns about the plane's normal only, so the
	 * normal stays (0, 0, 1) */
	CHECK_NEAR(q[0], 0, 1e-3);
	CHECK_NEAR(q[1], 0, 1e-3);
	CHECK_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1, 1e-5);
	/* far from the edit, and off the baked surface: untouched */
	double far[3] = {0.05, 0.05, 0}, off[3] = {0.6, 0.5, 0.2};
	x[0] = 42;
	CHECK(a->map(s, 0, far, x, NULL) == 0);
	CHECK(a->map(s, 0, off, x, NULL) == 0);
	CHECK(x[0] == 42);
	a->scene_free(s);
}

TEST(blocks_on_one_bake_share_it)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(a->add_block(s, block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"),
	                   "", &f) == 0);
	CHECK(a->add_block(s, block("  texture\n  drag <0.3, 0.3, 0>, <0.3, 0.4, 0>\n"),
	                   "", &f) == 1);
	CHECK(a->solve(s, 1, &f) == 0);
	double y[3] = {0.3, 0.4, 0}, x[3];
	CHECK(a->map(s, 1, y, x, NULL) == 1);
	CHECK_NEAR(x[1], 0.3, 0.02);
	a->scene_free(s);
}

TEST(failures_name_the_block_and_line)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	/* the canonical text is one element per line */
	CHECK(a->add_block(s, "drape {\n  shadow\n  drag <0.5, 0.5 0>, <1, 1, 0>\n}\n",
	                   "", &f) == -1);
	CHECK(f.line == 3);
	CHECK(a->add_block(s, "drape {\n  shadow\n}\n", "", &f) == -1);
	CHECK_STR_CONTAINS(f.message, "no bake");
	CHECK(a->add_block(s, "drape {\n  shadow\n  bake \"/no/such.vdb\"\n}\n", "", &f) == 0);
	CHECK(a->solve(s, 1, &f) == -1);
	CHECK(f.block == 0 && f.line == 3);
	CHECK_STR_CONTAINS(f.message, "/no/such.vdb");
	a->scene_free(s);

	s = a->scene_new();
	CHECK(a->add_block(s, block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"
	                            "  pin <5, 5, 5>\n"), "", &f) == 0);
	CHECK(a->solve(s, 1, &f) == -1);
	CHECK(f.line == 5);
	CHECK_STR_CONTAINS(f.message, "farther than 3 voxels");
	a->scene_free(s);
}

TEST(a_relative_bake_is_found_beside_the_scene)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(a->add_block(s, "drape {\n  bake \"plane.vdb\"\n  shadow\n"
	                      "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n}\n",
	                   fixture_dir, &f) == 0);
	CHECK(a->solve(s, 1, &f) == 0);
	a->scene_free(s);
}

int main(void)
{
	drape_bake *b = bake_plane();
	drape_error e;
	snprintf(bake_path, sizeof bake_path, "%s/plane.vdb", fixture_dir);
	if (!b || drape_bake_write(b, bake_path, &e)) {
		printf("Bail out! no bake\n");
		return 1;
	}
	drape_bake_free(b);
	RUN(abi_is_versioned);
	RUN(a_solved_block_maps_the_target_to_the_source);
	RUN(blocks_on_one_bake_share_it);
	RUN(failures_name_the_block_and_line);
	RUN(a_relative_bake_is_found_beside_the_scene);
	fixture_cleanup();
	return harness_done();
}
