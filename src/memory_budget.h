/* SPDX-License-Identifier: GPL-3.0-or-later */
/* How much memory a piece of work may ask for, so that work that would not
 * fit is refused before it starts, with the estimate, rather than ending
 * after minutes in an allocation failure or the kernel's OOM killer. */
#ifndef DRAPE_MEMORY_BUDGET_H
#define DRAPE_MEMORY_BUDGET_H

#include "drape.h"

/* Measured peaks, per unit of work (doc/bake.md, "Memory"):
 * a narrow-band voxel while the closest-point grid is built (a unit plane
 * at 1024 and 2048: 81 and 75 bytes), a deformation point candidate while
 * the hierarchy is sampled (3 M points, 50 M candidates: 5.46 GB), and a
 * surface sample while a scene is scanned and its grid refined (a sphere
 * on a plane at 512 and 1024, beside their grids: 170 and 125 bytes). */
#define BUDGET_BYTES_PER_BAND_VOXEL 80.0
#define BUDGET_BYTES_PER_CANDIDATE 110.0
#define BUDGET_BYTES_PER_SCAN_SAMPLE 130.0

/* The share of the machine's physical memory one bake may ask for. */
#define BUDGET_MEMORY_SHARE 0.8

/* The voxels of a narrow band, band voxels either side of surfaces of
 * this area, at this voxel size. */
static inline double memory_band_voxels(double area, double voxel, double band)
{
	return area / (voxel * voxel) * (2 * band + 1);
}

/* DRAPE_OK when need bytes fit the budget (or the machine's memory is
 * unknown); otherwise DRAPE_E_INPUT with "WHAT needs about X GB; the
 * machine has Y GB: ADVICE". */
drape_status memory_budget_check(double need, const char *what,
                                 const char *advice, drape_error *err);

#endif
