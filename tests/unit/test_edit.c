/* SPDX-License-Identifier: GPL-3.0-or-later */
/* The drape { } language: parsing, errors with positions, round trips. */
#include "harness.h"

#include "drape.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static drape_edit_list *parse(const char *text, drape_error *e)
{
	drape_edit_list *l = NULL;
	if (drape_edits_parse(text, strlen(text), "e.drape", &l, e))
		return NULL;
	return l;
}

static const char *full =
    "// a comment\n"
    "drape {\n"
    "  bake \"room \\\"A\\\".vdb\"\n"
    "  shadow light 1 /* block\n comment */ texture\n"
    "  drag <0.4, 0, 1.0>, <0.4, 1.2, 2.0>\n"
    "  pin  <2, 0, -.5>\n"
    "  region { <0.4, 0, 1.0>, 1.5 geodesic }\n"
    "  sketch { from <0,0,0>, <1,0,0>, <2,0,0> to <0,1,0>, <1,1,0>, <2,1e0,0> "
    "samples 8 }\n"
    "  weights { distance 0.25 surface 0.9 } vcycles 12\n"
    "}\n"
    "drape { caustic follow Car drag <1,2,3>, <4,5,6> }\n";

TEST(parses_every_element)
{
	drape_error e;
	drape_edit_list *l = parse(full, &e);
	CHECK(l != NULL);
	if (!l) {
		printf("# %d:%d %s\n", e.line, e.column, e.message);
		return;
	}
	CHECK(drape_edit_list_count(l) == 2);
	const drape_edit *a = drape_edit_list_get(l, 0);
	CHECK(strcmp(drape_edit_bake(a), "room \"A\".vdb") == 0);
	CHECK(drape_edit_components(a) == (DRAPE_SHADOW | DRAPE_TEXTURE));
	const int *lights;
	CHECK(drape_edit_shadow_lights(a, &lights) == 1 && lights[0] == 1);
	CHECK(drape_edit_constraint_count(a) == 2);
	const drape_constraint *c = drape_edit_constraint(a, 0);
	CHECK(c->kind == DRAPE_DRAG && c->from[0] == 0.4 && c->to[2] == 2.0);
	CHECK(c->pos.line == 6 && c->pos.column == 3);
	c = drape_edit_constraint(a, 1);
	CHECK(c->kind == DRAPE_PIN && c->from[2] == -0.5);
	const drape_region *r = drape_edit_region(a);
	CHECK(r && r->radius == 1.5 && r->geodesic);
	CHECK(drape_edit_sketch_count(a) == 1);
	const drape_sketch *s = drape_edit_sketch(a, 0);
	CHECK(s->from_count == 3 && s->to_count == 3 && s->samples == 8);
	double wd, ws;
	drape_edit_weights(a, &wd, &ws);
	CHECK(wd == 0.25 && ws == 0.9);
	CHECK(drape_edit_vcycles(a) == 12);
	const drape_edit *b = drape_edit_list_get(l, 1);
	CHECK(drape_edit_components(b) == DRAPE_CAUSTIC);
	CHECK(drape_edit_bake(b) == NULL);
	CHECK(drape_edit_vcycles(b) == 10);
	drape_source_pos fp;
	CHECK(drape_edit_follow(a, NULL) == NULL);
	CHECK(drape_edit_follow(b, &fp) &&
	      !strcmp(drape_edit_follow(b, &fp), "Car"));
	CHECK(fp.line == 12 && fp.column == 17);
	drape_edit_list_free(l);
}

TEST(write_then_parse_gives_the_same_edits)
{
	drape_error e;
	drape_edit_list *l = parse(full, &e);
	char *text = NULL;
	CHECK(l && drape_edits_format(l, &text, &e) == DRAPE_OK);
	if (!text)
		return;
	drape_edit_list *m = parse(text, &e);
	CHECK(m != NULL);
	if (m) {
		CHECK(drape_edit_list_count(m) == drape_edit_list_count(l));
		for (size_t i = 0; i < drape_edit_list_count(l); i++)
			CHECK(drape_edit_equal(drape_edit_list_get(l, i),
			                       drape_edit_list_get(m, i)));
		/* and the canonical form is a fixed point */
		char *again = NULL;
		CHECK(drape_edits_format(m, &again, &e) == DRAPE_OK);
		CHECK(again && strcmp(text, again) == 0);
		free(again);
	}
	printf("# canonical form:\n# %s\n", strstr(text, "drape {"));
	free(text);
	drape_edit_list_free(l);
	drape_edit_list_free(m);
}

TEST(numbers_round_trip_exactly)
{
	drape_edit *ed = drape_edit_new();
	double a[3] = {0.1, 1.0 / 3.0, -2.5e-300},
	       b[3] = {1e300, -0.0, 123456789.125};
	CHECK(drape_edit_add_component(ed, DRAPE_TEXTURE, 0, NULL, NULL) ==
	      DRAPE_OK);
	CHECK(drape_edit_add_drag(ed, a, b, NULL, NULL) == DRAPE_OK);
	drape_edit_list *l = drape_edit_list_new();
	drape_edit_list_add(l, ed, NULL);
	char *text = NULL;
	drape_error e;
	CHECK(drape_edits_format(l, &text, &e) == DRAPE_OK);
	drape_edit_list *m = parse(text, &e);
	CHECK(m && drape_edit_equal(ed, drape_edit_list_get(m, 0)));
	CHECK(text && strstr(text, "<0.1, 0.3333333333333333, -2.5e-300>"));
	free(text);
	drape_edit_list_free(l);
	drape_edit_list_free(m);
}

/* Each bad input: the message and where it points. */
static void expect_error(const char *text, int line, int col,
                         const char *message)
{
	drape_error e;
	drape_edit_list *l = parse(text, &e);
	CHECK(l == NULL);
	drape_edit_list_free(l);
	CHECK(e.code == DRAPE_E_INPUT);
	if (e.line != line || e.column != col || !strstr(e.message, message))
		printf("# got %s:%d:%d: %s\n", e.file, e.line, e.column,
		       e.message);
	CHECK(e.line == line);
	CHECK(e.column == col);
	CHECK_STR_CONTAINS(e.message, message);
	CHECK(strcmp(e.file, "e.drape") == 0);
}

TEST(errors_name_line_and_column)
{
	expect_error("drape {\n  texture\n  drag 1, 2\n}", 3, 8,
	             "expected a vector <x, y, z> after 'drag'");
	expect_error("drape { texture drag <1,2,3> <4,5,6> }", 1, 30,
	             "expected ',' between the drag's two points");
	expect_error("drape { texture pin <1,2> }", 1, 25,
	             "expected ',' between vector components");
	expect_error("drape { texture pin <1,2,x> }", 1, 26,
	             "expected a number in the vector");
	expect_error("drape {\n drag <1,2,3>, <4,5,6>\n}", 1, 1,
	             "names no component");
	expect_error("drape { texture ", 1, 1, "not closed");
	expect_error("drape texture }", 1, 7, "expected '{' after 'drape'");
	expect_error("drap { }", 1, 1, "expected 'drape {'");
	/* the one grammar's wording, in .drape files and in scenes alike */
	expect_error("drape { texture frobnicate }", 1, 17,
	             "unknown element 'frobnicate' in a drape block");
	expect_error("drape { texture follow }", 1, 24,
	             "expected the name of an object after 'follow'");
	expect_error("drape { texture follow A follow B }", 1, 26,
	             "'follow' given twice in one block");
	expect_error("drape { texture < }", 1, 17,
	             "unexpected '<' in a drape block");
	expect_error("drape { bake \"x.vdb }", 1, 14, "unterminated string");
	/* a bad token right after a string: the string is not leaked (the
	 * sanitizer run checks; the fuzz corpus found it) */
	expect_error("drape { bake \"x.vdb\" @ }", 1, 22,
	             "unexpected character '@'");
	expect_error("drape { texture /* open", 1, 17, "unterminated comment");
	expect_error("drape { shadow light 1.5 }", 1, 22,
	             "a light number must be a whole number");
	expect_error("drape { texture light 2 }", 1, 17,
	             "'light N' goes right after 'shadow'");
	expect_error("drape { texture region { <0,0,0>, -1 } }", 1, 35,
	             "radius must be positive");
	expect_error(
	    "drape { texture region { <0,0,0>, 1 } region { <0,0,0>, 1 } }", 1,
	    39, "only one region");
	expect_error(
	    "drape { texture sketch { from <0,0,0> to <1,0,0>, <2,0,0> } }", 1,
	    17, "at least two control points");
	expect_error("drape { texture weights { distance 2 } }", 1, 27,
	             "weights must be in [0, 1]");
	expect_error("drape { texture vcycles 0 }", 1, 25, "V-cycle count");
	expect_error("drape { texture pin <1e999, 0, 0> }", 1, 22,
	             "out of range");
	expect_error("drape { texture @ }", 1, 17, "unexpected character '@'");
	expect_error("drape { bake \"a\" bake \"b\" texture }", 1, 18,
	             "'bake' given twice");
}

TEST(objects_limit_shadows_reflections_refractions_and_caustics)
{
	drape_error e;
	drape_edit_list *l = parse("drape {\n"
	                           "  shadow light 2 object Chair, Table\n"
	                           "  reflection object Vase\n"
	                           "  refraction\n"
	                           "  drag <0,0,0>, <1,0,0>\n"
	                           "}\n",
	                           &e);
	CHECK(l != NULL);
	if (!l)
		return;
	const drape_edit *a = drape_edit_list_get(l, 0);
	const char *const *names = NULL;
	const drape_source_pos *pos = NULL;
	CHECK(drape_edit_objects(a, DRAPE_SHADOW, 2, &names, &pos) == 2);
	CHECK(names && strcmp(names[0], "Chair") == 0 &&
	      strcmp(names[1], "Table") == 0);
	CHECK(pos && pos[1].line == 2 && pos[1].column == 32);
	CHECK(drape_edit_objects(a, DRAPE_SHADOW, 1, NULL, NULL) == 0);
	CHECK(drape_edit_objects(a, DRAPE_REFLECTION, 0, &names, NULL) == 1);
	CHECK(names && strcmp(names[0], "Vase") == 0);
	CHECK(drape_edit_objects(a, DRAPE_REFRACTION, 0, NULL, NULL) == 0);
	char *text = NULL;
	CHECK(drape_edits_format(l, &text, &e) == DRAPE_OK);
	CHECK_STR_CONTAINS(text, "  shadow light 2 object Chair, Table\n");
	CHECK_STR_CONTAINS(text, "  reflection object Vase\n  refraction\n");
	free(text);
	drape_edit_list_free(l);

	/* the builder refuses what the grammar refuses */
	drape_edit *ed = drape_edit_new();
	CHECK(drape_edit_add_object(ed, DRAPE_SHADOW, 0, "A", NULL, &e) ==
	      DRAPE_E_INVALID); /* no shadow named yet */
	drape_edit_add_component(ed, DRAPE_TEXTURE, 0, NULL, NULL);
	CHECK(drape_edit_add_object(ed, DRAPE_TEXTURE, 0, "A", NULL, &e) ==
	      DRAPE_E_INVALID);
	drape_edit_add_component(ed, DRAPE_INDIRECT, 0, NULL, NULL);
	CHECK(drape_edit_add_object(ed, DRAPE_INDIRECT, 0, "A", NULL, &e) ==
	      DRAPE_E_INVALID);
	drape_edit_add_component(ed, DRAPE_CAUSTIC, 0, NULL, NULL);
	CHECK(drape_edit_add_object(ed, DRAPE_CAUSTIC, 0, "Ring", NULL, &e) ==
	      DRAPE_OK);
	drape_edit_add_component(ed, DRAPE_SHADOW, 0, NULL, NULL);
	CHECK(drape_edit_add_object(ed, DRAPE_SHADOW, 0, "no-dash", NULL, &e) ==
	      DRAPE_E_INVALID);
	CHECK(drape_edit_add_object(ed, DRAPE_SHADOW, 0, "A", NULL, &e) ==
	      DRAPE_OK);
	CHECK(drape_edit_add_object(ed, DRAPE_SHADOW, 0, "A", NULL, &e) ==
	      DRAPE_OK);
	CHECK(drape_edit_objects(ed, DRAPE_SHADOW, 0, NULL, NULL) == 1);
	drape_edit_free(ed);

	expect_error(
	    "drape { texture object Rock drag <0,0,0>, <1,0,0> }", 1, 17,
	    "'object' limits a shadow, reflection, refraction or caustic");
	expect_error("drape { shadow object 1 }", 1, 23,
	             "expected the name of an object after 'object'");
	expect_error("drape { shadow object A, }", 1, 26,
	             "expected the name of an object");
	expect_error("drape {\n shadow light 1\n shadow light 1 object A\n}", 3,
	             2, "names the shadow at 2:2 without objects");
	expect_error("drape {\n reflection object A\n reflection\n}", 3, 2,
	             "for named objects; one block moves it whole");
}

TEST(never_reads_past_the_end)
{
	/* every prefix of a valid file either parses or fails cleanly; the
	 * copies are exactly sized so ASan catches any overread */
	size_t n = strlen(full);
	for (size_t k = 0; k <= n; k++) {
		char *buf = malloc(k ? k : 1);
		memcpy(buf, full, k);
		drape_edit_list *l = NULL;
		drape_error e;
		drape_status st = drape_edits_parse(buf, k, "p", &l, &e);
		CHECK(st == DRAPE_OK || st == DRAPE_E_INPUT);
		CHECK((st == DRAPE_OK) == (l != NULL));
		drape_edit_list_free(l);
		free(buf);
	}
}

TEST(empty_input_is_an_empty_list)
{
	drape_error e;
	drape_edit_list *l = parse("  // nothing\n", &e);
	CHECK(l && drape_edit_list_count(l) == 0);
	drape_edit_list_free(l);
}

/* What an editor does to a block: the handles it adds, moves and
 * deletes, each leaving the others as they were. */
TEST(editing_handles)
{
	drape_error e;
	drape_edit *ed = drape_edit_new();
	const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {2, 0, 0};
	const double from[6] = {0, 0, 1, 1, 0, 1}, to[6] = {0, 1, 2, 1, 1, 2};
	CHECK(ed && !drape_edit_add_drag(ed, a, b, NULL, &e));
	CHECK(!drape_edit_add_pin(ed, c, NULL, &e));
	CHECK(!drape_edit_move_target(ed, 0, c, &e));
	CHECK(drape_edit_constraint(ed, 0)->to[0] == 2 &&
	      drape_edit_constraint(ed, 0)->from[0] == 0);
	CHECK(drape_edit_move_target(ed, 2, c, &e) == DRAPE_E_INVALID);
	CHECK(!drape_edit_add_sketch(ed, from, 2, to, 2, 8, NULL, &e));
	CHECK(!drape_edit_add_sketch(ed, to, 2, from, 2, 4, NULL, &e));
	CHECK(!drape_edit_remove_sketch(ed, 0, &e));
	CHECK(drape_edit_sketch_count(ed) == 1 &&
	      drape_edit_sketch(ed, 0)->samples == 4 &&
	      drape_edit_sketch(ed, 0)->from[1] == 1);
	CHECK(drape_edit_remove_sketch(ed, 1, &e) == DRAPE_E_INVALID);
	CHECK(!drape_edit_remove_constraint(ed, 0, &e));
	CHECK(drape_edit_constraint_count(ed) == 1 &&
	      drape_edit_constraint(ed, 0)->kind == DRAPE_PIN);
	CHECK(!drape_edit_set_region(ed, a, 2, 0, NULL, &e) &&
	      drape_edit_region(ed));
	drape_edit_clear_region(ed);
	CHECK(drape_edit_region(ed) == NULL);
	drape_edit_free(ed);
}

/* ---- the writer's round trip on random edits (a property test) -------- */

static uint64_t rng(uint64_t *s)
{
	*s = *s * 6364136223846793005ull + 1442695040888963407ull;
	uint64_t x = *s;
	x ^= x >> 33;
	x *= 0xff51afd7ed558ccdull;
	return x ^ (x >> 33);
}

/* A double of any sign and scale, now and then an exact small value. */
static double random_number(uint64_t *s)
{
	uint64_t r = rng(s);
	switch (r % 5) {
	case 0: return (double)((int64_t)(r >> 8) % 2001 - 1000) / 8;
	case 1: return 0;
	default: {
		double m = (double)(rng(s) >> 11) * 0x1.0p-53 * 2 - 1;
		return ldexp(m, (int)(rng(s) % 120) - 60);
	}
	}
}

static void random_point(uint64_t *s, double p[3])
{
	for (int a = 0; a < 3; a++)
		p[a] = random_number(s);
}

/* An edit built through the editing API, every element at random. */
static drape_edit *random_edit(uint64_t *s)
{
	drape_edit *e = drape_edit_new();
	static const char alphabet[] = "ab/ \"\\\\.-_09";
	char bake[24];
	size_t n = 1 + rng(s) % 20;
	for (size_t i = 0; i < n; i++)
		bake[i] = alphabet[rng(s) % (sizeof alphabet - 1)];
	bake[n] = '\0';
	if (rng(s) % 4)
		drape_edit_set_bake(e, bake, NULL, NULL);
	unsigned components = 1 + (unsigned)(rng(s) % 63);
	for (unsigned c = 0; c < DRAPE_COMPONENT_COUNT; c++)
		if (components & (1u << c))
			drape_edit_add_component(e, 1u << c, 0, NULL, NULL);
	for (uint64_t l = rng(s) % 3; l > 0; l--)
		drape_edit_add_component(e, DRAPE_SHADOW, 1 + (int)(rng(s) % 9),
		                         NULL, NULL);
	static const char *const names[] = {"Chair", "Table", "_v2", "Lamp"};
	for (uint64_t k = rng(s) % 3; k > 0; k--) {
		static const unsigned with_objects[] = {
		    DRAPE_SHADOW, DRAPE_REFLECTION, DRAPE_REFRACTION,
		    DRAPE_CAUSTIC};
		unsigned c = with_objects[rng(s) % 4];
		const int *lights = NULL;
		size_t nl = drape_edit_shadow_lights(e, &lights);
		int light = c == DRAPE_SHADOW && nl ? lights[rng(s) % nl] : 0;
		drape_edit_add_component(e, c, light, NULL, NULL);
		drape_edit_add_object(e, c, light, names[rng(s) % 4], NULL,
		                      NULL);
	}
	for (uint64_t k = rng(s) % 4; k > 0; k--) {
		double a[3], b[3];
		random_point(s, a);
		random_point(s, b);
		if (rng(s) % 3)
			drape_edit_add_drag(e, a, b, NULL, NULL);
		else
			drape_edit_add_pin(e, a, NULL, NULL);
	}
	if (rng(s) % 2) {
		double c[3];
		random_point(s, c);
		drape_edit_set_region(e, c, 0.001 + (double)(rng(s) % 1000) / 7,
		                      (int)(rng(s) % 2), NULL, NULL);
	}
	for (uint64_t k = rng(s) % 2; k > 0; k--) {
		double from[12], to[12];
		size_t nf = 2 + rng(s) % 3, nt = 2 + rng(s) % 3;
		for (size_t i = 0; i < 3 * nf; i++)
			from[i] = random_number(s);
		for (size_t i = 0; i < 3 * nt; i++)
			to[i] = random_number(s);
		drape_edit_add_sketch(e, from, nf, to, nt,
		                      2 + (int)(rng(s) % 64), NULL, NULL);
	}
	if (rng(s) % 2)
		drape_edit_set_weights(e, (double)(rng(s) % 1001) / 1000,
		                       (double)(rng(s) % 1001) / 1000, NULL);
	if (rng(s) % 2)
		drape_edit_set_vcycles(e, 1 + (int)(rng(s) % 1000), NULL);
	if (rng(s) % 3 == 0)
		drape_edit_set_follow(e, rng(s) % 2 ? "Car" : "vase_2", NULL,
		                      NULL);
	return e;
}

TEST(random_edits_round_trip_through_the_canonical_form)
{
	uint64_t seed = 12345;
	int failures = 0;
	for (int trial = 0; trial < 300 && failures < 3; trial++) {
		drape_edit_list *l = drape_edit_list_new();
		for (uint64_t k = 1 + rng(&seed) % 3; k > 0; k--)
			drape_edit_list_add(l, random_edit(&seed), NULL);
		char *text = NULL, *again = NULL;
		drape_edit_list *m = NULL;
		drape_error e;
		int ok = drape_edits_format(l, &text, &e) == DRAPE_OK &&
		         drape_edits_parse(text, strlen(text), "random", &m,
		                           &e) == DRAPE_OK &&
		         drape_edit_list_count(m) == drape_edit_list_count(l);
		for (size_t i = 0; ok && i < drape_edit_list_count(l); i++)
			ok = drape_edit_equal(drape_edit_list_get(l, i),
			                      drape_edit_list_get(m, i));
		/* and the form is canonical: writing it again changes nothing
		 */
		ok = ok && drape_edits_format(m, &again, &e) == DRAPE_OK &&
		     strcmp(text, again) == 0;
		if (!ok) {
			failures++;
			printf("# trial %d: %s\n%s\n", trial, e.message,
			       text ? text : "");
		}
		CHECK(ok);
		free(text);
		free(again);
		drape_edit_list_free(l);
		drape_edit_list_free(m);
	}
}

/* A followed block's positions carried by a motion: drags, pins, the
 * region's centre and the sketches' control points, all of them. */
TEST(carry_moves_every_position)
{
	drape_error e;
	drape_edit_list *l = parse(full, &e);
	CHECK(l != NULL);
	if (!l)
		return;
	drape_edit *a = (drape_edit *)drape_edit_list_get(l, 0);
	/* a quarter turn about y, then 1 along x */
	const double m[12] = {0, 0, 1, 1, 0, 1, 0, 0, -1, 0, 0, 0};
	drape_edit_carry(a, m);
	const drape_constraint *c = drape_edit_constraint(a, 0);
	/* <0.4, 0, 1> -> <1 + 1, 0, -0.4>; <0.4, 1.2, 2> -> <3, 1.2, -0.4> */
	CHECK(c->from[0] == 2 && c->from[1] == 0 && c->from[2] == -0.4);
	CHECK(c->to[0] == 3 && c->to[1] == 1.2 && c->to[2] == -0.4);
	c = drape_edit_constraint(a, 1);
	CHECK(c->from[0] == 0.5 && c->from[2] == -2);
	CHECK(c->to[0] == c->from[0] && c->to[2] == c->from[2]);
	const drape_region *r = drape_edit_region(a);
	CHECK(r->center[0] == 2 && r->center[2] == -0.4 && r->radius == 1.5);
	const drape_sketch *s = drape_edit_sketch(a, 0);
	CHECK(s->from[3 * 2] == 1 && s->from[3 * 2 + 2] == -2);
	CHECK(s->to[3 * 1 + 1] == 1 && s->to[3 * 1] == 1);
	drape_edit_list_free(l);
}

int main(void)
{
	RUN(editing_handles);
	RUN(parses_every_element);
	RUN(write_then_parse_gives_the_same_edits);
	RUN(numbers_round_trip_exactly);
	RUN(errors_name_line_and_column);
	RUN(objects_limit_shadows_reflections_refractions_and_caustics);
	RUN(never_reads_past_the_end);
	RUN(empty_input_is_an_empty_list);
	RUN(random_edits_round_trip_through_the_canonical_form);
	RUN(carry_moves_every_position);
	return harness_done();
}
