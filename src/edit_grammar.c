/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The grammar of the drape { } block: the one place that knows its
 * elements, their order and their ranges.
 *
 * It reads through a drape_reader and never sees characters: the literal
 * text form (edit_parse.c) and POV-Ray's own parser (povray-drape) are two
 * readers of it, so a block means the same in a .drape file and in a
 * scene, and its errors read the same.  A reader answers "the next token"
 * without reading it (one token of look-ahead, which is all the grammar
 * needs) and reads numbers, vectors and strings its own way; the grammar
 * checks what they must be (whole numbers, ranges, finite vectors).
 *
 * The first error stops the parse and is the one reported: it is the
 * cause, whatever follows it.
 */
#include "edit_internal.h"

#include "error_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct grammar {
	const drape_reader *r;
	const char *name;
	drape_error *err;
	drape_status st;
	drape_token tok; /* the token peek last showed */
} grammar;

static drape_status fail_at(grammar *g, drape_source_pos at, const char *fmt,
                            const char *arg)
{
	if (g->st)
		return g->st;
	char msg[DRAPE_ERROR_TEXT];
	snprintf(msg, sizeof msg, fmt, arg);
	return g->st = err_fail_at(g->err, DRAPE_E_INPUT, g->name, at.line,
	                           at.column, "%s", msg);
}

static drape_status fail_here(grammar *g, const char *fmt, const char *arg)
{
	return fail_at(g, g->tok.pos, fmt, arg);
}

/* A reader's own failure: it filled err; keep its status. */
static drape_status reader_failed(grammar *g, drape_status st)
{
	if (!g->st)
		g->st = st ? st : DRAPE_E_INPUT;
	return g->st;
}

static drape_status peek(grammar *g)
{
	if (g->st)
		return g->st;
	drape_status st = g->r->peek(g->r->user, &g->tok, g->err);
	return st ? reader_failed(g, st) : DRAPE_OK;
}

static drape_status skip(grammar *g)
{
	if (g->st)
		return g->st;
	drape_status st = g->r->skip(g->r->user, g->err);
	return st ? reader_failed(g, st) : DRAPE_OK;
}

static int is_word(const grammar *g, const char *w)
{
	return !g->st && g->tok.kind == DRAPE_TOKEN_WORD &&
	       strcmp(g->tok.text, w) == 0;
}

static int is_punct(const grammar *g, char c)
{
	return !g->st && g->tok.kind == DRAPE_TOKEN_PUNCT &&
	       g->tok.text[0] == c;
}

/* A short quote of the current token for messages. */
static const char *quote(const grammar *g, char *buf, size_t size)
{
	if (g->tok.kind == DRAPE_TOKEN_END)
		return "the end of the input";
	size_t n = strlen(g->tok.text);
	snprintf(buf, size, "'%.24s%s'", g->tok.text, n > 24 ? "..." : "");
	return buf;
}

/* Reads the punctuation c, which must come next. */
static drape_status expect_punct(grammar *g, char c, const char *after)
{
	if (peek(g))
		return g->st;
	if (!is_punct(g, c)) {
		char msg[160], q[40];
		snprintf(msg, sizeof msg, "expected '%c' %s, found %s", c,
		         after, quote(g, q, sizeof q));
		return fail_here(g, "%s", msg);
	}
	return skip(g);
}

static drape_status number(grammar *g, double *out, const char *what)
{
	if (g->st)
		return g->st;
	drape_status st = g->r->number(g->r->user, what, out, g->err);
	if (st)
		return reader_failed(g, st);
	if (!isfinite(*out))
		return fail_here(g, "%s is not finite", what);
	return DRAPE_OK;
}

static drape_status integer(grammar *g, int lo, int hi, int *out,
                            const char *what)
{
	if (peek(g))
		return g->st;
	drape_source_pos at = g->tok.pos;
	double v;
	if (number(g, &v, what))
		return g->st;
	if (v != floor(v) || v < lo || v > hi) {
		char msg[160];
		snprintf(msg, sizeof msg, "%s must be a whole number in %d..%d",
		         what, lo, hi);
		return fail_at(g, at, "%s", msg);
	}
	*out = (int)v;
	return DRAPE_OK;
}

static drape_status vector(grammar *g, double v[3], const char *after)
{
	if (peek(g))
		return g->st;
	drape_source_pos at = g->tok.pos;
	drape_status st = g->r->vector(g->r->user, after, v, g->err);
	if (st)
		return reader_failed(g, st);
	if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
		return fail_at(g, at, "the vector is not finite%s", "");
	return DRAPE_OK;
}

/* One or more comma-separated vectors into a growing array. */
static drape_status vector_list(grammar *g, double **out, size_t *count,
                                const char *after)
{
	size_t cap = 0;
	*out = NULL;
	*count = 0;
	for (;;) {
		if (*count == cap) {
			cap = cap ? 2 * cap : 8;
			if (cap > 1u << 20)
				return fail_here(g, "too many points%s", "");
			double *p = realloc(*out, 3 * cap * sizeof *p);
			if (!p)
				return g->st = err_fail(g->err, DRAPE_E_NOMEM,
				                        "out of memory");
			*out = p;
		}
		if (vector(g, *out + 3 * *count, after))
			return g->st;
		(*count)++;
		if (peek(g) || !is_punct(g, ','))
			return g->st;
		skip(g);
	}
}

/* The status of a builder call that failed. */
static drape_status built(grammar *g, drape_status st)
{
	if (st && !g->st)
		g->st = st;
	return g->st;
}

/* Reads the word the grammar just matched. */
static drape_source_pos take_word(grammar *g)
{
	drape_source_pos at = g->tok.pos;
	skip(g);
	return at;
}

static drape_status parse_sketch(grammar *g, drape_edit *e)
{
	drape_source_pos at = take_word(g);
	double *from = NULL, *to = NULL;
	size_t nf = 0, nt = 0;
	int samples = EDIT_DEFAULT_SKETCH_SAMPLES;
	expect_punct(g, '{', "after 'sketch'");
	if (!peek(g) && !is_word(g, "from"))
		fail_here(g, "expected 'from' to start a sketch%s", "");
	if (!g->st) {
		take_word(g);
		vector_list(g, &from, &nf, "after 'from'");
	}
	if (!g->st && !is_word(g, "to"))
		fail_here(g, "expected 'to' and the target curve%s", "");
	if (!g->st) {
		take_word(g);
		vector_list(g, &to, &nt, "after 'to'");
	}
	if (!g->st && is_word(g, "samples")) {
		take_word(g);
		integer(g, 2, EDIT_MAX_SKETCH_SAMPLES, &samples,
		        "the sample count");
	}
	expect_punct(g, '}', "to close the sketch");
	if (!g->st && (nf < 2 || nt < 2))
		fail_at(
		    g, at,
		    "a sketch needs at least two control points per curve%s",
		    "");
	if (!g->st &&
	    (nf > EDIT_MAX_SKETCH_POINTS || nt > EDIT_MAX_SKETCH_POINTS))
		fail_at(g, at,
		        "a sketch curve has at most 1024 control points%s", "");
	if (!g->st)
		built(g, drape_edit_add_sketch(e, from, nf, to, nt, samples,
		                               &at, g->err));
	free(from);
	free(to);
	return g->st;
}

/* shadow [light N], reflection, ...: 0 when the word names no component. */
static unsigned component_word(const grammar *g)
{
	for (unsigned i = 0; i < DRAPE_COMPONENT_COUNT; i++)
		if (is_word(g, drape_component_name(1u << i)))
			return 1u << i;
	return 0;
}

/* `object A, B, ...` after a component: the objects it is limited to. */
static drape_status parse_objects(grammar *g, drape_edit *e, unsigned component,
                                  int light)
{
	drape_source_pos at = take_word(g);
	char msg[200];
	if (!(component & EDIT_OBJECT_COMPONENTS)) {
		snprintf(
		    msg, sizeof msg,
		    "'object' limits a shadow, reflection, refraction or caustic "
		    "to named objects; a %s edit moves the whole %s",
		    drape_component_name(component),
		    drape_component_name(component));
		return fail_at(g, at, "%s", msg);
	}
	for (;;) {
		if (peek(g))
			return g->st;
		if (g->tok.kind != DRAPE_TOKEN_WORD) {
			char q[40];
			snprintf(msg, sizeof msg,
			         "expected the name of an object after "
			         "'object', found %s",
			         quote(g, q, sizeof q));
			return fail_here(g, "%s", msg);
		}
		drape_token name = g->tok;
		drape_error why;
		drape_status st = drape_edit_add_object(
		    e, component, light, name.text, &name.pos, &why);
		if (st == DRAPE_E_INVALID)
			return fail_at(g, name.pos, "%s", why.message);
		if (st)
			return g->st = err_fail(g->err, st, "%s", why.message);
		if (skip(g) || peek(g) || !is_punct(g, ','))
			return g->st;
		skip(g);
	}
}

static drape_status parse_component(grammar *g, drape_edit *e,
                                    unsigned component)
{
	drape_source_pos at = take_word(g);
	int light = 0;
	if (component == DRAPE_SHADOW && !peek(g) && is_word(g, "light")) {
		take_word(g);
		integer(g, 1, 1 << 20, &light, "a light number");
	}
	if (g->st)
		return g->st;
	/* one block moves a component whole or for named objects, not both */
	drape_source_pos before = drape_edit_component_pos(e, component, light);
	size_t had = drape_edit_objects(e, component, light, NULL, NULL);
	if (built(g,
	          drape_edit_add_component(e, component, light, &at, g->err)) ||
	    peek(g))
		return g->st;
	int objects = is_word(g, "object");
	if (before.line && (objects ? had == 0 : had > 0)) {
		char msg[200];
		snprintf(msg, sizeof msg,
		         "this block names the %s at %d:%d %s; one block moves "
		         "it whole or for named objects, not both",
		         drape_component_name(component), before.line,
		         before.column,
		         objects ? "without objects" : "for named objects");
		return fail_at(g, at, "%s", msg);
	}
	return objects ? parse_objects(g, e, component, light) : DRAPE_OK;
}

static drape_status parse_bake(grammar *g, drape_edit *e)
{
	drape_source_pos at = take_word(g);
	char *path = NULL;
	if (g->st)
		return g->st;
	drape_status st = g->r->string(
	    g->r->user, "a file name in quotes after 'bake'", &path, g->err);
	if (st) {
		free(path); /* NULL, unless a reader set it and then failed */
		return reader_failed(g, st);
	}
	if (e->bake)
		fail_at(g, at, "'bake' given twice in one block%s", "");
	else
		built(g, drape_edit_set_bake(e, path, &at, g->err));
	free(path);
	return g->st;
}

/* Whether the block already holds as many drags and pins as it may (then
 * the error, at the element that would pass the limit). */
static int block_full(grammar *g, const drape_edit *e, drape_source_pos at)
{
	if (drape_edit_constraint_count(e) < EDIT_MAX_CONSTRAINTS)
		return 0;
	fail_at(g, at, "%s",
	        "more than " EDIT_STR(EDIT_MAX_CONSTRAINTS) " drags and pins "
	                                                    "in one block");
	return 1;
}

static drape_status parse_drag(grammar *g, drape_edit *e)
{
	drape_source_pos at = take_word(g);
	double a[3], b[3];
	vector(g, a, "after 'drag'");
	expect_punct(g, ',', "between the drag's two points");
	vector(g, b, "as the drag's target");
	if (g->st)
		return g->st;
	if (block_full(g, e, at))
		return g->st;
	return built(g, drape_edit_add_drag(e, a, b, &at, g->err));
}

static drape_status parse_pin(grammar *g, drape_edit *e)
{
	drape_source_pos at = take_word(g);
	double a[3];
	if (vector(g, a, "after 'pin'"))
		return g->st;
	if (block_full(g, e, at))
		return g->st;
	return built(g, drape_edit_add_pin(e, a, &at, g->err));
}

static drape_status parse_region(grammar *g, drape_edit *e)
{
	if (e->region.present)
		return fail_here(g, "only one region per block%s", "");
	drape_source_pos at = take_word(g);
	double c[3], r = 0;
	expect_punct(g, '{', "after 'region'");
	vector(g, c, "as the region's centre");
	expect_punct(g, ',', "between the region's centre and radius");
	if (peek(g))
		return g->st;
	drape_source_pos rat = g->tok.pos;
	if (number(g, &r, "the region's radius"))
		return g->st;
	if (!(r > 0))
		return fail_at(g, rat, "the region's radius must be positive%s",
		               "");
	int geodesic = !peek(g) && is_word(g, "geodesic");
	if (geodesic)
		take_word(g);
	expect_punct(g, '}', "to close the region");
	if (g->st)
		return g->st;
	return built(g, drape_edit_set_region(e, c, r, geodesic, &at, g->err));
}

static drape_status parse_weights(grammar *g, drape_edit *e)
{
	double d = e->w_distance, s = e->w_surface;
	take_word(g);
	expect_punct(g, '{', "after 'weights'");
	while (!peek(g) && !is_punct(g, '}')) {
		drape_source_pos at = g->tok.pos;
		double *w = is_word(g, "distance")  ? &d
		            : is_word(g, "surface") ? &s
		                                    : NULL;
		if (!w)
			return fail_here(g,
			                 "expected 'distance', 'surface' or "
			                 "'}' in weights%s",
			                 "");
		take_word(g);
		if (number(g, w, "a weight"))
			return g->st;
		if (!(*w >= 0 && *w <= 1))
			return fail_at(g, at, "weights must be in [0, 1]%s",
			               "");
	}
	expect_punct(g, '}', "to close the weights");
	if (g->st)
		return g->st;
	return built(g, drape_edit_set_weights(e, d, s, g->err));
}

/* follow NAME: the block's positions move with that object. */
static drape_status parse_follow(grammar *g, drape_edit *e)
{
	drape_source_pos at = take_word(g);
	if (peek(g))
		return g->st;
	if (g->tok.kind != DRAPE_TOKEN_WORD) {
		char q[40], msg[200];
		snprintf(
		    msg, sizeof msg,
		    "expected the name of an object after 'follow', found %s",
		    quote(g, q, sizeof q));
		return fail_here(g, "%s", msg);
	}
	drape_token name = g->tok;
	if (e->follow)
		return fail_at(g, at, "'follow' given twice in one block%s",
		               "");
	drape_error why;
	drape_status st = drape_edit_set_follow(e, name.text, &at, &why);
	if (st == DRAPE_E_INVALID)
		return fail_at(g, name.pos, "%s", why.message);
	if (st)
		return g->st = err_fail(g->err, st, "%s", why.message);
	skip(g);
	return g->st;
}

static drape_status parse_vcycles(grammar *g, drape_edit *e)
{
	int v;
	take_word(g);
	if (integer(g, 1, 1000, &v, "the V-cycle count"))
		return g->st;
	return built(g, drape_edit_set_vcycles(e, v, g->err));
}

static const struct {
	const char *word;
	drape_status (*parse)(grammar *, drape_edit *);
} elements[] = {{"bake", parse_bake},       {"drag", parse_drag},
                {"pin", parse_pin},         {"region", parse_region},
                {"sketch", parse_sketch},   {"weights", parse_weights},
                {"vcycles", parse_vcycles}, {"follow", parse_follow}};

static drape_status unknown_element(grammar *g)
{
	char q[40], msg[320];
	const char *what = quote(g, q, sizeof q);
	if (g->tok.kind == DRAPE_TOKEN_WORD)
		snprintf(
		    msg, sizeof msg,
		    "unknown element %s in a drape block (expected bake, "
		    "shadow, reflection, refraction, texture, caustic, "
		    "indirect, follow, drag, pin, region, sketch, weights, "
		    "vcycles or '}')",
		    what);
	else
		snprintf(
		    msg, sizeof msg,
		    "unexpected %s in a drape block (expected bake, shadow, "
		    "reflection, refraction, texture, caustic, indirect, "
		    "follow, drag, pin, region, sketch, weights, vcycles or "
		    "'}')",
		    what);
	return fail_here(g, "%s", msg);
}

/* One element at the current token. */
static drape_status parse_element(grammar *g, drape_edit *e)
{
	unsigned component = component_word(g);
	if (component)
		return parse_component(g, e, component);
	if (is_word(g, "light"))
		return fail_here(g, "'light N' goes right after 'shadow'%s",
		                 "");
	for (size_t i = 0; i < sizeof elements / sizeof elements[0]; i++)
		if (is_word(g, elements[i].word))
			return elements[i].parse(g, e);
	return unknown_element(g);
}

drape_status drape_edit_read(const drape_reader *reader, const char *name,
                             drape_source_pos at, drape_edit **out,
                             drape_error *err)
{
	drape_error_clear(err);
	if (!reader || !reader->peek || !reader->skip || !reader->number ||
	    !reader->vector || !reader->string || !out)
		return err_fail(err, DRAPE_E_INVALID, "no reader or output");
	*out = NULL;
	grammar g = {.r = reader, .name = name ? name : "", .err = err};
	drape_edit *e = drape_edit_new();
	if (!e)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	edit_set_pos(e, at.line, at.column);
	expect_punct(&g, '{', "after 'drape'");
	while (!peek(&g) && !is_punct(&g, '}')) {
		if (g.tok.kind == DRAPE_TOKEN_END) {
			fail_at(&g, at,
			        "this drape block is not closed with '}'%s",
			        "");
			break;
		}
		parse_element(&g, e);
	}
	skip(&g); /* past '}' */
	if (!g.st && !e->components)
		fail_at(&g, at,
		        "the block names no component (shadow, reflection, "
		        "refraction, texture, caustic or indirect)%s",
		        "");
	if (g.st) {
		drape_edit_free(e);
		return g.st;
	}
	*out = e;
	return DRAPE_OK;
}
