/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * A shot for `drape farm`: what a POV-Ray INI file says of its animation
 * (frames, the scene, where the frames are written and how they are named),
 * read the way POV-Ray 3.7 reads it, and the frame lists a user gives.
 */
#ifndef DRAPE_FARM_SHOT_H
#define DRAPE_FARM_SHOT_H

#include <limits.h>
#include <stddef.h>

typedef struct farm_shot {
	char ini[PATH_MAX]; /* as given, e.g. "shot.ini" or "shot.ini[Sec]" */
	char ini_file[PATH_MAX];   /* the file alone */
	char scene[PATH_MAX];      /* Input_File_Name, as written */
	long initial, final, step; /* Initial_Frame, Final_Frame, Frame_Step */
	long subset_start, subset_end; /* Subset_*_Frame, 0 when not given */
	int animated;                  /* Final_Frame (or +KFF) was given */
	char out_dir[PATH_MAX]; /* the frames' folder, "" for the working one */
	char out_base[256];     /* the name before the frame number */
	char out_ext[8];        /* ".png", ".exr", ... */
	int digits;             /* of the frame number, as POV-Ray pads it */
} farm_shot;

/* Reads the INI; on failure -1 with "FILE:LINE: message" in why. */
int farm_shot_read(const char *ini, farm_shot *shot, char *why, size_t size);

/* The file name (no folder) POV-Ray gives the frame. */
void farm_frame_name(const farm_shot *shot, long frame, char *out, size_t size);

/* The frames of the shot a list names ("1-240", "1-8,12,20-24"; NULL: the
 * INI's frames, or its subset): each must lie in the shot, and those off
 * its Frame_Step are left out.  Sorted, without repeats; -1 with a message
 * in why, -2 when out of memory. */
int farm_frames_parse(const farm_shot *shot, const char *list, long **frames,
                      size_t *count, char *why, size_t size);

/* Whether a frame's file is whole: a PNG ends with its IEND chunk, any
 * other type is not empty. */
int farm_frame_complete(const char *path);

#endif
