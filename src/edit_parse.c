/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The literal form of drape { } blocks.  A hand-written recursive-descent
 * parser over a byte range that need not be NUL-terminated: every read is
 * bounds-checked, so truncated or hostile input only ever produces an
 * error with its line and column.
 */
#include "edit_internal.h"

#include "atomic_file.h"
#include "error_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum { T_END, T_WORD, T_NUMBER, T_STRING, T_PUNCT, T_ERROR } tok_kind;

typedef struct token {
	tok_kind kind;
	const char *start;
	size_t len;
	double number;
	int line, column;
} token;

typedef struct parser {
	const char *p, *end;
	const char *name;
	int line;
	const char *line_start;
	token tok; /* current token */
	drape_error *err;
	drape_status st;
	char *string; /* the last string literal, decoded */
} parser;

static drape_status fail_at(parser *ps, int line, int column, const char *fmt,
                            const char *arg)
{
	if (ps->st)
		return ps->st; /* keep the first error: it is the cause */
	char msg[DRAPE_ERROR_TEXT];
	snprintf(msg, sizeof msg, fmt, arg);
	ps->st = drape_fail_at(ps->err, DRAPE_E_INPUT, ps->name, line, column,
	                       "%s", msg);
	return ps->st;
}

static drape_status fail_here(parser *ps, const char *fmt, const char *arg)
{
	return fail_at(ps, ps->tok.line, ps->tok.column, fmt, arg);
}

static int is_space(char c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' ||
	       c == '\v';
}
static int is_digit(char c) { return c >= '0' && c <= '9'; }
static int is_alpha(char c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

static void advance_char(parser *ps)
{
	if (*ps->p == '\n') {
		ps->line++;
		ps->line_start = ps->p + 1;
	}
	ps->p++;
}

/* Skips blanks and comments; fails on an unterminated block comment. */
static int skip_space(parser *ps)
{
	while (ps->p < ps->end) {
		if (is_space(*ps->p)) {
			advance_char(ps);
		} else if (*ps->p == '/' && ps->p + 1 < ps->end &&
		           ps->p[1] == '/') {
			while (ps->p < ps->end && *ps->p != '\n')
				ps->p++;
		} else if (*ps->p == '/' && ps->p + 1 < ps->end &&
		           ps->p[1] == '*') {
			int line = ps->line,
			    col = (int)(ps->p - ps->line_start) + 1;
			ps->p += 2;
			for (;;) {
				if (ps->p + 1 >= ps->end) {
					ps->p = ps->end;
					fail_at(ps, line, col,
					        "unterminated comment%s", "");
					return -1;
				}
				if (ps->p[0] == '*' && ps->p[1] == '/') {
					ps->p += 2;
					break;
				}
				advance_char(ps);
			}
		} else {
			break;
		}
	}
	return 0;
}

/* Reads the next token into ps->tok. */
static void next(parser *ps)
{
	token *t = &ps->tok;
	if (skip_space(ps)) {
		t->kind = T_ERROR;
		return;
	}
	t->start = ps->p;
	t->line = ps->line;
	t->column = (int)(ps->p - ps->line_start) + 1;
	t->len = 0;
	if (ps->p >= ps->end) {
		t->kind = T_END;
		return;
	}
	char c = *ps->p;
	if (is_alpha(c)) {
		while (ps->p < ps->end && (is_alpha(*ps->p) || is_digit(*ps->p)))
			ps->p++;
		t->kind = T_WORD;
		t->len = (size_t)(ps->p - t->start);
		return;
	}
	if (is_digit(c) || c == '.' || c == '-' || c == '+') {
		char buf[64];
		size_t n = 0;
		const char *q = ps->p;
		if (*q == '-' || *q == '+')
			q++;
		int digits = 0;
		while (q < ps->end && is_digit(*q))
			q++, digits++;
		if (q < ps->end && *q == '.') {
			q++;
			while (q < ps->end && is_digit(*q))
				q++, digits++;
		}
		if (digits && q < ps->end && (*q == 'e' || *q == 'E')) {
			const char *r = q + 1;
			if (r < ps->end && (*r == '-' || *r == '+'))
				r++;
			if (r < ps->end && is_digit(*r)) {
				while (r < ps->end && is_digit(*r))
					r++;
				q = r;
			}
		}
		n = (size_t)(q - ps->p);
		if (!digits || n >= sizeof buf) {
			fail_at(ps, t->line, t->column,
			        digits ? "number too long%s"
			               : "expected a number after '%s'",
			        digits ? "" : (c == '.' ? "." : c == '-' ? "-" : "+"));
			t->kind = T_ERROR;
			return;
		}
		memcpy(buf, ps->p, n);
		buf[n] = '\0';
		errno = 0;
		t->number = strtod(buf, NULL);
		if (!isfinite(t->number)) {
			fail_at(ps, t->line, t->column, "number out of range%s",
			        "");
			t->kind = T_ERROR;
			return;
		}
		ps->p = q;
		t->kind = T_NUMBER;
		t->len = n;
		return;
	}
	if (c == '"') {
		ps->p++;
		size_t cap = 64, n = 0;
		char *s = malloc(cap);
		if (!s) {
			ps->st = drape_fail(ps->err, DRAPE_E_NOMEM, "out of memory");
			t->kind = T_ERROR;
			return;
		}
		for (;;) {
			if (ps->p >= ps->end || *ps->p == '\n') {
				free(s);
				fail_at(ps, t->line, t->column,
				        "unterminated string%s", "");
				t->kind = T_ERROR;
				return;
			}
			char ch = *ps->p++;
			if (ch == '"')
				break;
			if (ch == '\\' && ps->p < ps->end &&
			    (*ps->p == '"' || *ps->p == '\\'))
				ch = *ps->p++;
			if (n + 2 > cap) {
				char *b = realloc(s, cap * 2);
				if (!b) {
					free(s);
					ps->st = drape_fail(ps->err, DRAPE_E_NOMEM,
					                    "out of memory");
					t->kind = T_ERROR;
					return;
				}
				s = b;
				cap *= 2;
			}
			s[n++] = ch;
		}
		s[n] = '\0';
		free(ps->string);
		ps->string = s;
		t->kind = T_STRING;
		t->len = (size_t)(ps->p - t->start);
		return;
	}
	if (c == '{' || c == '}' || c == '<' || c == '>' || c == ',') {
		ps->p++;
		t->kind = T_PUNCT;
		t->len = 1;
		return;
	}
	char what[8];
	snprintf(what, sizeof what, (unsigned char)c < 0x20 ||
	                                    (unsigned char)c >= 0x7f
	                                ? "\\x%02x"
	                                : "%c",
	         (unsigned char)c);
	fail_at(ps, t->line, t->column, "unexpected character '%s'", what);
	t->kind = T_ERROR;
}

static int is_word(const parser *ps, const char *w)
{
	return ps->tok.kind == T_WORD && ps->tok.len == strlen(w) &&
	       memcmp(ps->tok.start, w, ps->tok.len) == 0;
}

static int is_punct(const parser *ps, char c)
{
	return ps->tok.kind == T_PUNCT && ps->tok.start[0] == c;
}

/* A short quote of the current token for messages. */
static const char *quote(const parser *ps, char *buf, size_t size)
{
	if (ps->tok.kind == T_END)
		return "the end of the input";
	size_t n = ps->tok.len < 24 ? ps->tok.len : 24;
	snprintf(buf, size, "'%.*s%s'", (int)n, ps->tok.start,
	         ps->tok.len > n ? "..." : "");
	return buf;
}

static drape_status expect_punct(parser *ps, char c, const char *after)
{
	if (ps->st)
		return ps->st;
	if (!is_punct(ps, c)) {
		char msg[96], q[40];
		snprintf(msg, sizeof msg, "expected '%c' %s, found %s", c, after,
		         quote(ps, q, sizeof q));
		return fail_here(ps, "%s", msg);
	}
	next(ps);
	return ps->st;
}

static drape_status number(parser *ps, double *out, const char *what)
{
	if (ps->st)
		return ps->st;
	if (ps->tok.kind != T_NUMBER) {
		char msg[96], q[40];
		snprintf(msg, sizeof msg, "expected %s, found %s", what,
		         quote(ps, q, sizeof q));
		return fail_here(ps, "%s", msg);
	}
	*out = ps->tok.number;
	next(ps);
	return ps->st;
}

static drape_status integer(parser *ps, int lo, int hi, int *out,
                            const char *what)
{
	if (ps->st)
		return ps->st;
	int line = ps->tok.line, col = ps->tok.column;
	double v;
	if (number(ps, &v, what))
		return ps->st;
	if (v != floor(v) || v < lo || v > hi) {
		char msg[96];
		snprintf(msg, sizeof msg, "%s must be a whole number in %d..%d",
		         what, lo, hi);
		return fail_at(ps, line, col, "%s", msg);
	}
	*out = (int)v;
	return DRAPE_OK;
}

static drape_status vector(parser *ps, double v[3], const char *after)
{
	if (ps->st)
		return ps->st;
	if (!is_punct(ps, '<')) {
		char msg[96], q[40];
		snprintf(msg, sizeof msg, "expected a vector <x, y, z> %s, found %s",
		         after, quote(ps, q, sizeof q));
		return fail_here(ps, "%s", msg);
	}
	next(ps);
	for (int k = 0; k < 3 && !ps->st; k++) {
		number(ps, &v[k], "a number in the vector");
		if (k < 2)
			expect_punct(ps, ',', "between vector components");
	}
	return expect_punct(ps, '>', "to close the vector");
}

/* One or more comma-separated vectors into a growing array. */
static drape_status vector_list(parser *ps, double **out, size_t *count,
                                const char *after)
{
	size_t cap = 0;
	*out = NULL;
	*count = 0;
	for (;;) {
		if (*count == cap) {
			cap = cap ? 2 * cap : 8;
			if (cap > 1u << 20)
				return fail_here(ps, "too many points%s", "");
			double *p = realloc(*out, 3 * cap * sizeof *p);
			if (!p)
				return ps->st = drape_fail(ps->err, DRAPE_E_NOMEM,
				                           "out of memory");
			*out = p;
		}
		if (vector(ps, *out + 3 * *count, after))
			return ps->st;
		(*count)++;
		if (!is_punct(ps, ','))
			return DRAPE_OK;
		next(ps);
	}
}

static drape_status parse_sketch(parser *ps, drape_edit *e)
{
	drape_source_pos pos = {ps->tok.line, ps->tok.column};
	next(ps);
	double *from = NULL, *to = NULL;
	size_t nf = 0, nt = 0;
	int samples = EDIT_DEFAULT_SKETCH_SAMPLES;
	expect_punct(ps, '{', "after 'sketch'");
	if (!ps->st && !is_word(ps, "from"))
		fail_here(ps, "expected 'from' to start a sketch%s", "");
	if (!ps->st) {
		next(ps);
		vector_list(ps, &from, &nf, "after 'from'");
	}
	if (!ps->st && !is_word(ps, "to"))
		fail_here(ps, "expected 'to' and the target curve%s", "");
	if (!ps->st) {
		next(ps);
		vector_list(ps, &to, &nt, "after 'to'");
	}
	if (!ps->st && is_word(ps, "samples")) {
		next(ps);
		integer(ps, 2, EDIT_MAX_SKETCH_SAMPLES, &samples,
		        "the sample count");
	}
	expect_punct(ps, '}', "to close the sketch");
	if (!ps->st && (nf < 2 || nt < 2))
		fail_at(ps, pos.line, pos.column,
		        "a sketch needs at least two control points per curve%s",
		        "");
	if (!ps->st && (nf > EDIT_MAX_SKETCH_POINTS || nt > EDIT_MAX_SKETCH_POINTS))
		fail_at(ps, pos.line, pos.column,
		        "a sketch curve has at most 1024 control points%s", "");
	if (!ps->st && drape_edit_add_sketch(e, from, nf, to, nt, samples,
	                                     &pos, ps->err))
		ps->st = ps->err ? ps->err->code : DRAPE_E_NOMEM;
	free(from);
	free(to);
	return ps->st;
}

static const struct {
	const char *word;
	unsigned bit;
} components[] = {{"shadow", DRAPE_SHADOW},     {"reflection", DRAPE_REFLECTION},
                  {"refraction", DRAPE_REFRACTION}, {"texture", DRAPE_TEXTURE},
                  {"caustic", DRAPE_CAUSTIC},   {"indirect", DRAPE_INDIRECT}};

static drape_status parse_item(parser *ps, drape_edit *e)
{
	drape_source_pos pos = {ps->tok.line, ps->tok.column};
	for (size_t i = 0; i < sizeof components / sizeof components[0]; i++) {
		if (!is_word(ps, components[i].word))
			continue;
		next(ps);
		int light = 0;
		if (components[i].bit == DRAPE_SHADOW && is_word(ps, "light")) {
			next(ps);
			integer(ps, 1, 1 << 20, &light, "a light number");
		}
		if (!ps->st &&
		    drape_edit_add_component(e, components[i].bit, light, ps->err))
			ps->st = ps->err ? ps->err->code : DRAPE_E_NOMEM;
		return ps->st;
	}
	if (is_word(ps, "light"))
		return fail_here(ps, "'light N' goes right after 'shadow'%s", "");
	if (is_word(ps, "bake")) {
		next(ps);
		if (ps->tok.kind != T_STRING)
			return fail_here(ps, "expected a file name in quotes after "
			                     "'bake'%s",
			                 "");
		if (e->bake)
			return fail_at(ps, pos.line, pos.column,
			               "'bake' given twice in one block%s", "");
		if (drape_edit_set_bake(e, ps->string, ps->err))
			return ps->st = ps->err ? ps->err->code : DRAPE_E_INPUT;
		next(ps);
		return ps->st;
	}
	if (is_word(ps, "drag")) {
		double a[3], b[3];
		next(ps);
		vector(ps, a, "after 'drag'");
		expect_punct(ps, ',', "between the drag's two points");
		vector(ps, b, "as the drag's target");
		if (!ps->st && drape_edit_add_drag(e, a, b, &pos, ps->err))
			ps->st = ps->err ? ps->err->code : DRAPE_E_NOMEM;
		return ps->st;
	}
	if (is_word(ps, "pin")) {
		double a[3];
		next(ps);
		vector(ps, a, "after 'pin'");
		if (!ps->st && drape_edit_add_pin(e, a, &pos, ps->err))
			ps->st = ps->err ? ps->err->code : DRAPE_E_NOMEM;
		return ps->st;
	}
	if (is_word(ps, "region")) {
		double c[3], r = 0;
		int geodesic = 0;
		if (e->region.present)
			return fail_here(ps, "only one region per block%s", "");
		next(ps);
		expect_punct(ps, '{', "after 'region'");
		vector(ps, c, "as the region's centre");
		expect_punct(ps, ',', "between the region's centre and radius");
		int rline = ps->tok.line, rcol = ps->tok.column;
		number(ps, &r, "the region's radius");
		if (!ps->st && !(r > 0))
			return fail_at(ps, rline, rcol,
			               "the region's radius must be positive%s", "");
		if (!ps->st && is_word(ps, "geodesic")) {
			geodesic = 1;
			next(ps);
		}
		expect_punct(ps, '}', "to close the region");
		if (!ps->st &&
		    drape_edit_set_region(e, c, r, geodesic, &pos, ps->err))
			ps->st = ps->err ? ps->err->code : DRAPE_E_INPUT;
		return ps->st;
	}
	if (is_word(ps, "sketch"))
		return parse_sketch(ps, e);
	if (is_word(ps, "weights")) {
		double d = e->w_distance, s = e->w_surface;
		next(ps);
		expect_punct(ps, '{', "after 'weights'");
		while (!ps->st && !is_punct(ps, '}')) {
			int line = ps->tok.line, col = ps->tok.column;
			double *w = is_word(ps, "distance") ? &d
			            : is_word(ps, "surface") ? &s
			                                     : NULL;
			if (!w)
				return fail_here(ps, "expected 'distance', 'surface' "
				                     "or '}' in weights%s",
				                 "");
			next(ps);
			number(ps, w, "a weight");
			if (!ps->st && !(*w >= 0 && *w <= 1))
				return fail_at(ps, line, col,
				               "weights must be in [0, 1]%s", "");
		}
		expect_punct(ps, '}', "to close the weights");
		if (!ps->st)
			drape_edit_set_weights(e, d, s, NULL);
		return ps->st;
	}
	if (is_word(ps, "vcycles")) {
		int v;
		next(ps);
		if (!integer(ps, 1, 1000, &v, "the V-cycle count"))
			drape_edit_set_vcycles(e, v, NULL);
		return ps->st;
	}
	char q[40], msg[200];
	snprintf(msg, sizeof msg,
	         "unexpected %s in a drape block (expected bake, shadow, "
	         "reflection, refraction, texture, caustic, indirect, drag, "
	         "pin, region, sketch, weights, vcycles or '}')",
	         quote(ps, q, sizeof q));
	return fail_here(ps, "%s", msg);
}

static drape_status parse_block(parser *ps, drape_edit **out)
{
	drape_edit *e = drape_edit_new();
	if (!e)
		return ps->st = drape_fail(ps->err, DRAPE_E_NOMEM, "out of memory");
	int line = ps->tok.line, col = ps->tok.column;
	edit_set_pos(e, line, col);
	next(ps);
	expect_punct(ps, '{', "after 'drape'");
	while (!ps->st && !is_punct(ps, '}')) {
		if (ps->tok.kind == T_END) {
			fail_at(ps, line, col,
			        "this drape block is not closed with '}'%s", "");
			break;
		}
		parse_item(ps, e);
	}
	if (!ps->st)
		next(ps); /* past '}' */
	if (!ps->st && !e->components)
		fail_at(ps, line, col,
		        "the block names no component (shadow, reflection, "
		        "refraction, texture, caustic or indirect)%s",
		        "");
	if (ps->st) {
		drape_edit_free(e);
		return ps->st;
	}
	*out = e;
	return DRAPE_OK;
}

drape_status drape_edits_parse(const char *text, size_t size,
                               const char *name, drape_edit_list **out,
                               drape_error *err)
{
	drape_error_clear(err);
	if (!out || (!text && size))
		return drape_fail(err, DRAPE_E_INVALID, "no text or output");
	*out = NULL;
	parser ps = {.p = text, .end = text + size, .name = name ? name : "",
	             .line = 1, .line_start = text, .err = err};
	drape_edit_list *l = drape_edit_list_new();
	if (!l)
		return drape_fail(err, DRAPE_E_NOMEM, "out of memory");
	next(&ps);
	while (!ps.st && ps.tok.kind != T_END) {
		if (!is_word(&ps, "drape")) {
			char q[40];
			fail_here(&ps, "expected 'drape {', found %s",
			          quote(&ps, q, sizeof q));
			break;
		}
		drape_edit *e = NULL;
		if (parse_block(&ps, &e))
			break;
		if (drape_edit_list_add(l, e, err)) {
			drape_edit_free(e);
			ps.st = DRAPE_E_NOMEM;
		}
	}
	free(ps.string);
	if (ps.st) {
		drape_edit_list_free(l);
		return ps.st;
	}
	*out = l;
	return DRAPE_OK;
}

drape_status drape_edits_read(const char *path, drape_edit_list **out,
                              drape_error *err)
{
	drape_error_clear(err);
	if (!path || !out)
		return drape_fail(err, DRAPE_E_INVALID, "no path");
	char *buf;
	size_t len;
	drape_status st = drape_read_file(path, &buf, &len, err);
	if (st)
		return st;
	st = drape_edits_parse(buf, len, path, out, err);
	free(buf);
	return st;
}
