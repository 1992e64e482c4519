/* SPDX-License-Identifier: GPL-3.0-or-later */
/* libFuzzer target: the drape { } parser, and the writer on what parses.
 * Whatever parses must format, and the formatted text must parse back to
 * equal edits. */
#include "drape.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	drape_edit_list *l = NULL;
	drape_error e;
	if (drape_edits_parse((const char *)data, size, "fuzz", &l, &e) !=
	    DRAPE_OK)
		return 0;
	char *text = NULL;
	if (drape_edits_format(l, &text, &e) != DRAPE_OK)
		abort();
	drape_edit_list *m = NULL;
	if (drape_edits_parse(text, strlen(text), "fuzz-out", &m, &e) !=
	    DRAPE_OK)
		abort();
	if (drape_edit_list_count(l) != drape_edit_list_count(m))
		abort();
	for (size_t i = 0; i < drape_edit_list_count(l); i++)
		if (!drape_edit_equal(drape_edit_list_get(l, i),
		                      drape_edit_list_get(m, i)))
			abort();
	free(text);
	drape_edit_list_free(l);
	drape_edit_list_free(m);
	return 0;
}
