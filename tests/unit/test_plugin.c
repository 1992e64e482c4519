/* SPDX-License-Identifier: GPL-3.0-or-later */
/* drape-povray.so's C ABI, called as povray-drape calls it: blocks read
 * through a reader that, like POV-Ray's parser, reads whole vectors and
 * numbers itself and reports its own failures; then bound, queried, and
 * the lifts and turned rays checked on their own. */
#include "harness.h"
#include "mesh_fixture.h"

#include "drape.h"
#include "drape_povray.h"
#include "ray_turn.h"

#include <ctype.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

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

/* ---- a reader that stands in for POV-Ray's parser ----------------------- */

typedef struct mock {
	const char *p;
	int line, column;
	drape_token tok;
	const char *after; /* where the peeked token ends */
	int failed;        /* the reader's own failure, as POV-Ray's */
} mock;

static void mock_scan(mock *m)
{
	while (*m->p == ' ' || *m->p == '\n') {
		if (*m->p == '\n') {
			m->line++;
			m->column = 1;
		} else {
			m->column++;
		}
		m->p++;
	}
	const char *q = m->p;
	m->tok.pos = (drape_source_pos){m->line, m->column};
	if (!*q)
		m->tok.kind = DRAPE_TOKEN_END;
	else if (isalpha((unsigned char)*q) || *q == '_') {
		while (isalnum((unsigned char)*q) || *q == '_')
			q++;
		m->tok.kind = DRAPE_TOKEN_WORD;
	} else if (*q == '{' || *q == '}' || *q == ',') {
		q++;
		m->tok.kind = DRAPE_TOKEN_PUNCT;
	} else if (*q == '"') {
		q = strchr(q + 1, '"') + 1;
		m->tok.kind = DRAPE_TOKEN_OTHER;
	} else {
		while (*q && *q != ' ' && *q != '\n' && *q != ',' && *q != '}')
			q++;
		if (*m->p == '<')
			q = strchr(m->p, '>') + 1;
		m->tok.kind = DRAPE_TOKEN_OTHER;
	}
	snprintf(m->tok.text, sizeof m->tok.text, "%.*s", (int)(q - m->p),
	         m->p);
	m->after = q;
}

static void mock_take(mock *m)
{
	m->column += (int)(m->after - m->p);
	m->p = m->after;
	mock_scan(m);
}

static drape_status mock_peek(void *u, drape_token *t, drape_error *e)
{
	(void)e;
	*t = ((mock *)u)->tok;
	return DRAPE_OK;
}

static drape_status mock_skip(void *u, drape_error *e)
{
	(void)e;
	mock_take(u);
	return DRAPE_OK;
}

static drape_status mock_fail(mock *m, drape_error *e)
{
	m->failed = 1;
	snprintf(e->message, sizeof e->message, "the mock parser failed");
	return DRAPE_E_INPUT;
}

static drape_status mock_number(void *u, const char *what, double *out,
                                drape_error *e)
{
	mock *m = u;
	char *end;
	(void)what;
	*out = strtod(m->tok.text, &end);
	if (end == m->tok.text)
		return mock_fail(m, e);
	mock_take(m);
	return DRAPE_OK;
}

static drape_status mock_vector(void *u, const char *what, double v[3],
                                drape_error *e)
{
	mock *m = u;
	(void)what;
	if (sscanf(m->tok.text, "<%lf ,%lf ,%lf>", &v[0], &v[1], &v[2]) != 3)
		return mock_fail(m, e);
	mock_take(m);
	return DRAPE_OK;
}

static drape_status mock_string(void *u, const char *what, char **out,
                                drape_error *e)
{
	mock *m = u;
	(void)what;
	size_t n = strlen(m->tok.text);
	if (m->tok.text[0] != '"' || n < 2)
		return mock_fail(m, e);
	*out = malloc(n - 1);
	snprintf(*out, n - 1, "%s", m->tok.text + 1);
	mock_take(m);
	return DRAPE_OK;
}

/* Reads the block in text ("drape { ... }") as povray-drape does. */
static int read_text(drape_povray_scene *s, const char *text, const char *dir,
                     drape_povray_failure *f, int *reader_failed)
{
	mock m = {.p = text, .line = 1, .column = 1};
	mock_scan(&m);
	drape_source_pos at = m.tok.pos; /* the word "drape" */
	mock_take(&m);
	drape_reader r = {&m,          mock_peek,   mock_skip,
	                  mock_number, mock_vector, mock_string};
	int b = api()->read_block(s, &r, at, dir, f);
	if (reader_failed)
		*reader_failed = m.failed;
	return b;
}

TEST(abi_is_versioned)
{
	CHECK(api() != NULL);
	CHECK(api()->abi == DRAPE_POVRAY_ABI);
	CHECK(drape_povray_entry(DRAPE_POVRAY_ABI + 1) == NULL);
	CHECK_STR_CONTAINS(api()->version, ".");
}

/* A block that follows an object is carried by its motion before the
 * solve: its drag then maps the carried target to the carried source. */
TEST(a_followed_block_is_carried_before_its_solve)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	int b = read_text(s,
	                  block("  texture\n  follow Car\n"
	                        "  drag <0.4, 0.5, 0>, <0.5, 0.5, 0>\n"
	                        "  region { <0.4, 0.5, 0>, 0.3 }\n"),
	                  "", &f, NULL);
	CHECK(b == 0);
	drape_source_pos at;
	const char *name = a->block_follow(s, 0, &at);
	CHECK(name && !strcmp(name, "Car"));
	CHECK(at.line == 4 && at.column == 3);
	const double m[12] = {1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0};
	a->carry_block(s, 0, m);
	CHECK(a->solve(s, 2, NULL, NULL, 0, &f) == 0);
	CHECK(a->bind(s, 0, 0, 0, &f) == 0);
	double y[3] = {0.6, 0.5, 0}, x[3];
	CHECK(a->map_point(s, 0, y, NULL, x) == 1);
	CHECK_NEAR(x[0], 0.5, 0.01);
	CHECK_NEAR(x[1], 0.5, 0.01);
	a->scene_free(s);
}

/* Solves the drag's block with the solution cache at prefix: map_point's
 * answers at a row of points, and the solve's log line. */
static int solve_cached(const char *prefix, const char *drag, double xs[30],
                        char *log, size_t log_size)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	char body[200];
	snprintf(body, sizeof body, "  texture\n  drag %s\n", drag);
	int ok = read_text(s, block(body), "", &f, NULL) == 0 &&
	         a->solve(s, 1, prefix, log, log_size, &f) == 0;
	for (int i = 0; ok && i < 10; i++) {
		double y[3] = {0.45 + 0.02 * i, 0.5, 0};
		xs[3 * i] = xs[3 * i + 1] = xs[3 * i + 2] = -1;
		a->map_point(s, 0, y, NULL, xs + 3 * i);
	}
	a->scene_free(s);
	return ok ? 0 : -1;
}

/* The path a log line names after its last space. */
static const char *logged_path(const char *log)
{
	const char *sp = strrchr(log, ' ');
	return sp ? sp + 1 : "";
}

TEST(a_solution_is_kept_and_read_again_bit_for_bit)
{
	char prefix[400], log[2000], kept[2000];
	snprintf(prefix, sizeof prefix, "%s/solves/plane", fixture_dir);
	double cold[30], warm[30], other[30];
	const char *drag = "<0.5, 0.5, 0>, <0.56, 0.5, 0>";
	CHECK(solve_cached(prefix, drag, cold, log, sizeof log) == 0);
	CHECK_STR_CONTAINS(log, "drape: solved block 1 in ");
	snprintf(kept, sizeof kept, "%s", logged_path(log));
	CHECK_STR_CONTAINS(kept, "/solves/plane-solve-");
	FILE *fp = fopen(kept, "rb");
	CHECK(fp != NULL);
	if (fp)
		fclose(fp);
	/* the same block again: read, not solved, and the same map */
	CHECK(solve_cached(prefix, drag, warm, log, sizeof log) == 0);
	CHECK_STR_CONTAINS(log, "drape: block 1's solution, unchanged: ");
	CHECK(strcmp(logged_path(log), kept) == 0);
	CHECK(memcmp(cold, warm, sizeof cold) == 0);
	/* another drag is another solve, in another file */
	CHECK(solve_cached(prefix, "<0.5, 0.5, 0>, <0.5, 0.56, 0>", other, log,
	                   sizeof log) == 0);
	CHECK_STR_CONTAINS(log, "drape: solved block 1 in ");
	CHECK(strcmp(logged_path(log), kept) != 0);
	CHECK(memcmp(cold, other, sizeof cold) != 0);
	/* a damaged file is solved again and replaced */
	fp = fopen(kept, "wb");
	CHECK(fp && fputs("not a solution", fp) >= 0);
	if (fp)
		fclose(fp);
	CHECK(solve_cached(prefix, drag, warm, log, sizeof log) == 0);
	CHECK_STR_CONTAINS(log, "drape: solved block 1 in ");
	CHECK(memcmp(cold, warm, sizeof cold) == 0);
	CHECK(solve_cached(prefix, drag, warm, log, sizeof log) == 0);
	CHECK_STR_CONTAINS(log, "unchanged");
	/* no cache: solved, nothing said */
	CHECK(solve_cached(NULL, drag, warm, log, sizeof log) == 0);
	CHECK(log[0] == '\0');
	CHECK(memcmp(cold, warm, sizeof cold) == 0);
}

TEST(a_solved_block_maps_the_target_to_the_source)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	int b = read_text(s,
	                  block("  shadow light 2\n  texture\n"
	                        "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"
	                        "  region { <0.5, 0.5, 0>, 0.3 }\n"),
	                  "", &f, NULL);
	CHECK(b == 0);
	CHECK(a->solve(s, 2, NULL, NULL, 0, &f) == 0);
	CHECK(a->bind(s, 2, 0, 0, &f) == 0);
	CHECK(a->block_of(s, DRAPE_SHADOW, 1) == 0);
	CHECK(a->block_of(s, DRAPE_SHADOW, 0) == -1);
	CHECK(a->block_of(s, DRAPE_TEXTURE, 0) == 0);
	CHECK(a->block_of(s, DRAPE_REFLECTION, 0) == -1);
	CHECK(a->warnings(s, NULL) == 0);
	double y[3] = {0.6, 0.5, 0}, x[3];
	CHECK(a->map_point(s, 0, y, NULL, x) == 1);
	CHECK_NEAR(x[0], 0.5, 0.01);
	CHECK_NEAR(x[1], 0.5, 0.01);
	/* on a plane the cloth turns about the plane's normal only: the
	 * normals come back still (0, 0, 1) */
	double n1[3] = {0, 0, 1}, n2[3] = {0, 0, 2}, g[3];
	CHECK(a->gather_point(s, 0, 0, y, g, n1, n2) == 1);
	CHECK_NEAR(n1[0], 0, 1e-3);
	CHECK_NEAR(n1[1], 0, 1e-3);
	CHECK_NEAR(n1[2], 1, 1e-5);
	CHECK_NEAR(n2[2], 2, 1e-5);
	/* photons are gathered on the surface, radiosity a voxel off it */
	CHECK(g[0] == x[0] && g[1] == x[1] && g[2] == x[2]);
	double voxel = 1.0 / 64; /* the plane is 1 wide at resolution 64 */
	n1[0] = n1[1] = 0, n1[2] = 3;
	CHECK(a->gather_point(s, 0, 1, y, g, n1, n2) == 1);
	CHECK_NEAR(g[2] - x[2], voxel, voxel * 0.05);
	/* far from the edit, and off the baked surface: untouched */
	double far[3] = {0.05, 0.05, 0}, off[3] = {0.6, 0.5, 0.2};
	x[0] = 42;
	CHECK(a->map_point(s, 0, far, NULL, x) == 0);
	CHECK(a->map_point(s, 0, off, NULL, x) == 0);
	CHECK(x[0] == 42);
	a->scene_free(s);
}

TEST(a_shadow_point_is_lifted_a_voxel_along_the_turned_normal)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(read_text(
	          s, block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"),
	          "", &f, NULL) == 0);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
	double y[3] = {0.6, 0.5, 0}, on[3], lifted[3], n[3] = {0, 0, 5};
	CHECK(a->map_point(s, 0, y, NULL, on) == 1);
	CHECK(a->map_point(s, 0, y, n, lifted) == 1);
	double voxel = 1.0 / 64;
	CHECK_NEAR(lifted[0], on[0], 1e-6);
	CHECK_NEAR(lifted[1], on[1], 1e-6);
	CHECK_NEAR(lifted[2] - on[2], voxel, voxel * 0.05);
	/* a normal on the other side lifts to the other side */
	n[2] = -1;
	CHECK(a->map_point(s, 0, y, n, lifted) == 1);
	CHECK_NEAR(lifted[2] - on[2], -voxel, voxel * 0.05);
	a->scene_free(s);
}

TEST(blocks_on_one_bake_share_it)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(read_text(
	          s, block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"),
	          "", &f, NULL) == 0);
	CHECK(read_text(
	          s, block("  texture\n  drag <0.3, 0.3, 0>, <0.3, 0.4, 0>\n"),
	          "", &f, NULL) == 1);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
	double y[3] = {0.3, 0.4, 0}, x[3];
	CHECK(a->map_point(s, 1, y, NULL, x) == 1);
	CHECK_NEAR(x[1], 0.3, 0.02);
	a->scene_free(s);

	/* shared, not read again: a block added after the file is gone still
	 * solves on the bake read for the first; a block on another path does
	 * not */
	char copy[400], text[2000];
	snprintf(copy, sizeof copy, "%s/copy.vdb", fixture_dir);
	size_t n = 0;
	char *bytes = slurp(bake_path, &n);
	FILE *out = fopen(copy, "wb");
	CHECK(bytes && out && fwrite(bytes, 1, n, out) == n);
	if (out)
		fclose(out);
	free(bytes);
	s = a->scene_new();
	snprintf(text, sizeof text,
	         "drape {\n  bake \"%s\"\n  shadow\n"
	         "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n}\n",
	         copy);
	CHECK(read_text(s, text, "", &f, NULL) == 0);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
	CHECK(unlink(copy) == 0);
	CHECK(read_text(s, text, "", &f, NULL) == 1);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
	snprintf(text, sizeof text,
	         "drape {\n  bake \"%s.gone\"\n  texture\n"
	         "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n}\n",
	         copy);
	CHECK(read_text(s, text, "", &f, NULL) == 2);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == -1);
	a->scene_free(s);
}

TEST(failures_name_the_block_and_position)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	int reader_failed = 0;
	/* the reader's own failure (a malformed vector) stops the grammar
	 * and is reported as the reader's */
	CHECK(read_text(
	          s, "drape {\n  shadow\n  drag <0.5, 0.5 0>, <1, 1, 0>\n}\n",
	          "", &f, &reader_failed) == -1);
	CHECK(reader_failed == 1);
	/* the grammar's errors are at the reader's positions */
	CHECK(read_text(
	          s, "drape {\n  shadow\n  drag <0.5, 0.5, 0> <1, 1, 0>\n}\n",
	          "", &f, &reader_failed) == -1);
	CHECK(reader_failed == 0);
	CHECK(f.line == 3 && f.column == 22);
	CHECK_STR_CONTAINS(f.message,
	                   "expected ',' between the drag's two points");
	CHECK(read_text(s, "drape {\n  shadows\n}\n", "", &f, NULL) == -1);
	CHECK(f.line == 2 && f.column == 3);
	CHECK_STR_CONTAINS(f.message, "unknown element 'shadows'");
	/* a block without a bake wants the scene's own: unbaked, it fails */
	CHECK(a->wants_scene_bake(s) == 0);
	CHECK(read_text(s, "drape {\n  shadow\n}\n", "", &f, NULL) == 0);
	CHECK(a->wants_scene_bake(s) == 1);
	CHECK(a->block_uses_scene_bake(s, 0) == 1);
	CHECK(a->block_uses_scene_bake(s, 1) == 0);
	CHECK(a->block_uses_scene_bake(s, -1) == 0);
	drape_source_pos fp;
	CHECK(a->block_follow(s, 0, &fp) == NULL);
	CHECK(a->block_follow(s, 1, &fp) == NULL);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == -1);
	CHECK(f.block == 0);
	CHECK_STR_CONTAINS(f.message, "the scene was not baked");
	a->scene_free(s);
	s = a->scene_new();
	CHECK(read_text(s, "drape {\n  shadow\n  bake \"/no/such.vdb\"\n}\n",
	                "", &f, NULL) == 0);
	CHECK(a->wants_scene_bake(s) == 0);
	CHECK(a->block_uses_scene_bake(s, 0) == 0);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == -1);
	CHECK(f.block == 0 && f.line == 3 && f.column == 3);
	CHECK_STR_CONTAINS(f.message, "/no/such.vdb");
	a->scene_free(s);

	s = a->scene_new();
	CHECK(read_text(s,
	                block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"
	                      "  pin <5, 5, 5>\n"),
	                "", &f, NULL) == 0);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == -1);
	CHECK(f.line == 5);
	CHECK_STR_CONTAINS(f.message, "farther than 3 voxels");
	a->scene_free(s);
}

/* A scene of the blocks in texts (NULL-terminated), solved. */
static drape_povray_scene *solved(const char *const *texts)
{
	drape_povray_failure f;
	drape_povray_scene *s = api()->scene_new();
	for (int i = 0; texts[i]; i++)
		if (read_text(s, texts[i], "", &f, NULL) != i)
			printf("# %s\n", f.message);
	if (api()->solve(s, 1, NULL, NULL, 0, &f))
		printf("# %s\n", f.message);
	return s;
}

/* Whether binding the two blocks first and second (to `lights` lights)
 * fails at line `line` of the second with a message containing text. */
static int bind_fails(const char *first, const char *second, int lights,
                      int line, const char *text)
{
	const char *texts[] = {first, second, NULL};
	drape_povray_scene *s = solved(texts);
	drape_povray_failure f = {0, 0, 0, ""};
	int ok = api()->bind(s, lights, 1, 1, &f) == -1 && f.block == 1 &&
	         f.line == line && strstr(f.message, text) != NULL;
	if (!ok)
		printf("# bind: block %d line %d: %s\n", f.block, f.line,
		       f.message);
	api()->scene_free(s);
	return ok;
}

TEST(binding_errors_name_the_element_at_fault)
{
	const drape_povray_api *a = api();
	drape_povray_failure f;
	char one[2000];
	snprintf(one, sizeof one, "%s",
	         block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"));
	const char *light3[] = {block("  texture\n  shadow light 3\n"
	                              "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"),
	                        NULL};
	drape_povray_scene *s = solved(light3);
	CHECK(a->bind(s, 1, 1, 1, &f) == -1);
	CHECK(f.block == 0 && f.line == 4 && f.column == 3);
	CHECK_STR_CONTAINS(f.message,
	                   "shadow light 3: the scene has 1 light source");
	CHECK(a->bind(s, 3, 1, 1, &f) == 0);
	CHECK(a->block_of(s, DRAPE_SHADOW, 2) == 0);
	CHECK(a->block_of(s, DRAPE_SHADOW, 0) == -1);
	CHECK(a->block_of(s, DRAPE_SHADOW, 3) == -1);
	a->scene_free(s);

	/* a second block for what the first already moves */
	CHECK(bind_fails(one,
	                 block("  reflection\n  shadow light 1\n"
	                       "  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>\n"),
	                 2, 4,
	                 "the shadow of light 1 is already moved by an earlier "
	                 "drape block"));
	char tex[2000];
	snprintf(tex, sizeof tex, "%s",
	         block("  texture\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"));
	CHECK(bind_fails(
	    tex,
	    block("  shadow\n  texture\n"
	          "  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>\n"),
	    1, 4, "the texture is already moved by an earlier drape block"));
}

TEST(blocks_move_one_light_for_different_objects)
{
	const drape_povray_api *a = api();
	drape_povray_failure f;
	char chair[2000];
	snprintf(chair, sizeof chair, "%s",
	         block("  shadow light 1 object Chair\n"
	               "  reflection object Vase, Lamp\n"
	               "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"));
	const char *texts[] = {chair,
	                       block("  shadow object Table\n"
	                             "  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>\n"),
	                       NULL};
	drape_povray_scene *s = solved(texts);
	CHECK(a->bind(s, 2, 1, 1, &f) == 0);
	/* light 1: Chair by block 0, Table by block 1; light 2: Table */
	CHECK(a->block_of(s, DRAPE_SHADOW, 0) == -1);
	CHECK(a->part_count(s, DRAPE_SHADOW, 0) == 2);
	CHECK(a->part_count(s, DRAPE_SHADOW, 1) == 1);
	const char *const *names = NULL;
	const drape_source_pos *pos = NULL;
	size_t n = 0;
	CHECK(a->part(s, DRAPE_SHADOW, 0, 0, &names, &pos, &n) == 0);
	CHECK(n == 1 && strcmp(names[0], "Chair") == 0 && pos[0].line == 3);
	CHECK(a->part(s, DRAPE_SHADOW, 0, 1, &names, &pos, &n) == 1);
	CHECK(n == 1 && strcmp(names[0], "Table") == 0);
	CHECK(a->part(s, DRAPE_SHADOW, 1, 0, &names, &pos, &n) == 1);
	CHECK(a->part(s, DRAPE_SHADOW, 1, 1, &names, &pos, &n) == -1);
	CHECK(a->part_count(s, DRAPE_REFLECTION, 0) == 1);
	CHECK(a->part(s, DRAPE_REFLECTION, 0, 0, &names, &pos, &n) == 0);
	CHECK(n == 2 && strcmp(names[1], "Lamp") == 0);
	CHECK(a->block_of(s, DRAPE_REFLECTION, 0) == -1);
	CHECK(a->part_count(s, DRAPE_REFRACTION, 0) == 0);
	/* binding again starts afresh */
	CHECK(a->bind(s, 1, 1, 1, &f) == 0);
	CHECK(a->part_count(s, DRAPE_SHADOW, 0) == 2);
	CHECK(a->part_count(s, DRAPE_SHADOW, 1) == 0);
	a->scene_free(s);

	/* one object's shadow moved twice; whole after parts, parts after
	 * whole */
	CHECK(bind_fails(chair,
	                 block("  shadow object Table, Chair\n"
	                       "  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>\n"),
	                 1, 3,
	                 "the shadow of light 1 of object Chair is already "
	                 "moved by an earlier drape block"));
	CHECK(bind_fails(chair,
	                 block("  shadow light 1\n"
	                       "  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>\n"),
	                 1, 3,
	                 "already moved for object Chair by an earlier drape "
	                 "block: name the objects"));
	char whole[2000];
	snprintf(whole, sizeof whole, "%s",
	         block("  reflection\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"));
	CHECK(bind_fails(whole, chair, 1, 4,
	                 "the reflection is already moved by an earlier drape "
	                 "block"));
}

TEST(every_uncomputed_edit_is_warned_of_at_its_element)
{
	const drape_povray_api *a = api();
	drape_povray_failure f;
	const char *texts[] = {block("  shadow\n  caustic\n  indirect\n"
	                             "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"),
	                       NULL};
	drape_povray_scene *s = solved(texts);
	const drape_povray_failure *w = NULL;
	CHECK(a->bind(s, 1, 0, 0, &f) == 0);
	CHECK(a->warnings(s, &w) == 2);
	CHECK(w[0].block == 0 && w[0].line == 4 && w[0].column == 3);
	CHECK_STR_CONTAINS(w[0].message,
	                   "a caustic edit, but the scene has no photons");
	CHECK(w[1].line == 5);
	CHECK_STR_CONTAINS(w[1].message,
	                   "an indirect edit, but the scene has no radiosity");
	/* the shadow is bound all the same */
	CHECK(a->block_of(s, DRAPE_SHADOW, 0) == 0);
	CHECK(a->bind(s, 1, 1, 0, &f) == 0);
	CHECK(a->warnings(s, &w) == 1 && w[0].line == 5);
	CHECK(a->bind(s, 1, 1, 1, &f) == 0);
	CHECK(a->warnings(s, NULL) == 0);
	a->scene_free(s);
}

TEST(a_relative_bake_is_found_beside_the_scene)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(read_text(s,
	                "drape {\n  bake \"plane.vdb\"\n  shadow\n"
	                "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n}\n",
	                fixture_dir, &f, NULL) == 0);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
	a->scene_free(s);
}

/* ---- the turned rays and lifts, on their own ---------------------------- */

static const double still[4] = {0, 0, 0, 1};

TEST(a_rotation_turns_a_vector)
{
	/* 90 degrees about z: x goes to y */
	double h = sqrt(0.5), q[4] = {0, 0, h, h}, v[3] = {2, 0, 0}, r[3];
	ray_rotate(q, v, r);
	CHECK_NEAR(r[0], 0, 1e-12);
	CHECK_NEAR(r[1], 2, 1e-12);
	CHECK_NEAR(r[2], 0, 1e-12);
	ray_rotate(still, v, v);
	CHECK(v[0] == 2 && v[1] == 0 && v[2] == 0);
	double x[3] = {1, 1, 1}, n[3] = {0, 0, 4}, zero[3] = {0, 0, 0};
	ray_lift(x, n, 0.25);
	CHECK(x[0] == 1 && x[1] == 1 && x[2] == 1.25);
	ray_lift(x, zero, 0.25);
	CHECK(x[2] == 1.25);
}

TEST(a_reflection_leaves_x_about_the_turned_normal)
{
	/* the eye above x = (1, 0, 0) on the plane z = 0, looking down at 45
	 * degrees; the map's rotation is still: the mirrored direction */
	double x[3] = {1, 0, 0}, from[3] = {0, 0, 1}, in[3] = {1, 0, -1};
	double n[3] = {0, 0, 1}, o[3] = {2, 0, 0}, d[3] = {9, 9, 9};
	CHECK(ray_turn(x, still, 0.0, from, in, n, 0.01, o, d) == 1);
	double h = sqrt(0.5);
	CHECK_NEAR(d[0], h, 1e-12);
	CHECK_NEAR(d[1], 0, 1e-12);
	CHECK_NEAR(d[2], h, 1e-12);
	CHECK_NEAR(o[0], 1, 1e-12);
	CHECK_NEAR(o[2], 0.01, 1e-12); /* a voxel up: the side it leaves to */
	/* the normal turned 90 degrees about y, to +x: the eye's ray is
	 * mirrored about the turned normal instead */
	double q[4] = {0, h, 0, h};
	o[0] = 2, o[1] = 0, o[2] = 0;
	CHECK(ray_turn(x, q, 0.0, from, in, n, 0.01, o, d) == 1);
	CHECK_NEAR(d[0], -h, 1e-12);
	CHECK_NEAR(d[2], -h, 1e-12);
	CHECK_NEAR(o[0], 1 - 0.01,
	           1e-12); /* off x towards -x: it leaves that way */
	/* a zero normal: nothing to reflect about, the ray is kept */
	double zero[3] = {0, 0, 0};
	o[0] = 7;
	CHECK(ray_turn(x, still, 0.0, from, in, zero, 0.01, o, d) == 0);
	CHECK(o[0] == 7);
}

TEST(a_refraction_bends_by_snell_and_falls_back_on_total_reflection)
{
	/* into glass (relative ior 1/1.5) at 45 degrees: sin t = sin i / 1.5 */
	double x[3] = {0, 0, 0}, from[3] = {-1, 0, 1}, in[3] = {1, 0, -1};
	double n[3] = {0, 0, 1}, o[3], d[3] = {0, 0, -1};
	CHECK(ray_turn(x, still, 1 / 1.5, from, in, n, 0.01, o, d) == 1);
	CHECK_NEAR(d[0], sqrt(0.5) / 1.5, 1e-12);
	CHECK(d[2] < 0);
	CHECK_NEAR(d[0] * d[0] + d[2] * d[2], 1, 1e-12);
	CHECK_NEAR(o[2], -0.01, 1e-12); /* below: the side it leaves to */
	/* out of glass at a grazing angle: total internal reflection at x; the
	 * ray at origin is kept, turned by the map's rotation (still: as is,
	 * normalized) */
	double graze_from[3] = {-1, 0, 0.1}, dir[3] = {0, 3, 4};
	CHECK(ray_turn(x, still, 1.5, graze_from, in, n, 0.01, o, dir) == 1);
	CHECK_NEAR(dir[0], 0, 1e-12);
	CHECK_NEAR(dir[1], 0.6, 1e-12);
	CHECK_NEAR(dir[2], 0.8, 1e-12);
	/* the same with the map turning 90 degrees about z (x to y, y to -x):
	 * the kept ray is turned too, and leaves on the normal's side */
	double h = sqrt(0.5), quarter[4] = {0, 0, h, h}, kept[3] = {0, 3, 4};
	CHECK(ray_turn(x, quarter, 1.5, graze_from, in, n, 0.01, o, kept) == 1);
	CHECK_NEAR(kept[0], -0.6, 1e-12);
	CHECK_NEAR(kept[1], 0, 1e-12);
	CHECK_NEAR(kept[2], 0.8, 1e-12);
	CHECK_NEAR(o[2], 0.01, 1e-12);
	/* a plain transmission (ior 1) goes straight on from x */
	double t[3];
	CHECK(ray_turn(x, still, 1.0, from, in, n, 0.01, o, t) == 1);
	CHECK_NEAR(t[0], sqrt(0.5), 1e-12);
	CHECK_NEAR(t[2], -sqrt(0.5), 1e-12);
}

TEST(an_eye_on_the_surface_keeps_its_own_direction_turned)
{
	/* the eye at x itself has no direction to x: the incoming direction,
	 * turned, is reflected instead */
	double x[3] = {0.5, 0.5, 0}, in[3] = {0, 1, -1}, n[3] = {0, 0, 1};
	double o[3], d[3];
	CHECK(ray_turn(x, still, 0.0, x, in, n, 0.01, o, d) == 1);
	CHECK_NEAR(d[1], sqrt(0.5), 1e-12);
	CHECK_NEAR(d[2], sqrt(0.5), 1e-12);
	/* the map turning 90 degrees about z: the incoming direction turns
	 * with it, (0, 1, -1) to (-1, 0, -1), and is reflected about the
	 * normal (which that turn keeps) */
	double h = sqrt(0.5), quarter[4] = {0, 0, h, h};
	CHECK(ray_turn(x, quarter, 0.0, x, in, n, 0.01, o, d) == 1);
	CHECK_NEAR(d[0], -h, 1e-12);
	CHECK_NEAR(d[1], 0, 1e-12);
	CHECK_NEAR(d[2], h, 1e-12);
}

TEST(blocks_on_two_bakes_each_map_on_their_own)
{
	/* a second bake: the corner (floor z = 0 and wall x = 0, [0, 1]) */
	const char *paths[1] = {fixture("corner", 4, ".obj")};
	drape_bake_options o;
	drape_bake_options_init(&o);
	o.resolution = 64;
	o.points = 3000;
	drape_bake *c = NULL;
	drape_error e;
	char corner[400], text[2000];
	snprintf(corner, sizeof corner, "%s/corner.vdb", fixture_dir);
	CHECK(drape_bake_meshes(paths, 1, &o, NULL, &c, &e) == DRAPE_OK &&
	      drape_bake_write(c, corner, &e) == DRAPE_OK);
	drape_bake_free(c);
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(read_text(
	          s, block("  shadow\n  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"),
	          "", &f, NULL) == 0);
	snprintf(text, sizeof text,
	         "drape {\n  bake \"%s\"\n  texture\n"
	         "  drag <0.5, 0.5, 0>, <0, 0.5, 0.3>\n}\n",
	         corner);
	CHECK(read_text(s, text, "", &f, NULL) == 1);
	CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
	CHECK(a->bind(s, 1, 1, 1, &f) == 0);
	CHECK(a->block_of(s, DRAPE_SHADOW, 0) == 0);
	CHECK(a->block_of(s, DRAPE_TEXTURE, 0) == 1);
	/* the plane's block maps on the plane, the corner's on the corner:
	 * the wall point takes its texture from the floor */
	double y0[3] = {0.6, 0.5, 0}, x0[3], y1[3] = {0, 0.5, 0.3}, x1[3];
	CHECK(a->map_point(s, 0, y0, NULL, x0) == 1);
	CHECK_NEAR(x0[0], 0.5, 0.02);
	CHECK(a->map_point(s, 1, y1, NULL, x1) == 1);
	CHECK_NEAR(x1[2], 0, 0.02);
	CHECK_NEAR(x1[0], 0.5, 0.05);
	/* and the wall is off the plane's bake: its block leaves it */
	CHECK(a->map_point(s, 0, y1, NULL, x0) == 0);
	a->scene_free(s);
}

/* A unit square z = 0 as a renderer's surface: hits of rays only. */
static int square_hits(void *user, int thread, size_t object, const double o[3],
                       const double d[3], double t_max, drape_surface_hit *hits,
                       int cap)
{
	(void)user;
	(void)thread;
	(void)object;
	if (d[2] == 0)
		return 0;
	double t = -o[2] / d[2], x = o[0] + t * d[0], y = o[1] + t * d[1];
	if (!(t > 0 && t < t_max) || x < 0 || x > 1 || y < 0 || y > 1)
		return 0;
	if (cap > 0) {
		hits[0].t = t;
		hits[0].normal[0] = hits[0].normal[1] = 0;
		hits[0].normal[2] = 1;
	}
	return 1;
}

TEST(a_block_without_a_bake_uses_the_scenes_cached_one)
{
	const drape_povray_api *a = api();
	char dir[] = "/tmp/drape-plugin-XXXXXX";
	CHECK(mkdtemp(dir) != NULL);
	char prefix[64], out[64];
	snprintf(prefix, sizeof prefix, "%s/cache/scene", dir);
	snprintf(out, sizeof out, "%s/out.vdb", dir);
	drape_surface_object obj = {
	    "Square (polygon, scene.pov:3)", {0, 0, 0}, {1, 1, 0}, 0};
	drape_surfaces surf = {1, &obj, square_hits, NULL, 1, NULL};
	const char *idents[] = {"Square"};
	char log[512];
	drape_povray_failure f;
	/* bake only: written where asked; a wrong identifier is named */
	CHECK(a->bake_scene(NULL, &surf, idents, "resolution=32 only=Nope", out,
	                    NULL, log, sizeof log, &f) == -1);
	CHECK_STR_CONTAINS(f.message, "Nope");
	CHECK(a->bake_scene(NULL, &surf, idents,
	                    "resolution=32 only=Square box=-1,-1,-1,2,2,1", out,
	                    NULL, log, sizeof log, &f) == 0);
	CHECK(access(out, R_OK) == 0);
	CHECK_STR_CONTAINS(log, out);
	CHECK(a->bake_scene(NULL, &surf, idents, "resolution=32 box=1,2", out,
	                    NULL, log, sizeof log, &f) == -1);
	CHECK_STR_CONTAINS(f.message, "six numbers");

	for (int round = 0; round < 2; round++) {
		drape_povray_scene *s = a->scene_new();
		CHECK(read_text(s,
		                "drape {\n  shadow\n"
		                "  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>\n"
		                "  region { <0.5, 0.5, 0>, 0.3 }\n}\n",
		                "", &f, NULL) == 0);
		CHECK(a->wants_scene_bake(s) == 1);
		CHECK(a->bake_scene(s, &surf, idents, "resolution=32", NULL,
		                    prefix, log, sizeof log, &f) == 0);
		/* baked into the cache once, read from it after */
		CHECK_STR_CONTAINS(log, round == 0 ? "baked" : "unchanged");
		CHECK(a->solve(s, 1, NULL, NULL, 0, &f) == 0);
		double y[3] = {0.6, 0.5, 0}, x[3];
		CHECK(a->map_point(s, 0, y, NULL, x) == 1);
		CHECK_NEAR(x[0], 0.5, 0.02);
		a->scene_free(s);
	}
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
	CHECK(system(cmd) == 0);
}

/* ---- render threads ------------------------------------------------------ */

enum { QUERY_SIDE = 48, QUERIES = QUERY_SIDE * QUERY_SIDE, RENDER_THREADS = 4 };

/* What one render thread computes for every query point, as POV-Ray's
 * threads ask: the shadow point with its lift, the photon and radiosity
 * gathers, a reflection and a refraction. */
typedef struct render_job {
	const drape_povray_scene *scene;
	double out[QUERIES][17];
	int moved;
} render_job;

static void *render(void *arg)
{
	render_job *job = arg;
	const drape_povray_api *a = api();
	job->moved = 0;
	for (int k = 0; k < QUERIES; k++) {
		double *o = job->out[k];
		const double y[3] = {(k % QUERY_SIDE + 0.5) / QUERY_SIDE,
		                     (k / QUERY_SIDE + 0.5) / QUERY_SIDE, 0};
		const double n[3] = {0, 0, 1}, eye[3] = {0.5, -1, 2};
		const double in[3] = {y[0] - eye[0], y[1] - eye[1],
		                      y[2] - eye[2]};
		memset(o, 0, sizeof job->out[k]);
		job->moved += a->map_point(job->scene, 0, y, n, o);
		memcpy(o + 6, n, sizeof n);
		memcpy(o + 9, n, sizeof n);
		a->gather_point(job->scene, 0, k & 1, y, o + 3, o + 6, o + 9);
		double origin[3], dir[3];
		memcpy(origin, y, sizeof origin);
		memcpy(dir, in, sizeof dir);
		a->turn_ray(job->scene, 0, k % 3 ? 0 : 1.3, eye, in, n, origin,
		            dir);
		memcpy(o + 12, dir, sizeof dir);
		o[15] = origin[0];
		o[16] = origin[1];
	}
	return NULL;
}

/* POV-Ray's render threads query one scene at once: every thread's answers
 * are the single thread's, bit for bit (and tests/tsan/run watches the same
 * case under ThreadSanitizer). */
TEST(render_threads_query_one_scene_at_once)
{
	const drape_povray_api *a = api();
	drape_povray_scene *s = a->scene_new();
	drape_povray_failure f;
	CHECK(read_text(s,
	                block("  shadow\n  texture\n  reflection\n"
	                      "  refraction\n  caustic\n  indirect\n"
	                      "  drag <0.5, 0.5, 0>, <0.6, 0.55, 0>\n"
	                      "  region { <0.5, 0.5, 0>, 0.35 }\n"),
	                "", &f, NULL) == 0);
	int solved = a->solve(s, 2, NULL, NULL, 0, &f) == 0 &&
	             a->bind(s, 1, 1, 1, &f) == 0;
	CHECK(solved);
	if (!solved) {
		printf("# %s\n", f.message);
		a->scene_free(s);
		return;
	}
	static render_job one, many[RENDER_THREADS];
	one.scene = s;
	render(&one);
	pthread_t t[RENDER_THREADS];
	int started = 0;
	for (int i = 0; i < RENDER_THREADS; i++) {
		many[i].scene = s;
		started += pthread_create(&t[i], NULL, render, &many[i]) == 0;
	}
	CHECK(started == RENDER_THREADS);
	int same = 1;
	for (int i = 0; i < started; i++) {
		pthread_join(t[i], NULL);
		same = same && many[i].moved == one.moved &&
		       memcmp(many[i].out, one.out, sizeof one.out) == 0;
	}
	printf("# %d of %d points moved; %d threads agree: %d\n", one.moved,
	       QUERIES, started, same);
	CHECK(one.moved > QUERIES / 20);
	CHECK(same);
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
	RUN(a_followed_block_is_carried_before_its_solve);
	RUN(a_solved_block_maps_the_target_to_the_source);
	RUN(a_solution_is_kept_and_read_again_bit_for_bit);
	RUN(blocks_on_one_bake_share_it);
	RUN(blocks_on_two_bakes_each_map_on_their_own);
	RUN(a_block_without_a_bake_uses_the_scenes_cached_one);
	RUN(a_shadow_point_is_lifted_a_voxel_along_the_turned_normal);
	RUN(failures_name_the_block_and_position);
	RUN(binding_errors_name_the_element_at_fault);
	RUN(blocks_move_one_light_for_different_objects);
	RUN(every_uncomputed_edit_is_warned_of_at_its_element);
	RUN(a_relative_bake_is_found_beside_the_scene);
	RUN(a_rotation_turns_a_vector);
	RUN(a_reflection_leaves_x_about_the_turned_normal);
	RUN(a_refraction_bends_by_snell_and_falls_back_on_total_reflection);
	RUN(an_eye_on_the_surface_keeps_its_own_direction_turned);
	RUN(render_threads_query_one_scene_at_once);
	fixture_cleanup();
	return harness_done();
}
