/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A tiny unit-test harness that speaks TAP, so that automake's tap-driver
 * counts every case.  Usage:
 *
 *   TEST(name) { CHECK(x == 1); CHECK_NEAR(a, b, 1e-6); }
 *   int main(void) { RUN(name); return harness_done(); }
 */
#ifndef DRAPE_TEST_HARNESS_H
#define DRAPE_TEST_HARNESS_H

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int harness_cases, harness_failed_cases, harness_case_failed;

#define TEST(name) static void name(void)

#define CHECK(cond)                                                            \
	do {                                                                   \
		if (!(cond)) {                                                 \
			printf("# %s:%d: CHECK(%s) failed\n", __FILE__,        \
			       __LINE__, #cond);                               \
			harness_case_failed = 1;                               \
		}                                                              \
	} while (0)

#define CHECK_NEAR(a, b, tol)                                                  \
	do {                                                                   \
		double ha_ = (double)(a), hb_ = (double)(b);                   \
		if (!(fabs(ha_ - hb_) <= (tol))) {                             \
			printf("# %s:%d: %s = %.9g, %s = %.9g, "               \
			       "|diff| > %g\n",                                \
			       __FILE__, __LINE__, #a, ha_, #b, hb_,           \
			       (double)(tol));                                 \
			harness_case_failed = 1;                               \
		}                                                              \
	} while (0)

#define CHECK_STR_CONTAINS(hay, needle)                                        \
	do {                                                                   \
		const char *hh_ = (hay), *hn_ = (needle);                      \
		if (!hh_ || !strstr(hh_, hn_)) {                               \
			printf("# %s:%d: \"%s\" does not contain \"%s\"\n",    \
			       __FILE__, __LINE__, hh_ ? hh_ : "(null)", hn_); \
			harness_case_failed = 1;                               \
		}                                                              \
	} while (0)

/* The larger of a running maximum and d, where a NaN sticks: a loop
 * written `worst = d > worst ? d : worst` lets a NaN through unseen, and
 * a check of the maximum then passes on non-finite output. */
static inline double worse(double worst, double d)
{
	if (isnan(worst))
		return worst;
	return d <= worst ? worst : d;
}

/* A whole file, malloc'ed (NULL when it cannot be read). */
static inline char *slurp(const char *path, size_t *size)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fseek(f, 0, SEEK_SET);
	char *p = malloc(n > 0 ? (size_t)n : 1);
	*size = p ? fread(p, 1, n > 0 ? (size_t)n : 0, f) : 0;
	fclose(f);
	return p;
}

#define RUN(name)                                                              \
	do {                                                                   \
		harness_case_failed = 0;                                       \
		name();                                                        \
		harness_cases++;                                               \
		if (harness_case_failed)                                       \
			harness_failed_cases++;                                \
		printf("%s %d - %s\n", harness_case_failed ? "not ok" : "ok",  \
		       harness_cases, #name);                                  \
		fflush(stdout);                                                \
	} while (0)

/* A case for a bar not met yet: reported as TAP "# TODO" (automake counts
 * it as an expected failure, and a pass as XPASS, which the test command
 * treats as a failure so that the marker gets removed). */
#define RUN_TODO(name, why)                                                    \
	do {                                                                   \
		harness_case_failed = 0;                                       \
		name();                                                        \
		harness_cases++;                                               \
		printf("%s %d - %s # TODO %s\n",                               \
		       harness_case_failed ? "not ok" : "ok", harness_cases,   \
		       #name, why);                                            \
		fflush(stdout);                                                \
	} while (0)

/* Removes a folder of plain files (the tests' scratch folders). */
static inline int harness_remove_dir(const char *dir)
{
	DIR *d = opendir(dir);
	if (!d)
		return -1;
	struct dirent *e;
	char path[1024];
	while ((e = readdir(d)))
		if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) {
			snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
			unlink(path);
		}
	closedir(d);
	return rmdir(dir);
}

static inline int harness_done(void)
{
	printf("1..%d\n", harness_cases);
	return harness_failed_cases ? 1 : 0;
}

#endif
