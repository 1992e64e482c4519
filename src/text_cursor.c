/* SPDX-License-Identifier: GPL-3.0-or-later */
/* A cursor over a text file's bytes with its line and column, for the
 * text mesh readers (OBJ, OFF, ASCII PLY and STL). */
#include "mesh.h"

#include <ctype.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

void text_init(text_cursor *c, const char *data, size_t size)
{
	/* a UTF-8 byte order mark, as some editors on Windows write it, is
	 * not text: the first line starts after it (its first vertex is not
	 * taken for an unknown keyword) */
	if (size >= 3 && (unsigned char)data[0] == 0xEF &&
	    (unsigned char)data[1] == 0xBB && (unsigned char)data[2] == 0xBF) {
		data += 3;
		size -= 3;
	}
	c->p = data;
	c->end = data + size;
	c->line = 1;
	c->line_start = data;
}

int text_column(const text_cursor *c)
{
	return (int)(c->p - c->line_start) + 1;
}

void text_skip_blanks(text_cursor *c)
{
	while (c->p < c->end &&
	       (*c->p == ' ' || *c->p == '\t' || *c->p == '\r' ||
	        *c->p == '\f' || *c->p == '\v'))
		c->p++;
	if (c->p < c->end && *c->p == '#')
		while (c->p < c->end && *c->p != '\n')
			c->p++;
}

void text_next_line(text_cursor *c)
{
	while (c->p < c->end && *c->p != '\n')
		c->p++;
	if (c->p < c->end) {
		c->p++;
		c->line++;
		c->line_start = c->p;
	}
}

void text_skip_space(text_cursor *c)
{
	for (;;) {
		text_skip_blanks(c);
		if (c->p < c->end && *c->p == '\n')
			text_next_line(c);
		else
			return;
	}
}

int text_at_line_end(const text_cursor *c)
{
	return c->p >= c->end || *c->p == '\n';
}

size_t text_word(text_cursor *c, char *buf, size_t size)
{
	text_skip_blanks(c);
	size_t n = 0;
	while (c->p < c->end && !isspace((unsigned char)*c->p)) {
		if (n + 1 < size)
			buf[n++] = *c->p;
		c->p++;
	}
	if (size)
		buf[n < size ? n : size - 1] = '\0';
	return n;
}

int text_double(text_cursor *c, double *out)
{
	text_skip_blanks(c);
	if (c->p >= c->end || isspace((unsigned char)*c->p))
		return 0;
	char *e;
	double v = strtod(c->p, &e);
	if (e == c->p || e > c->end ||
	    (e < c->end && !isspace((unsigned char)*e)))
		return 0;
	c->p = e;
	*out = v;
	return 1;
}

int text_ulong(text_cursor *c, unsigned long *out)
{
	text_skip_blanks(c);
	if (c->p >= c->end || !isdigit((unsigned char)*c->p))
		return 0;
	char *e;
	errno = 0;
	unsigned long v = strtoul(c->p, &e, 10);
	if (errno || e == c->p || e > c->end ||
	    (e < c->end && !isspace((unsigned char)*e)))
		return 0;
	c->p = e;
	*out = v;
	return 1;
}
