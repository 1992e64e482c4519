/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "harness.h"

#include "drape.h"
#include "error_internal.h"

#include <string.h>

TEST(clear_resets_everything)
{
	drape_error e;
	memset(&e, 0x55, sizeof e);
	drape_error_clear(&e);
	CHECK(e.code == DRAPE_OK);
	CHECK(e.line == 0 && e.column == 0);
	CHECK(e.file[0] == '\0' && e.message[0] == '\0');
	drape_error_clear(NULL); /* must not crash */
}

TEST(fail_returns_code_and_formats_message)
{
	drape_error e;
	CHECK(err_fail(&e, DRAPE_E_INPUT, "bad %s %d", "thing", 7) ==
	      DRAPE_E_INPUT);
	CHECK(e.code == DRAPE_E_INPUT);
	CHECK(strcmp(e.message, "bad thing 7") == 0);
	CHECK(e.file[0] == '\0');
	CHECK(err_fail(NULL, DRAPE_E_IO, "ignored") == DRAPE_E_IO);
}

TEST(format_includes_known_position_parts)
{
	drape_error e;
	char buf[256];
	err_fail_at(&e, DRAPE_E_INPUT, "edits.drape", 3, 14,
	            "expected a vector after 'drag'");
	drape_error_format(&e, buf, sizeof buf);
	CHECK(strcmp(buf, "edits.drape:3:14: expected a vector after 'drag'") ==
	      0);
	err_fail_at(&e, DRAPE_E_INPUT, "m.obj", 9, 0, "bad vertex");
	drape_error_format(&e, buf, sizeof buf);
	CHECK(strcmp(buf, "m.obj:9: bad vertex") == 0);
	err_fail_at(&e, DRAPE_E_IO, "m.obj", 0, 0, "cannot open");
	drape_error_format(&e, buf, sizeof buf);
	CHECK(strcmp(buf, "m.obj: cannot open") == 0);
	err_fail_at(&e, DRAPE_E_IO, "m.obj", -4, -2, "negative is unknown");
	CHECK(e.line == 0 && e.column == 0);
}

TEST(format_truncates_safely_and_reports_length)
{
	drape_error e;
	char buf[8];
	err_fail_at(&e, DRAPE_E_INPUT, "file.obj", 12, 3, "message");
	size_t n = drape_error_format(&e, buf, sizeof buf);
	CHECK(n == strlen("file.obj:12:3: message"));
	CHECK(strlen(buf) == 7);
	CHECK(memcmp(buf, "file.ob", 7) == 0);
	CHECK(drape_error_format(&e, NULL, 0) == n);
}

TEST(long_messages_are_cut_not_overflowed)
{
	drape_error e;
	char big[4 * DRAPE_ERROR_TEXT];
	memset(big, 'x', sizeof big - 1);
	big[sizeof big - 1] = '\0';
	err_fail_at(&e, DRAPE_E_INPUT, big, 1, 1, "%s", big);
	CHECK(strlen(e.file) == DRAPE_ERROR_TEXT - 1);
	CHECK(strlen(e.message) == DRAPE_ERROR_TEXT - 1);
}

TEST(empty_message_falls_back_to_status_name)
{
	drape_error e;
	char buf[64];
	err_fail(&e, DRAPE_E_NOMEM, "%s", "");
	drape_error_format(&e, buf, sizeof buf);
	CHECK(strcmp(buf, "out of memory") == 0);
}

TEST(status_names_are_distinct)
{
	const drape_status all[] = {
	    DRAPE_OK,      DRAPE_E_INVALID,   DRAPE_E_INPUT,   DRAPE_E_IO,
	    DRAPE_E_NOMEM, DRAPE_E_CANCELLED, DRAPE_E_INTERNAL};
	size_t n = sizeof all / sizeof all[0];
	for (size_t i = 0; i < n; i++)
		for (size_t j = i + 1; j < n; j++)
			CHECK(strcmp(drape_status_name(all[i]),
			             drape_status_name(all[j])) != 0);
	CHECK(strcmp(drape_status_name((drape_status)99), "unknown status") ==
	      0);
}

static int calls, cancel_at;
static int count_and_cancel(void *user, const char *phase, uint64_t done,
                            uint64_t total)
{
	(void)phase;
	(void)done;
	(void)total;
	*(int *)user += 1;
	return ++calls >= cancel_at;
}

TEST(progress_reports_and_cancels)
{
	int seen = 0;
	drape_progress p = {count_and_cancel, &seen};
	calls = 0;
	cancel_at = 3;
	CHECK(progress_report(&p, "grid", 0, 10) == 0);
	CHECK(progress_report(&p, "grid", 1, 10) == 0);
	CHECK(progress_report(&p, "grid", 2, 10) == 1);
	CHECK(seen == 3);
	CHECK(progress_report(NULL, "grid", 0, 0) == 0);
	drape_progress none = {NULL, NULL};
	CHECK(progress_report(&none, "grid", 0, 0) == 0);
}

TEST(version_matches_header)
{
	char expect[32];
	snprintf(expect, sizeof expect, "%d.%d.%d", DRAPE_VERSION_MAJOR,
	         DRAPE_VERSION_MINOR, DRAPE_VERSION_PATCH);
	CHECK(strcmp(drape_version(), expect) == 0);
}

int main(void)
{
	RUN(clear_resets_everything);
	RUN(fail_returns_code_and_formats_message);
	RUN(format_includes_known_position_parts);
	RUN(format_truncates_safely_and_reports_length);
	RUN(long_messages_are_cut_not_overflowed);
	RUN(empty_message_falls_back_to_status_name);
	RUN(status_names_are_distinct);
	RUN(progress_reports_and_cancels);
	RUN(version_matches_header);
	return harness_done();
}
