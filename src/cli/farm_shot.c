/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * The shot an INI file describes, read as POV-Ray 3.7 reads it
 * (source/base/processoptions.cpp): the lines before the first [section]
 * label, and those of the section named as "shot.ini[Section]"; ';' and
 * '#' start comments; "Key=Value" options, case-insensitive; lines of
 * switches ("+KFI1 +KFF24"); a bare word names the scene.  Only what the
 * farm needs is taken; POV-Ray reads the rest itself on every node.  The
 * frame names follow POV-Ray's ImageProcessing::GetOutputFilename.
 */
#define _POSIX_C_SOURCE 200809L
#include "farm_shot.h"

#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct ini_reader {
	farm_shot *shot;
	const char *file;
	int line;
	char *why;
	size_t why_size;
	char out_name[PATH_MAX];
	char type;   /* Output_File_Type's letter */
	int to_file; /* Output_To_File */
	int cyclic;
	int has_scene;
} ini_reader;

static int fail(ini_reader *r, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static int fail(ini_reader *r, const char *fmt, ...)
{
	int n = r->line
	            ? snprintf(r->why, r->why_size, "%s:%d: ", r->file, r->line)
	            : snprintf(r->why, r->why_size, "%s: ", r->file);
	va_list ap;
	va_start(ap, fmt);
	if (n >= 0 && (size_t)n < r->why_size)
		vsnprintf(r->why + n, r->why_size - (size_t)n, fmt, ap);
	va_end(ap);
	return -1;
}

static char *trim(char *s)
{
	while (isspace((unsigned char)*s))
		s++;
	size_t n = strlen(s);
	while (n && isspace((unsigned char)s[n - 1]))
		s[--n] = '\0';
	return s;
}

static char *unquote(char *s)
{
	size_t n = strlen(s);
	if (n >= 2 && (s[0] == '"' || s[0] == '\'') && s[n - 1] == s[0]) {
		s[n - 1] = '\0';
		return s + 1;
	}
	return s;
}

static int frame_number(ini_reader *r, const char *key, const char *v,
                        long *out)
{
	char *end = NULL;
	errno = 0;
	long x = strtol(v, &end, 10);
	if (end == v || *trim(end) != '\0' || errno || x < 0 || x > 99999999)
		return fail(r, "%s: '%s' is not a frame number", key, v);
	*out = x;
	return 0;
}

static int boolean(const char *v)
{
	return !(strcasecmp(v, "off") == 0 || strcasecmp(v, "false") == 0 ||
	         strcasecmp(v, "no") == 0 || strcmp(v, "0") == 0);
}

static int copy_to(ini_reader *r, char *dst, size_t size, const char *key,
                   const char *v)
{
	if (strlen(v) >= size)
		return fail(r, "%s: the name is too long", key);
	memcpy(dst, v, strlen(v) + 1);
	return 0;
}

static int set_scene(ini_reader *r, const char *v)
{
	r->has_scene = 1;
	return copy_to(r, r->shot->scene, sizeof r->shot->scene,
	               "Input_File_Name", v);
}

static int option(ini_reader *r, const char *key, char *v)
{
	farm_shot *s = r->shot;
	v = unquote(trim(v));
	if (!strcasecmp(key, "Input_File_Name"))
		return set_scene(r, v);
	if (!strcasecmp(key, "Output_File_Name"))
		return copy_to(r, r->out_name, sizeof r->out_name, key, v);
	if (!strcasecmp(key, "Output_File_Type")) {
		r->type = (char)toupper((unsigned char)v[0]);
		return 0;
	}
	if (!strcasecmp(key, "Output_To_File")) {
		r->to_file = boolean(v);
		return 0;
	}
	if (!strcasecmp(key, "Initial_Frame"))
		return frame_number(r, key, v, &s->initial);
	if (!strcasecmp(key, "Final_Frame")) {
		s->animated = 1;
		return frame_number(r, key, v, &s->final);
	}
	if (!strcasecmp(key, "Frame_Step"))
		return frame_number(r, key, v, &s->step);
	if (!strcasecmp(key, "Subset_Start_Frame"))
		return frame_number(r, key, v, &s->subset_start);
	if (!strcasecmp(key, "Subset_End_Frame"))
		return frame_number(r, key, v, &s->subset_end);
	if (!strcasecmp(key, "Cyclic_Animation")) {
		r->cyclic = boolean(v);
		return 0;
	}
	if (!strcasecmp(key, "Include_Ini"))
		return fail(r, "Include_Ini: drape farm reads one INI file; "
		               "put the shot's options in it");
	return 0; /* POV-Ray's own, read by POV-Ray on every node */
}

/* One switch: "+KFF24", "-F", "+FN", "+Oframes/shot". */
static int one_switch(ini_reader *r, char *w)
{
	farm_shot *s = r->shot;
	int on = w[0] == '+';
	char *k = w + 1;
	if (!strncasecmp(k, "KFI", 3))
		return frame_number(r, "+KFI", k + 3, &s->initial);
	if (!strncasecmp(k, "KFF", 3)) {
		s->animated = 1;
		return frame_number(r, "+KFF", k + 3, &s->final);
	}
	if (!strncasecmp(k, "KC", 2)) {
		r->cyclic = on;
		return 0;
	}
	if (!strncasecmp(k, "STP", 3))
		return frame_number(r, "+STP", k + 3, &s->step);
	if (!strncasecmp(k, "SF", 2))
		return frame_number(r, "+SF", k + 2, &s->subset_start);
	if (!strncasecmp(k, "EF", 2))
		return frame_number(r, "+EF", k + 2, &s->subset_end);
	if (k[0] == 'I' || k[0] == 'i')
		return set_scene(r, unquote(k + 1));
	if (k[0] == 'O' || k[0] == 'o')
		return copy_to(r, r->out_name, sizeof r->out_name, "+O",
		               unquote(k + 1));
	if (k[0] == 'F' || k[0] == 'f') {
		r->to_file = on;
		if (k[1])
			r->type = (char)toupper((unsigned char)k[1]);
		return 0;
	}
	return 0;
}

static int line_of(ini_reader *r, char *text)
{
	char *t = trim(text);
	if (!*t || *t == ';' || *t == '#')
		return 0;
	if (*t == '+' || *t == '-') {
		for (char *save = NULL, *w = strtok_r(t, " \t", &save); w;
		     w = strtok_r(NULL, " \t", &save)) {
			if (*w == ';' || *w == '#')
				break;
			if ((*w == '+' || *w == '-') && one_switch(r, w))
				return -1;
		}
		return 0;
	}
	/* a comment after the value or the word: ';' or '#' outside quotes */
	char quote = 0;
	for (char *c = t; *c; c++) {
		if (*c == '"' || *c == '\'')
			quote = quote == *c ? 0 : (quote ? quote : *c);
		else if (!quote && (*c == ';' || *c == '#')) {
			*c = '\0';
			break;
		}
	}
	t = trim(t);
	char *eq = strchr(t, '=');
	if (eq) {
		*eq = '\0';
		return option(r, trim(t), eq + 1);
	}
	/* a bare word, as POV-Ray's ProcessUnknownString takes it: a .pov
	 * file is the scene, a folder (ending in '/') a library path, and
	 * anything else another INI file to read */
	char *word = unquote(t);
	size_t n = strlen(word);
	if (n > 4 && !strcasecmp(word + n - 4, ".pov"))
		return set_scene(r, word);
	if (n && word[n - 1] == '/')
		return 0;
	return fail(r,
	            "%s: another INI file; drape farm reads one, so put "
	            "the shot's options in this one",
	            word);
}

static const char *extension_of(char type)
{
	switch (type) {
	case 'T':
	case 'C': return ".tga";
	case 'J': return ".jpg";
	case 'P': return ".ppm";
	case 'B': return ".bmp";
	case 'E': return ".exr";
	case 'H': return ".hdr";
	default:
		return ".png"; /* 'N', 'S' and the default of POV-Ray on Unix */
	}
}

/* Where POV-Ray writes the frames, and their names' common start. */
static int output_naming(ini_reader *r)
{
	farm_shot *s = r->shot;
	snprintf(s->out_ext, sizeof s->out_ext, "%s", extension_of(r->type));
	if (!strcmp(r->out_name, "-") || !strcasecmp(r->out_name, "stdout") ||
	    !strcasecmp(r->out_name, "stderr"))
		return fail(r,
		            "Output_File_Name: a farm writes its frames to "
		            "files, not to %s",
		            r->out_name);
	const char *path = r->out_name[0] ? r->out_name : s->scene;
	const char *slash = strrchr(path, '/');
	const char *file = slash ? slash + 1 : path;
	size_t dir_len = slash ? (size_t)(slash - path) + 1 : 0;
	char name[PATH_MAX];
	int from_scene = !r->out_name[0] || !*file || !strcmp(file, s->out_ext);
	if (from_scene) {
		const char *sc = strrchr(s->scene, '/');
		snprintf(name, sizeof name, "%s", sc ? sc + 1 : s->scene);
		char *dot = strrchr(name, '.');
		if (dot)
			*dot = '\0';
	} else {
		snprintf(name, sizeof name, "%s", file);
		char *dot = strrchr(name, '.');
		if (dot && (dot[1] == '\0' || !strcmp(dot, s->out_ext)))
			*dot = '\0';
	}
	if (strlen(name) >= sizeof s->out_base || dir_len >= sizeof s->out_dir)
		return fail(r, "Output_File_Name: the name is too long");
	memcpy(s->out_base, name, strlen(name) + 1);
	memcpy(s->out_dir, path, dir_len);
	s->out_dir[dir_len] = '\0';
	return 0;
}

int farm_shot_read(const char *ini, farm_shot *shot, char *why, size_t size)
{
	memset(shot, 0, sizeof *shot);
	shot->initial = 1;
	shot->final = 1;
	shot->step = 1;
	ini_reader r;
	memset(&r, 0, sizeof r);
	r.shot = shot;
	r.why = why;
	r.why_size = size;
	r.to_file = 1;
	r.type = 'N';
	r.file = ini;
	if (strlen(ini) >= sizeof shot->ini)
		return fail(&r, "the INI file's name is too long");
	memcpy(shot->ini, ini, strlen(ini) + 1);
	memcpy(shot->ini_file, ini, strlen(ini) + 1);
	char section[256] = "";
	char *open = strchr(shot->ini_file, '[');
	size_t il = strlen(shot->ini_file);
	if (open && il && shot->ini_file[il - 1] == ']') {
		shot->ini_file[il - 1] = '\0';
		snprintf(section, sizeof section, "%s", open + 1);
		*open = '\0';
	}
	r.file = shot->ini_file;
	FILE *f = fopen(shot->ini_file, "r");
	if (!f) {
		snprintf(why, size, "%s: %s", shot->ini_file, strerror(errno));
		return -1;
	}
	char text[8192];
	int reading = 1, found_section = !section[0], rc = 0;
	while (!rc && fgets(text, sizeof text, f)) {
		r.line++;
		char *t = trim(text);
		if (*t == '[') {
			char *close = strchr(t, ']');
			if (close)
				*close = '\0';
			reading = section[0] && !strcasecmp(t + 1, section);
			found_section |= reading;
			continue;
		}
		if (reading)
			rc = line_of(&r, t);
	}
	int read_error = ferror(f);
	fclose(f);
	if (rc)
		return -1;
	r.line = 0;
	if (read_error)
		return fail(&r, "cannot read the file");
	if (!found_section)
		return fail(&r, "no section [%s]", section);
	if (!shot->animated)
		return fail(&r, "names no animation: give Initial_Frame and "
		                "Final_Frame (or +KFI and +KFF)");
	if (!r.has_scene)
		return fail(&r, "names no scene: give Input_File_Name");
	if (!r.to_file)
		return fail(&r, "Output_To_File is off: the farm's frames must "
		                "be written");
	if (shot->final < shot->initial)
		shot->final = shot->initial; /* as POV-Ray clamps it */
	if (shot->step < 1)
		shot->step = 1;
	/* a cyclic animation's clock runs to the frame after the last, and
	 * POV-Ray pads the names to that frame's digits */
	shot->digits = 1;
	for (long i = shot->final + (r.cyclic ? 1 : 0); i >= 10; i /= 10)
		shot->digits++;
	return output_naming(&r);
}

void farm_frame_name(const farm_shot *shot, long frame, char *out, size_t size)
{
	snprintf(out, size, "%s%0*ld%s", shot->out_base, shot->digits, frame,
	         shot->out_ext);
}

/* POV-Ray steps from the subset's start when there is one (raised to
 * Initial_Frame, as POV-Ray raises it); a frame before that start is on
 * the same steps, counted back */
static int in_shot(const farm_shot *s, long f)
{
	long start =
	    s->subset_start > s->initial ? s->subset_start : s->initial;
	return f >= s->initial && f <= s->final && (f - start) % s->step == 0;
}

int farm_frames_parse(const farm_shot *shot, const char *list, long **frames,
                      size_t *count, char *why, size_t size)
{
	*frames = NULL;
	*count = 0;
	long first = shot->subset_start ? shot->subset_start : shot->initial;
	long last = shot->subset_end ? shot->subset_end : shot->final;
	size_t room = (size_t)(shot->final - shot->initial) + 1;
	/* which frames of the shot the list names: repeats and overlaps
	 * name a frame once */
	unsigned char *named = calloc(room, 1);
	char *copy = strdup(list ? list : "");
	if (!named || !copy) {
		free(named);
		free(copy);
		snprintf(why, size, "out of memory");
		return -2;
	}
	char *save = NULL, *item = list ? strtok_r(copy, ",", &save) : NULL;
	int rc = 0;
	do {
		long a = first, b = last;
		if (item) {
			char *end = NULL;
			a = strtol(item, &end, 10);
			b = a;
			if (end != item && *end == '-') {
				char *second = end + 1;
				b = strtol(second, &end, 10);
				if (end == second)
					end = second - 1; /* "1-" */
			}
			if (end == item || *end || a < 0 || b < a) {
				snprintf(why, size,
				         "--frames: '%s' is not a frame or a "
				         "range A-B",
				         item);
				rc = -1;
				break;
			}
			if (a < shot->initial || b > shot->final) {
				snprintf(
				    why, size,
				    "--frames %s: outside the shot's frames "
				    "%ld-%ld (%s)",
				    item, shot->initial, shot->final,
				    shot->ini);
				rc = -1;
				break;
			}
		}
		for (long f = a; f <= b; f++)
			if (in_shot(shot, f))
				named[f - shot->initial] = 1;
	} while (item && (item = strtok_r(NULL, ",", &save)) != NULL);
	free(copy);
	size_t n = 0;
	for (size_t i = 0; i < room; i++)
		n += named[i];
	long *out = rc || n == 0 ? NULL : malloc(n * sizeof *out);
	if (!rc && n && !out) {
		free(named);
		snprintf(why, size, "out of memory");
		return -2;
	}
	if (!rc && n == 0) {
		snprintf(why, size,
		         "no frame of the shot (%ld-%ld, step %ld) "
		         "is in the list",
		         shot->initial, shot->final, shot->step);
		rc = -1;
	}
	if (rc) {
		free(named);
		return -1;
	}
	n = 0;
	for (size_t i = 0; i < room; i++)
		if (named[i])
			out[n++] = shot->initial + (long)i;
	free(named);
	*frames = out;
	*count = n;
	return 0;
}

int farm_frame_complete(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return 0;
	int whole = 0;
	if (fseek(f, 0, SEEK_END) == 0) {
		long n = ftell(f);
		size_t len = strlen(path);
		if (len > 4 && !strcasecmp(path + len - 4, ".png")) {
			static const unsigned char iend[12] = {
			    0,   0,   0,    0,    'I',  'E',
			    'N', 'D', 0xAE, 0x42, 0x60, 0x82};
			unsigned char tail[12];
			whole = n >= 12 && fseek(f, -12, SEEK_END) == 0 &&
			        fread(tail, 1, 12, f) == 12 &&
			        memcmp(tail, iend, 12) == 0;
		} else
			whole = n > 0;
	}
	fclose(f);
	return whole;
}
