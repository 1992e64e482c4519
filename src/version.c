/* SPDX-License-Identifier: GPL-3.0-or-later */
#include "drape.h"

#define STR2(x) #x
#define STR(x) STR2(x)

const char *drape_version(void)
{
	return STR(DRAPE_VERSION_MAJOR) "." STR(DRAPE_VERSION_MINOR) "." STR(
	    DRAPE_VERSION_PATCH);
}
