/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "memory_budget.h"

#include "error_internal.h"

#include <unistd.h>

drape_status memory_budget_check(double need, const char *what,
                                 const char *advice, drape_error *err)
{
	long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
	if (pages <= 0 || page <= 0)
		return DRAPE_OK; /* unknown: let the allocation decide */
	double have = (double)pages * (double)page;
	if (need <= BUDGET_MEMORY_SHARE * have)
		return DRAPE_OK;
	return err_fail(err, DRAPE_E_INPUT,
	                "%s needs about %.1f GB; the machine has %.1f GB: %s",
	                what, need / 1e9, have / 1e9, advice);
}
