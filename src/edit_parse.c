/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The literal text form of drape { } blocks (.drape files): a tokenizer
 * over a byte range that need not be NUL-terminated, served to the
 * block's grammar (edit_grammar.c) as a drape_reader.  Every read is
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
	ps->st = err_fail_at(ps->err, DRAPE_E_INPUT, ps->name, line, column,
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
static int is_digit(char c)
{
	return c >= '0' && c <= '9';
}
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

static void scan_word(parser *ps, token *t)
{
	while (ps->p < ps->end && (is_alpha(*ps->p) || is_digit(*ps->p)))
		ps->p++;
	t->kind = T_WORD;
	t->len = (size_t)(ps->p - t->start);
}

/* The end of the number starting at ps->p, and how many digits it has:
 * [+-] digits [. digits] [e [+-] digits]. */
static const char *number_end(const parser *ps, int *digits)
{
	const char *q = ps->p;
	*digits = 0;
	if (*q == '-' || *q == '+')
		q++;
	while (q < ps->end && is_digit(*q))
		q++, (*digits)++;
	if (q < ps->end && *q == '.') {
		q++;
		while (q < ps->end && is_digit(*q))
			q++, (*digits)++;
	}
	if (*digits && q < ps->end && (*q == 'e' || *q == 'E')) {
		const char *r = q + 1;
		if (r < ps->end && (*r == '-' || *r == '+'))
			r++;
		if (r < ps->end && is_digit(*r)) {
			while (r < ps->end && is_digit(*r))
				r++;
			q = r;
		}
	}
	return q;
}

static void scan_number(parser *ps, token *t)
{
	char c = *ps->p, buf[64];
	int digits;
	const char *q = number_end(ps, &digits);
	size_t n = (size_t)(q - ps->p);
	if (!digits || n >= sizeof buf) {
		fail_at(ps, t->line, t->column,
		        digits ? "number too long%s"
		               : "expected a number after '%s'",
		        digits ? ""
		               : (c == '.'   ? "."
		                  : c == '-' ? "-"
		                             : "+"));
		t->kind = T_ERROR;
		return;
	}
	memcpy(buf, ps->p, n);
	buf[n] = '\0';
	errno = 0;
	t->number = strtod(buf, NULL);
	if (!isfinite(t->number)) {
		fail_at(ps, t->line, t->column, "number out of range%s", "");
		t->kind = T_ERROR;
		return;
	}
	ps->p = q;
	t->kind = T_NUMBER;
	t->len = n;
}

/* A quoted string, \" and \\ escaped, on one line; decoded into
 * ps->string. */
static void scan_string(parser *ps, token *t)
{
	ps->p++;
	size_t cap = 64, n = 0;
	char *s = malloc(cap);
	if (!s) {
		ps->st = err_fail(ps->err, DRAPE_E_NOMEM, "out of memory");
		t->kind = T_ERROR;
		return;
	}
	for (;;) {
		if (ps->p >= ps->end || *ps->p == '\n') {
			free(s);
			fail_at(ps, t->line, t->column, "unterminated string%s",
			        "");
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
				ps->st = err_fail(ps->err, DRAPE_E_NOMEM,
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
		scan_word(ps, t);
	} else if (is_digit(c) || c == '.' || c == '-' || c == '+') {
		scan_number(ps, t);
	} else if (c == '"') {
		scan_string(ps, t);
	} else if (c == '{' || c == '}' || c == '<' || c == '>' || c == ',') {
		ps->p++;
		t->kind = T_PUNCT;
		t->len = 1;
	} else {
		char what[8];
		snprintf(what, sizeof what,
		         (unsigned char)c < 0x20 || (unsigned char)c >= 0x7f
		             ? "\\x%02x"
		             : "%c",
		         (unsigned char)c);
		fail_at(ps, t->line, t->column, "unexpected character '%s'",
		        what);
		t->kind = T_ERROR;
	}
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
		snprintf(msg, sizeof msg, "expected '%c' %s, found %s", c,
		         after, quote(ps, q, sizeof q));
		return fail_here(ps, "%s", msg);
	}
	next(ps);
	return ps->st;
}

/* ---- the reader the grammar (edit_grammar.c) reads the text through --- */

static drape_status text_peek(void *user, drape_token *tok, drape_error *err)
{
	parser *ps = user;
	(void)err;
	if (ps->st)
		return ps->st;
	static const drape_token_kind kinds[] = {
	    [T_END] = DRAPE_TOKEN_END,      [T_WORD] = DRAPE_TOKEN_WORD,
	    [T_NUMBER] = DRAPE_TOKEN_OTHER, [T_STRING] = DRAPE_TOKEN_OTHER,
	    [T_PUNCT] = DRAPE_TOKEN_PUNCT,  [T_ERROR] = DRAPE_TOKEN_OTHER};
	tok->kind = kinds[ps->tok.kind];
	size_t n = ps->tok.len < sizeof tok->text - 1 ? ps->tok.len
	                                              : sizeof tok->text - 1;
	memcpy(tok->text, ps->tok.start, n);
	tok->text[n] = '\0';
	tok->pos = (drape_source_pos){ps->tok.line, ps->tok.column};
	return DRAPE_OK;
}

static drape_status text_skip(void *user, drape_error *err)
{
	parser *ps = user;
	(void)err;
	if (!ps->st)
		next(ps);
	return ps->st;
}

static drape_status text_number(void *user, const char *what, double *out,
                                drape_error *err)
{
	parser *ps = user;
	(void)err;
	if (ps->st)
		return ps->st;
	if (ps->tok.kind != T_NUMBER) {
		char msg[160], q[40];
		snprintf(msg, sizeof msg, "expected %s, found %s", what,
		         quote(ps, q, sizeof q));
		return fail_here(ps, "%s", msg);
	}
	*out = ps->tok.number;
	next(ps);
	return ps->st;
}

static drape_status text_vector(void *user, const char *after, double v[3],
                                drape_error *err)
{
	parser *ps = user;
	if (ps->st)
		return ps->st;
	if (!is_punct(ps, '<')) {
		char msg[160], q[40];
		snprintf(msg, sizeof msg,
		         "expected a vector <x, y, z> %s, found %s", after,
		         quote(ps, q, sizeof q));
		return fail_here(ps, "%s", msg);
	}
	next(ps);
	for (int k = 0; k < 3 && !ps->st; k++) {
		text_number(ps, "a number in the vector", &v[k], err);
		if (k < 2)
			expect_punct(ps, ',', "between vector components");
	}
	return expect_punct(ps, '>', "to close the vector");
}

static drape_status text_string(void *user, const char *what, char **out,
                                drape_error *err)
{
	parser *ps = user;
	(void)err;
	if (ps->st)
		return ps->st;
	if (ps->tok.kind != T_STRING)
		return fail_here(ps, "expected %s", what);
	char *s = ps->string;
	ps->string = NULL;
	next(ps);
	if (ps->st) { /* the token after the string was bad: no string out */
		free(s);
		return ps->st;
	}
	*out = s;
	return DRAPE_OK;
}

drape_status drape_edits_parse(const char *text, size_t size, const char *name,
                               drape_edit_list **out, drape_error *err)
{
	drape_error_clear(err);
	if (!out || (!text && size))
		return err_fail(err, DRAPE_E_INVALID, "no text or output");
	*out = NULL;
	parser ps = {.p = text,
	             .end = text + size,
	             .name = name ? name : "",
	             .line = 1,
	             .line_start = text,
	             .err = err};
	const drape_reader reader = {&ps,         text_peek,   text_skip,
	                             text_number, text_vector, text_string};
	drape_edit_list *l = drape_edit_list_new();
	if (!l)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	next(&ps);
	while (!ps.st && ps.tok.kind != T_END) {
		if (!is_word(&ps, "drape")) {
			char q[40];
			fail_here(&ps, "expected 'drape {', found %s",
			          quote(&ps, q, sizeof q));
			break;
		}
		drape_source_pos at = {ps.tok.line, ps.tok.column};
		if (drape_edit_list_count(l) >= EDIT_MAX_BLOCKS) {
			ps.st = err_fail_at(err, DRAPE_E_INPUT, ps.name,
			                    at.line, at.column,
			                    "more than %d drape blocks in one "
			                    "file",
			                    EDIT_MAX_BLOCKS);
			break;
		}
		next(&ps);
		drape_edit *e = NULL;
		if (ps.st ||
		    (ps.st = drape_edit_read(&reader, ps.name, at, &e, err)))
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
		return err_fail(err, DRAPE_E_INVALID, "no path");
	char *buf;
	size_t len;
	drape_status st = file_read_all(path, &buf, &len, err);
	if (st)
		return st;
	st = drape_edits_parse(buf, len, path, out, err);
	free(buf);
	return st;
}
