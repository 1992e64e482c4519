/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview: the GL companion.  It renders the meshes lit by a point
 * light with a shadow map and, on request, a procedural solid texture;
 * each pixel looks its shadow up at x = g^-1(y) of the shadow edit and
 * its texture at x of the texture edit.  The mouse adds, grabs and
 * deletes handles with four tools (drag, pin, region, sketch); the solve
 * follows every move, warm-started; the camera orbits, pans and dollies
 * as in DCC tools.  --script replays the same events, for tests and for
 * automation.
 *
 * This file holds the options, the window and the events; render.c makes
 * the frame, editor.c holds the edit.
 */
#include "drape.h"
#include "editor.h"
#include "hud.h"
#include "render.h"
#include "vec3.h"

#include <GLFW/glfw3.h>
#include <epoxy/gl.h>

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

enum { MAP_AUTO, MAP_GPU, MAP_CPU };

typedef struct options {
	const char *bake, *edits, *screenshot, *script;
	const char **meshes;
	int mesh_count, exit_after, stats, no_hud, texture, every_pixel, map;
	render_view view;
} options;

typedef struct scene {
	/* 7 per vertex: position, normal, object (negative: not baked, so
	 * no edit moves anything on it); 3 per triangle */
	float *vertices;
	size_t vertex_count;
	double lo[3], hi[3];
	drape_bake *bake;
	size_t points;
	editor ed;
} scene;

static const char *const key_map[] = {
    "DRAPE-PREVIEW KEYS",
    "",
    "LEFT DRAG          USE THE TOOL (ON A HANDLE: MOVE IT)",
    "D  P  R  S         TOOL: DRAG, PIN, REGION, SKETCH",
    "DELETE, X          DELETE THE HANDLE UNDER THE CURSOR",
    "TAB                COMPONENT: SHADOW / TEXTURE",
    "T                  SHOW THE SOLID TEXTURE",
    "L                  DEFORMATION LINES",
    "ALT+LEFT, MIDDLE   ORBIT",
    "ALT+MIDDLE         PAN",
    "ALT+RIGHT, WHEEL   ZOOM",
    "A, F               FRAME ALL",
    "CTRL+Z             UNDO",
    "CTRL+SHIFT+Z       REDO",
    "CTRL+S             SAVE (THE OLD FILE KEPT AS .BAK)",
    "H                  HUD ON / OFF",
    "?, ESC             THIS MAP ON / OFF",
};

static void usage(FILE *f)
{
	fprintf(f, "usage: drape-preview [options] scene.vdb [MESH...]\n"
	           "       drape-preview [options] SCENE.pov\n"
	           "Shows the meshes with the edits of a .drape file applied to the\n"
	           "light's shadow and to a solid texture, and edits them with the "
	           "mouse.\n"
	           "Without meshes (a bake of a POV-Ray scene: drape bake scene.pov)\n"
	           "it draws the bake's own surfaces, tessellated from its grid; a\n"
	           "SCENE.pov is baked first (drape bake, into drape-cache/ beside it).\n"
	           "  --edits FILE      the drape { } file to show, edit and save "
	           "(default\n"
	           "                    edits.drape; its first shadow block and its "
	           "first\n"
	           "                    texture block; a missing file starts empty)\n"
	           "                    (a shadow block limited to objects, shadow object "
	           "Box,\n"
	           "                    moves the shadow of the meshes it names: box.obj "
	           "is Box)\n"
	           "  --light X,Y,Z     the point light (default: above the scene)\n"
	           "  --camera LX,LY,LZ,AX,AY,AZ,ANGLE\n"
	           "                    location, look_at and horizontal angle, as "
	           "POV-Ray's\n"
	           "  --size WxH        the frame (default 1280x720)\n"
	           "  --texture         show the solid texture from the start (key T)\n"
	           "  --no-hud          start without the HUD (key H)\n"
	           "  --script FILE     replay events, one per line (see below)\n"
	           "  --screenshot PNG  write the first frame as a PNG\n"
	           "  --exit            quit after the first frame (and the script)\n"
	           "  --stats           print each frame's time by stage\n"
	           "  --map auto|gpu|cpu  where the inverse map is evaluated: per "
	           "fragment\n"
	           "                    on the GPU, or on the CPU once per block of "
	           "pixels (auto:\n"
	           "                    the CPU under a software OpenGL such as "
	           "llvmpipe)\n"
	           "  --map-every-pixel with the CPU map, a query per pixel (slower; "
	           "to compare)\n"
	           "\n"
	           "Mouse: left drag uses the tool: drag (from a surface point to "
	           "another;\n"
	           "on an existing target, moves it), pin, region (press at the "
	           "centre, drag\n"
	           "out the radius; a click removes it), sketch (two strokes: the "
	           "source\n"
	           "curve, then the target).  Alt+left or middle orbits, Alt+middle "
	           "pans,\n"
	           "Alt+right or the wheel zooms.\n"
	           "Keys: d p r s tools, Delete/x deletes the handle under the cursor, "
	           "Tab\n"
	           "switches shadow/texture, t texture, l deformation lines, a/f frame "
	           "all,\n"
	           "Ctrl+Z undo, Ctrl+Shift+Z redo, Ctrl+S save (old file kept as "
	           "FILE.bak),\n"
	           "h HUD, ? key map.\n"
	           "\n"
	           "Script events: press X Y [left|middle|right] [alt], move X Y,\n"
	           "release X Y, wheel STEPS, key NAME (ctrl+z, ctrl+shift+z, ctrl+s, "
	           "d, p,\n"
	           "r, s, tab, t, l, a, f, delete, h, ?, escape), close (as the "
	           "window's\n"
	           "close button), screenshot PNG; # comments.\n"
	           "\n"
	           "Closing with unsaved edits asks first; closing again quits and "
	           "keeps them\n"
	           "in FILE.unsaved, so that no edit is ever lost.\n");
}

static int parse_args(int argc, char **argv, options *o)
{
	memset(o, 0, sizeof *o);
	o->view.width = 1280;
	o->view.height = 720;
	o->meshes = calloc((size_t)argc, sizeof *o->meshes);
	if (!o->meshes)
		return -1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
			usage(stdout);
			exit(0);
		} else if (!strcmp(a, "--edits") && i + 1 < argc) {
			o->edits = argv[++i];
		} else if (!strcmp(a, "--screenshot") && i + 1 < argc) {
			o->screenshot = argv[++i];
		} else if (!strcmp(a, "--script") && i + 1 < argc) {
			o->script = argv[++i];
		} else if (!strcmp(a, "--camera") && i + 1 < argc) {
			double *c = o->view.camera;
			if (sscanf(argv[++i], "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &c[0], &c[1], &c[2],
			           &c[3], &c[4], &c[5], &c[6]) != 7 ||
			    !(c[6] > 0 && c[6] < 180))
				return -1;
			o->view.has_camera = 1;
		} else if (!strcmp(a, "--stats")) {
			o->stats = 1;
		} else if (!strcmp(a, "--exit")) {
			o->exit_after = 1;
		} else if (!strcmp(a, "--map-every-pixel")) {
			o->every_pixel = 1;
		} else if (!strcmp(a, "--map") && i + 1 < argc) {
			const char *v = argv[++i];
			if (!strcmp(v, "auto"))
				o->map = MAP_AUTO;
			else if (!strcmp(v, "gpu"))
				o->map = MAP_GPU;
			else if (!strcmp(v, "cpu"))
				o->map = MAP_CPU;
			else
				return -1;
		} else if (!strcmp(a, "--no-hud")) {
			o->no_hud = 1;
		} else if (!strcmp(a, "--texture")) {
			o->texture = 1;
		} else if (!strcmp(a, "--light") && i + 1 < argc) {
			if (sscanf(argv[++i], "%lf,%lf,%lf", &o->view.light[0], &o->view.light[1],
			           &o->view.light[2]) != 3)
				return -1;
			o->view.has_light = 1;
		} else if (!strcmp(a, "--size") && i + 1 < argc) {
			if (sscanf(argv[++i], "%dx%d", &o->view.width, &o->view.height) != 2 ||
			    o->view.width < 16 || o->view.height < 16 || o->view.width > 8192 ||
			    o->view.height > 8192)
				return -1;
		} else if (a[0] == '-') {
			return -1;
		} else if (!o->bake) {
			o->bake = a;
		} else {
			o->meshes[o->mesh_count++] = a;
		}
	}
	if (!o->edits)
		o->edits = "edits.drape";
	return o->bake ? 0 : -1;
}

/* drape-preview SCENE.pov: `drape bake SCENE.pov` (the drape beside this
 * program, else on the PATH) into drape-cache/ beside the scene ($DRAPE_CACHE
 * when set), as SCENE-preview.vdb; that bake is then shown. */
static int bake_scene(const char *scene, char *out, size_t size)
{
	char dir[PATH_MAX], drape[PATH_MAX], exe[PATH_MAX];
	const char *env = getenv("DRAPE_CACHE");
	const char *slash = strrchr(scene, '/');
	if (env && env[0])
		snprintf(dir, sizeof dir, "%s", env);
	else if (slash)
		snprintf(dir, sizeof dir, "%.*s/drape-cache", (int)(slash - scene), scene);
	else
		snprintf(dir, sizeof dir, "drape-cache");
	mkdir(dir, 0777);
	const char *base = slash ? slash + 1 : scene;
	size_t stem = strlen(base) - 4; /* less ".pov" */
	if ((size_t)snprintf(out, size, "%s/%.*s-preview.vdb", dir, (int)stem, base) >= size)
		return -1;
	snprintf(drape, sizeof drape, "drape");
	ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
	if (n > 0) {
		exe[n] = '\0';
		char *end = strrchr(exe, '/');
		if (end) {
			*end = '\0';
			const char *tries[] = {"/drape", "/../drape"};
			for (int i = 0; i < 2; i++)
				if ((size_t)snprintf(drape, sizeof drape, "%s%s", exe, tries[i]) <
				        sizeof drape &&
				    access(drape, X_OK) == 0)
					break;
				else
					snprintf(drape, sizeof drape, "drape");
		}
	}
	fprintf(stderr, "drape-preview: baking %s into %s\n", scene, out);
	pid_t pid = fork();
	if (pid < 0)
		return -1;
	if (pid == 0) {
		execlp(drape, drape, "bake", "-q", scene, "-o", out, (char *)NULL);
		fprintf(stderr, "drape-preview: cannot run %s\n", drape);
		_exit(127);
	}
	int status = 0;
	while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
		;
	return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* The meshes as flat-shaded triangles. */
static int load_meshes(const options *o, scene *s)
{
	drape_mesh *m = NULL;
	drape_error e;
	drape_bake *bake = NULL;
	/* no meshes (a scene bake of POV-Ray's shapes): drawn from the bake */
	if (o->mesh_count == 0 &&
	    (drape_bake_read(o->bake, &bake, &e) || drape_bake_tessellate(bake, &m, &e))) {
		fprintf(stderr, "drape-preview: %s\n", e.message);
		drape_bake_free(bake);
		return -1;
	}
	drape_bake_free(bake);
	if (o->mesh_count &&
	    drape_mesh_read((const char *const *)o->meshes, (size_t)o->mesh_count, NULL, &m, &e)) {
		fprintf(stderr, "drape-preview: %s\n", e.message);
		return -1;
	}
	drape_triangles tri;
	drape_mesh_triangles(m, &tri);
	s->vertex_count = 3 * tri.triangle_count;
	s->vertices = malloc(7 * (s->vertex_count ? s->vertex_count : 1) * sizeof *s->vertices);
	if (!s->vertices) {
		drape_mesh_free(m);
		return -1;
	}
	for (int a = 0; a < 3; a++) {
		s->lo[a] = INFINITY;
		s->hi[a] = -INFINITY;
	}
	for (size_t t = 0; t < tri.triangle_count; t++) {
		const double *p[3];
		for (int c = 0; c < 3; c++)
			p[c] = tri.positions + 3 * tri.indices[3 * t + c];
		double u[3], w[3], n[3];
		for (int a = 0; a < 3; a++) {
			u[a] = p[1][a] - p[0][a];
			w[a] = p[2][a] - p[0][a];
		}
		vec3_cross(u, w, n);
		double len = sqrt(vec3_dot(n, n));
		for (int c = 0; c < 3; c++) {
			float *v = s->vertices + 7 * (3 * t + c);
			v[6] = (float)tri.objects[t];
			for (int a = 0; a < 3; a++) {
				v[a] = (float)p[c][a];
				v[3 + a] = len > 0 ? (float)(n[a] / len) : 0;
				s->lo[a] = p[c][a] < s->lo[a] ? p[c][a] : s->lo[a];
				s->hi[a] = p[c][a] > s->hi[a] ? p[c][a] : s->hi[a];
			}
		}
	}
	drape_mesh_free(m);
	return 0;
}

/* Which meshes the bake holds: by file name, as the bake records them;
 * the edits move signals on those alone.  A box standing on a baked floor
 * is not remapped where it touches the floor's narrow band. */
static void mark_baked(const options *o, scene *s)
{
	if (o->mesh_count == 0)
		return; /* drawn from the bake: all of it is baked */
	drape_bake_summary sum;
	drape_bake_summarize(s->bake, &sum);
	int *baked = calloc((size_t)o->mesh_count, sizeof *baked), any = 0;
	if (!baked)
		return;
	for (int i = 0; i < o->mesh_count; i++) {
		const char *base = strrchr(o->meshes[i], '/');
		base = base ? base + 1 : o->meshes[i];
		for (size_t k = 0; k < sum.mesh_count; k++) {
			const char *name;
			drape_error e;
			if (drape_bake_object_info(s->bake, k, &name, NULL, NULL, NULL, &e))
				continue;
			const char *bare = strrchr(name, '/');
			if (!strcmp(bare ? bare + 1 : name, base))
				any = baked[i] = 1;
		}
	}
	if (!any) {
		fprintf(stderr,
		        "drape-preview: none of the meshes is named as the bake's; "
		        "taking the first %zu as the baked ones\n",
		        sum.mesh_count);
		for (int i = 0; i < o->mesh_count; i++)
			baked[i] = (size_t)i < sum.mesh_count;
	}
	for (size_t v = 0; v < s->vertex_count; v++) {
		float *obj = s->vertices + 7 * v + 6;
		if (!baked[(int)*obj])
			*obj = -1 - *obj;
	}
	free(baked);
}

static int load_edits(const options *o, scene *s)
{
	drape_error e;
	if (drape_bake_read(o->bake, &s->bake, &e) ||
	    editor_open(&s->ed, s->bake, o->bake, o->edits, &e)) {
		if (e.line)
			fprintf(stderr, "%s:%d:%d: %s\n", e.file[0] ? e.file : o->edits, e.line,
			        e.column, e.message);
		else
			fprintf(stderr, "drape-preview: %s\n", e.message);
		return -1;
	}
	drape_bake_summary sum;
	drape_bake_summarize(s->bake, &sum);
	s->points = (size_t)sum.points;
	mark_baked(o, s);
	return 0;
}

/* ---- interaction: the same for the mouse and for a script ------------- */

typedef enum { TOOL_DRAG, TOOL_PIN, TOOL_REGION, TOOL_SKETCH } tool;
static const char *const tool_names[] = {"drag", "pin", "region", "sketch"};
typedef enum { HOLD_NONE, HOLD_TOOL, HOLD_ORBIT, HOLD_PAN, HOLD_DOLLY } hold;

#define MAX_STROKE 1024
#define GRAB_PIXELS 10.0

typedef struct app {
	options o;
	scene s;
	renderer r;
	GLFWwindow *win;
	tool tool;
	hold hold;
	int hold_button; /* the button that started the hold */
	double cx, cy;   /* the cursor */
	int redraw, close_asked, quit, hud_on, help_on, texture_on, lines_on;
	int objects_warned; /* a per-object shadow edit's unknown name, said */
	double frame_ms;
	/* the region being drawn */
	int region_drawing;
	double region_centre[3], region_radius;
	/* sketch strokes: the source, then the target */
	double *stroke[2];
	size_t stroke_count[2];
	int strokes_done, stroking;
	hud_image hud, help;
	float *marks, *segments;
	size_t mark_count, segment_count, mark_cap, segment_cap;
} app;

static void report(const drape_error *e)
{
	fprintf(stderr, "drape-preview: %s\n", e->message);
}

static double screen_distance(const app *a, const double p[3], double x, double y)
{
	double px, py;
	if (!camera_project(&a->r.cam, p, &px, &py))
		return INFINITY;
	return hypot(px - x, py - y);
}

/* The handle of the active block nearest the cursor, within reach.
 * targets_only: drags' targets and pins (what a press grabs); else also
 * the drags' sources, the sketches' curves and the region's centre. */
static handle_kind handle_at(const app *a, double x, double y, int targets_only, size_t *which)
{
	const drape_edit *e = editor_edit(&a->s.ed);
	handle_kind kind = HANDLE_NONE;
	double best = GRAB_PIXELS;
	if (!e)
		return HANDLE_NONE;
	for (size_t i = 0; i < drape_edit_constraint_count(e); i++) {
		const drape_constraint *c = drape_edit_constraint(e, i);
		double d = screen_distance(a, c->to, x, y);
		if (!targets_only)
			d = fmin(d, screen_distance(a, c->from, x, y));
		if (d < best) {
			best = d;
			kind = HANDLE_CONSTRAINT;
			*which = i;
		}
	}
	if (targets_only)
		return kind;
	for (size_t i = 0; i < drape_edit_sketch_count(e); i++) {
		const drape_sketch *k = drape_edit_sketch(e, i);
		for (size_t j = 0; j < k->from_count + k->to_count; j++) {
			const double *p =
			    j < k->from_count ? k->from + 3 * j : k->to + 3 * (j - k->from_count);
			double d = screen_distance(a, p, x, y);
			if (d < best) {
				best = d;
				kind = HANDLE_SKETCH;
				*which = i;
			}
		}
	}
	const drape_region *rg = drape_edit_region(e);
	if (rg && screen_distance(a, rg->center, x, y) < best)
		kind = HANDLE_REGION;
	return kind;
}

static void tool_press(app *a, double x, double y)
{
	double p[3];
	drape_error e;
	drape_status st = DRAPE_OK;
	size_t i;
	if (a->tool == TOOL_DRAG || a->tool == TOOL_PIN) {
		if (handle_at(a, x, y, 1, &i) == HANDLE_CONSTRAINT)
			st = editor_grab(&a->s.ed, i, &e);
		else if (!renderer_pick(&a->r, x, y, p))
			return;
		else if (a->tool == TOOL_DRAG)
			st = editor_add_drag(&a->s.ed, p, p, &e);
		else
			st = editor_add_pin(&a->s.ed, p, &e);
	} else if (a->tool == TOOL_REGION) {
		if (!renderer_pick(&a->r, x, y, a->region_centre))
			return;
		a->region_drawing = 1;
		a->region_radius = 0;
	} else if (renderer_pick(&a->r, x, y, p)) {
		int k = a->strokes_done;
		a->stroking = 1;
		a->stroke_count[k] = 0;
		memcpy(a->stroke[k], p, sizeof p);
		a->stroke_count[k] = 1;
	}
	if (st)
		report(&e);
	a->hold = HOLD_TOOL;
}

static void tool_move(app *a, double x, double y)
{
	double p[3];
	drape_error e;
	if (!renderer_pick(&a->r, x, y, p))
		return;
	if (a->region_drawing) {
		a->region_radius =
		    sqrt((p[0] - a->region_centre[0]) * (p[0] - a->region_centre[0]) +
		         (p[1] - a->region_centre[1]) * (p[1] - a->region_centre[1]) +
		         (p[2] - a->region_centre[2]) * (p[2] - a->region_centre[2]));
	} else if (a->stroking) {
		int k = a->strokes_done;
		if (a->stroke_count[k] < MAX_STROKE) {
			memcpy(a->stroke[k] + 3 * a->stroke_count[k], p, sizeof p);
			a->stroke_count[k]++;
		}
	} else if (a->s.ed.dragging >= 0 && editor_move_target(&a->s.ed, p, &e)) {
		report(&e);
	}
}

/* A stroke's control points: at most 8, evenly along its samples. */
static size_t thin_stroke(const double *in, size_t n, double *out)
{
	size_t m = n < 8 ? n : 8;
	for (size_t j = 0; j < m; j++) {
		size_t k = m > 1 ? j * (n - 1) / (m - 1) : 0;
		memcpy(out + 3 * j, in + 3 * k, 3 * sizeof *out);
	}
	return m;
}

static void tool_release(app *a)
{
	drape_error e;
	drape_status st = DRAPE_OK;
	if (a->region_drawing) {
		a->region_drawing = 0;
		st = editor_set_region(&a->s.ed, a->region_centre, a->region_radius, &e);
	} else if (a->stroking) {
		a->stroking = 0;
		if (a->stroke_count[a->strokes_done] >= 2 && ++a->strokes_done == 2) {
			double from[24], to[24];
			size_t nf = thin_stroke(a->stroke[0], a->stroke_count[0], from),
			       nt = thin_stroke(a->stroke[1], a->stroke_count[1], to);
			a->strokes_done = 0;
			a->stroke_count[0] = a->stroke_count[1] = 0;
			st = editor_add_sketch(&a->s.ed, from, nf, to, nt, &e);
		}
	} else {
		st = editor_end_drag(&a->s.ed, &e);
	}
	if (st)
		report(&e);
}

static void on_press(app *a, double x, double y, int button, int alt)
{
	a->close_asked = 0;
	a->cx = x;
	a->cy = y;
	if (a->hold != HOLD_NONE)
		return;
	a->hold_button = button;
	if (button == 0 && !alt)
		tool_press(a, x, y);
	else
		a->hold = button == 2 ? HOLD_DOLLY : button == 1 && alt ? HOLD_PAN : HOLD_ORBIT;
	a->redraw = 1;
}

static void on_move(app *a, double x, double y)
{
	double dx = x - a->cx, dy = y - a->cy;
	a->cx = x;
	a->cy = y;
	switch (a->hold) {
	case HOLD_NONE: return;
	case HOLD_TOOL: tool_move(a, x, y); break;
	case HOLD_ORBIT: camera_orbit(&a->r.cam, dx, dy); break;
	case HOLD_PAN: camera_pan(&a->r.cam, dx, dy); break;
	case HOLD_DOLLY: camera_dolly(&a->r.cam, (dx - dy) / 20); break;
	}
	a->redraw = 1;
}

/* button: the one released; another than the one held changes nothing */
static void on_release(app *a, int button)
{
	if (a->hold == HOLD_NONE || button != a->hold_button)
		return;
	if (a->hold == HOLD_TOOL)
		tool_release(a);
	a->hold = HOLD_NONE;
	a->redraw = 1;
}

static void on_wheel(app *a, double steps)
{
	camera_dolly(&a->r.cam, steps);
	a->redraw = 1;
}

/* Returns -1 for a key it does not know. */
static int on_key(app *a, const char *key)
{
	drape_error e;
	drape_status st = DRAPE_OK;
	size_t i;
	a->redraw = 1;
	a->close_asked = 0;
	if (!strcmp(key, "ctrl+z"))
		st = editor_undo(&a->s.ed, &e);
	else if (!strcmp(key, "ctrl+shift+z"))
		st = editor_redo(&a->s.ed, &e);
	else if (!strcmp(key, "ctrl+s")) {
		st = editor_save(&a->s.ed, &e);
		if (!st)
			fprintf(stderr, "drape-preview: saved %s\n", a->s.ed.path);
	} else if (strlen(key) == 1 && strchr("dprs", key[0])) {
		a->tool = (tool)(strchr("dprs", key[0]) - "dprs");
		a->strokes_done = a->stroking = a->region_drawing = 0;
		a->stroke_count[0] = a->stroke_count[1] = 0;
	} else if (!strcmp(key, "tab")) {
		editor_set_component(&a->s.ed, !a->s.ed.active);
		if (a->s.ed.active == COMPONENT_TEXTURE)
			a->texture_on = 1;
	} else if (!strcmp(key, "t"))
		a->texture_on = !a->texture_on;
	else if (!strcmp(key, "l"))
		a->lines_on = !a->lines_on;
	else if (!strcmp(key, "a") || !strcmp(key, "f"))
		camera_frame(&a->r.cam, a->s.lo, a->s.hi);
	else if (!strcmp(key, "delete") || !strcmp(key, "x")) {
		handle_kind k = handle_at(a, a->cx, a->cy, 0, &i);
		st = editor_remove(&a->s.ed, k, i, &e);
	} else if (!strcmp(key, "h"))
		a->hud_on = !a->hud_on;
	else if (!strcmp(key, "?"))
		a->help_on = !a->help_on;
	else if (!strcmp(key, "escape")) {
		a->help_on = 0;
		a->strokes_done = a->stroking = 0;
		a->stroke_count[0] = a->stroke_count[1] = 0;
	} else
		return -1;
	if (st)
		report(&e);
	return 0;
}

/* ---- what the frame shows besides the meshes ----------------------------- */

static int grow(float **v, size_t *cap, size_t need)
{
	if (need <= *cap)
		return 0;
	size_t n = need > 2 * *cap ? need : 2 * *cap;
	float *p = realloc(*v, n * sizeof *p);
	if (!p)
		return -1;
	*v = p;
	*cap = n;
	return 0;
}

static void add_mark(app *a, const double p[3], float r, float g, float b)
{
	if (grow(&a->marks, &a->mark_cap, 6 * (a->mark_count + 1)))
		return;
	float *m = a->marks + 6 * a->mark_count++;
	const float v[6] = {(float)p[0], (float)p[1], (float)p[2], r, g, b};
	memcpy(m, v, sizeof v);
}

static void add_segment(app *a, const double p[3], const double q[3], float r, float g, float b)
{
	if (grow(&a->segments, &a->segment_cap, 12 * (a->segment_count + 1)))
		return;
	float *m = a->segments + 12 * a->segment_count++;
	const float v[12] = {(float)p[0], (float)p[1], (float)p[2], r, g, b,
	                     (float)q[0], (float)q[1], (float)q[2], r, g, b};
	memcpy(m, v, sizeof v);
}

static void add_polyline(app *a, const double *p, size_t n, float r, float g, float b)
{
	for (size_t j = 0; j + 1 < n; j++)
		add_segment(a, p + 3 * j, p + 3 * j + 3, r, g, b);
}

/* Handles: red at a drag's x_c, green at its y_c, joined by a white line;
 * pins blue; sketches as their two curves; the stroke being drawn
 * orange; the region's centre yellow (its ring is drawn on the surface). */
static void gather_handles(app *a, render_scene *rs)
{
	const drape_edit *e = editor_edit(&a->s.ed);
	a->mark_count = a->segment_count = 0;
	if (e) {
		for (size_t i = 0; i < drape_edit_constraint_count(e); i++) {
			const drape_constraint *c = drape_edit_constraint(e, i);
			if (c->kind == DRAPE_PIN) {
				add_mark(a, c->to, 0.2f, 0.45f, 1);
				continue;
			}
			add_segment(a, c->from, c->to, 0.95f, 0.95f, 0.95f);
			add_mark(a, c->from, 0.95f, 0.15f, 0.1f);
			add_mark(a, c->to, 0.15f, 0.85f, 0.2f);
		}
		for (size_t i = 0; i < drape_edit_sketch_count(e); i++) {
			const drape_sketch *k = drape_edit_sketch(e, i);
			add_polyline(a, k->from, k->from_count, 0.95f, 0.15f, 0.1f);
			add_polyline(a, k->to, k->to_count, 0.15f, 0.85f, 0.2f);
		}
		const drape_region *rg = drape_edit_region(e);
		if (rg && !a->region_drawing) {
			rs->has_region = 1;
			for (int k = 0; k < 3; k++)
				rs->region_centre[k] = (float)rg->center[k];
			rs->region_radius = (float)rg->radius;
			add_mark(a, rg->center, 1, 0.85f, 0.1f);
		}
	}
	if (a->region_drawing) {
		rs->has_region = 1;
		for (int k = 0; k < 3; k++)
			rs->region_centre[k] = (float)a->region_centre[k];
		rs->region_radius = (float)a->region_radius;
		add_mark(a, a->region_centre, 1, 0.85f, 0.1f);
	}
	for (int k = 0; k <= a->strokes_done && k < 2; k++)
		add_polyline(a, a->stroke[k], a->stroke_count[k], 1, 0.55f, 0.1f);
	rs->marks = a->marks;
	rs->mark_count = a->mark_count;
	rs->strokes = a->segments;
	rs->stroke_count = a->segment_count;
}

static void set_hud(app *a)
{
	const editor *ed = &a->s.ed;
	const drape_edit *e = editor_edit(ed);
	size_t drags = 0, pins = 0;
	for (size_t i = 0; e && i < drape_edit_constraint_count(e); i++) {
		if (drape_edit_constraint(e, i)->kind == DRAPE_PIN)
			pins++;
		else
			drags++;
	}
	char l0[160], l1[160], l2[200], l3[400], l4[640];
	char frame_ms[40] = "FRAME --", solve_ms[40] = "SOLVE --";
	if (a->frame_ms > 0)
		snprintf(frame_ms, sizeof frame_ms, "FRAME %.0f MS (%.1f FPS)", a->frame_ms,
		         1000 / a->frame_ms);
	if (ed->solve_ms > 0)
		snprintf(solve_ms, sizeof solve_ms, "SOLVE %.0f MS", ed->solve_ms);
	snprintf(l0, sizeof l0, "%s  %s  MAP %s", frame_ms, solve_ms, a->r.gpu ? "GPU" : "CPU");
	snprintf(l1, sizeof l1, "%zu POINTS  %s  TOOL %s%s", a->s.points,
	         ed->active == COMPONENT_SHADOW ? "SHADOW" : "TEXTURE", tool_names[a->tool],
	         a->tool == TOOL_SKETCH ? (a->strokes_done ? " (TARGET)" : " (SOURCE)") : "");
	snprintf(l2, sizeof l2, "%zu DRAGS  %zu PINS  %zu SKETCHES%s", drags, pins,
	         e ? drape_edit_sketch_count(e) : 0, e && drape_edit_region(e) ? "  REGION" : "");
	snprintf(l3, sizeof l3, "%s%s   ? KEYS", ed->path, ed->dirty ? " (UNSAVED)" : "");
	char l5[4300];
	snprintf(l4, sizeof l4, "! %s", ed->problem);
	snprintf(l5, sizeof l5,
	         "UNSAVED EDITS: CTRL+S SAVES; CLOSING AGAIN QUITS AND KEEPS THEM IN %s.UNSAVED",
	         ed->path);
	const char *lines[6] = {l0, l1, l2, l3};
	int n = 4;
	if (ed->problem[0])
		lines[n++] = l4;
	if (a->close_asked)
		lines[n++] = l5;
	if (hud_set(&a->hud, lines, n, 2, a->r.w - 16))
		fprintf(stderr, "drape-preview: out of memory for the HUD\n");
}

/* Whether a mesh file is the object name: its file name without the
 * extension, ignoring case (chair.obj is Chair). */
static int mesh_is(const char *path, const char *name)
{
	const char *base = strrchr(path, '/');
	base = base ? base + 1 : path;
	const char *dot = strrchr(base, '.');
	size_t n = dot ? (size_t)(dot - base) : strlen(base);
	return strlen(name) == n && strncasecmp(base, name, n) == 0;
}

/* The meshes whose shadow a per-object shadow edit moves (`shadow object
 * Chair`, or `shadow light 1 object Chair`: the preview's one light), bit
 * i for mesh i; 0 when the shadow moves whole.  A name no mesh has is said
 * once. */
static unsigned long long shadow_objects(app *a)
{
	const drape_edit *e = editor_component_edit(&a->s.ed, COMPONENT_SHADOW);
	const char *const *names = NULL;
	size_t n = e ? drape_edit_objects(e, DRAPE_SHADOW, 1, &names, NULL) : 0;
	if (e && n == 0)
		n = drape_edit_objects(e, DRAPE_SHADOW, 0, &names, NULL);
	unsigned long long bits = 0;
	for (size_t k = 0; k < n; k++) {
		int found = 0;
		for (int i = 0; i < a->o.mesh_count && i < 64; i++)
			if (mesh_is(a->o.meshes[i], names[k])) {
				bits |= 1ull << i;
				found = 1;
			}
		if (!found && !a->objects_warned)
			fprintf(stderr,
			        "drape-preview: the shadow edit's object %s is none of "
			        "the meshes (a mesh is named by its file: chair.obj "
			        "is Chair); its shadow does not move here\n",
			        names[k]);
	}
	if (n)
		a->objects_warned = 1;
	/* names that match no mesh still limit the edit: nothing moves */
	return n && !bits ? 1ull << 63 : bits;
}

static void frame(app *a)
{
	render_scene rs;
	memset(&rs, 0, sizeof rs);
	rs.shadow = editor_map(&a->s.ed, COMPONENT_SHADOW, &rs.shadow_generation);
	rs.texture = editor_map(&a->s.ed, COMPONENT_TEXTURE, &rs.texture_generation);
	rs.shadow_objects = shadow_objects(a);
	rs.show_texture = a->texture_on;
	rs.show_lines = a->lines_on;
	rs.lines_of_texture = a->s.ed.active == COMPONENT_TEXTURE;
	gather_handles(a, &rs);
	if (a->hud_on) {
		set_hud(a);
		rs.hud = &a->hud;
	}
	if (a->help_on) {
		/* large letters where the widest line fits, small ones else */
		size_t widest = 0, n = sizeof key_map / sizeof *key_map;
		for (size_t i = 0; i < n; i++)
			widest = strlen(key_map[i]) > widest ? strlen(key_map[i]) : widest;
		int scale = (int)widest * 12 + 12 <= a->r.w ? 2 : 1;
		if (!a->help.rgba && hud_set(&a->help, key_map, (int)n, scale, a->r.w))
			fprintf(stderr, "drape-preview: out of memory for the key map\n");
		rs.help = a->help.rgba ? &a->help : NULL;
	}
	double t0 = glfwGetTime();
	render(&a->r, &rs);
	glFinish();
	a->frame_ms = 1e3 * (glfwGetTime() - t0);
	glfwSwapBuffers(a->win);
	char title[600];
	if (a->close_asked)
		snprintf(title, sizeof title,
		         "drape-preview: unsaved edits - Ctrl+S saves, "
		         "closing again quits, keeping them in %s.unsaved",
		         a->s.ed.path);
	else
		snprintf(title, sizeof title, "drape-preview  %s%s", a->s.ed.path,
		         a->s.ed.dirty ? " (unsaved)" : "");
	glfwSetWindowTitle(a->win, title);
	if (a->o.stats)
		printf(
		    "frame %.1f ms: passes %.1f, read-back %.1f, map %.1f, "
		    "shading %.1f; solve %.1f ms; exact %zu; block %d; target error %.3f voxels\n",
		    a->frame_ms, a->r.stage_ms[0], a->r.stage_ms[1], a->r.stage_ms[2],
		    a->r.stage_ms[3], a->s.ed.solve_ms, a->r.sm.exact, a->r.sm.block,
		    a->s.ed.report.constraint_error_max / a->r.bias * 2);
	a->redraw = 0;
}

static int on_close(app *a);

/* Replays a script; each event sees the frame of the ones before it. */
static int run_script(app *a, const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f) {
		fprintf(stderr, "drape-preview: cannot read %s\n", path);
		return -1;
	}
	char line[4200], word[32], arg[4096], b[16], mod[16];
	int n = 0, rc = 0;
	while (!rc && fgets(line, sizeof line, f)) {
		n++;
		double x, y;
		int got;
		if (sscanf(line, "%31s", word) != 1 || word[0] == '#')
			continue;
		if (a->redraw)
			frame(a);
		b[0] = mod[0] = 0;
		int bad = 0;
		if (!strcmp(word, "press") &&
		    (got = sscanf(line, "%*s %lf %lf %15s %15s", &x, &y, b, mod)) >= 2) {
			int button = !strcmp(b, "middle") ? 1 : !strcmp(b, "right") ? 2 : 0;
			int alt = !strcmp(b, "alt") || !strcmp(mod, "alt");
			bad = (got >= 3 && button == 0 && strcmp(b, "left") && strcmp(b, "alt")) ||
			      (got == 4 && strcmp(mod, "alt"));
			if (!bad)
				on_press(a, x, y, button, alt);
		} else if (!strcmp(word, "move") && sscanf(line, "%*s %lf %lf", &x, &y) == 2)
			on_move(a, x, y);
		else if (!strcmp(word, "release"))
			on_release(a, a->hold_button);
		else if (!strcmp(word, "wheel") && sscanf(line, "%*s %lf", &x) == 1)
			on_wheel(a, x);
		else if (!strcmp(word, "close")) {
			if (on_close(a))
				break;
		} else if (!strcmp(word, "key") && sscanf(line, "%*s %4095s", arg) == 1)
			bad = on_key(a, arg) != 0;
		else if (!strcmp(word, "screenshot") && sscanf(line, "%*s %4095s", arg) == 1) {
			frame(a);
			rc = screenshot(&a->r, arg);
		} else
			bad = 1;
		if (bad) {
			fprintf(stderr, "%s:%d: cannot read this event: %s", path, n, line);
			rc = -1;
		}
	}
	fclose(f);
	if (!rc && a->redraw)
		frame(a);
	return rc;
}

/* ---- the window ------------------------------------------------------------ */

/* An OpenGL that runs on the CPU: there the map's fragments would cost
 * more than the CPU map's quarter of the queries. */
static int software_gl(const char *renderer)
{
	return renderer && (strstr(renderer, "llvmpipe") || strstr(renderer, "softpipe") ||
	                    strstr(renderer, "SWR"));
}

static void mouse_button(GLFWwindow *w, int button, int action, int mods)
{
	app *a = glfwGetWindowUserPointer(w);
	double x, y;
	glfwGetCursorPos(w, &x, &y);
	int b = button == GLFW_MOUSE_BUTTON_MIDDLE ? 1 : button == GLFW_MOUSE_BUTTON_RIGHT ? 2 : 0;
	if (button > GLFW_MOUSE_BUTTON_MIDDLE)
		return;
	if (action == GLFW_PRESS)
		on_press(a, x, y, b, (mods & GLFW_MOD_ALT) != 0);
	else
		on_release(a, b);
}

static void cursor(GLFWwindow *w, double x, double y)
{
	app *a = glfwGetWindowUserPointer(w);
	on_move(a, x, y);
}

static void scroll(GLFWwindow *w, double dx, double dy)
{
	(void)dx;
	on_wheel(glfwGetWindowUserPointer(w), dy);
}

static void key(GLFWwindow *w, int k, int scancode, int action, int mods)
{
	app *a = glfwGetWindowUserPointer(w);
	(void)scancode;
	if (action != GLFW_PRESS)
		return;
	if (mods & GLFW_MOD_CONTROL) {
		if (k == GLFW_KEY_Z)
			on_key(a, mods & GLFW_MOD_SHIFT ? "ctrl+shift+z" : "ctrl+z");
		else if (k == GLFW_KEY_S)
			on_key(a, "ctrl+s");
		return;
	}
	const char *name = NULL;
	char letter[2] = {0, 0};
	if (k == GLFW_KEY_TAB)
		name = "tab";
	else if (k == GLFW_KEY_DELETE || k == GLFW_KEY_BACKSPACE)
		name = "delete";
	else if (k == GLFW_KEY_ESCAPE)
		name = "escape";
	else if (k == GLFW_KEY_SLASH && (mods & GLFW_MOD_SHIFT))
		name = "?";
	else if (k >= GLFW_KEY_A && k <= GLFW_KEY_Z) {
		letter[0] = (char)('a' + (k - GLFW_KEY_A));
		name = letter;
	}
	if (name)
		on_key(a, name);
}

/* Closing with unsaved edits asks once, in the HUD and the title; closing
 * again quits, and the edits are kept in FILE.unsaved.  Returns whether
 * to quit. */
static int on_close(app *a)
{
	if (a->s.ed.dirty && !a->close_asked) {
		/* asked in the title and in the HUD, which it turns on */
		a->close_asked = 1;
		a->hud_on = 1;
		a->redraw = 1;
		return 0;
	}
	a->quit = 1;
	return 1;
}

static void close_request(GLFWwindow *w)
{
	if (!on_close(glfwGetWindowUserPointer(w)))
		glfwSetWindowShouldClose(w, GLFW_FALSE);
}

int main(int argc, char **argv)
{
	static app a;
	if (parse_args(argc, argv, &a.o)) {
		usage(stderr);
		return 1;
	}
	static char scene_bake[PATH_MAX + 64];
	size_t len = strlen(a.o.bake);
	if (len > 4 && !strcasecmp(a.o.bake + len - 4, ".pov")) {
		if (bake_scene(a.o.bake, scene_bake, sizeof scene_bake)) {
			fprintf(stderr, "drape-preview: the scene %s did not bake\n", a.o.bake);
			return 2;
		}
		a.o.bake = scene_bake;
	}
	a.stroke[0] = malloc(2 * 3 * MAX_STROKE * sizeof(double));
	if (!a.stroke[0] || load_meshes(&a.o, &a.s) || load_edits(&a.o, &a.s))
		return 1;
	a.stroke[1] = a.stroke[0] + 3 * MAX_STROKE;
	a.hud_on = !a.o.no_hud;
	a.texture_on = a.o.texture;
	if (!glfwInit()) {
		fprintf(stderr, "drape-preview: no display (GLFW could not start)\n");
		return 1;
	}
	glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
	glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
	glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
	glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
	glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
	a.win = glfwCreateWindow(a.o.view.width, a.o.view.height, "drape-preview", NULL, NULL);
	if (!a.win) {
		fprintf(stderr, "drape-preview: cannot open an OpenGL 3.3 window\n");
		glfwTerminate();
		return 1;
	}
	glfwMakeContextCurrent(a.win);
	/* the frame is rendered at the window's size in its coordinates,
	 * which the cursor uses; a HiDPI framebuffer gets it scaled up */
	glfwGetFramebufferSize(a.win, &a.r.window_w, &a.r.window_h);
	glfwSetWindowUserPointer(a.win, &a);
	glfwSetMouseButtonCallback(a.win, mouse_button);
	glfwSetCursorPosCallback(a.win, cursor);
	glfwSetScrollCallback(a.win, scroll);
	glfwSetKeyCallback(a.win, key);
	glfwSetWindowCloseCallback(a.win, close_request);
	int rc = 0;
	a.r.map_every_pixel = a.o.every_pixel;
	a.r.timed = a.o.stats;
	const char *gl = (const char *)glGetString(GL_RENDERER);
	a.r.gpu = a.o.map == MAP_GPU || (a.o.map == MAP_AUTO && !software_gl(gl));
	if (renderer_init(&a.r, a.s.vertices, a.s.vertex_count, a.s.lo, a.s.hi, a.s.bake,
	                  &a.o.view)) {
		fprintf(stderr, "drape-preview: OpenGL set-up failed\n");
		rc = 1;
	}
	if (!rc && a.o.stats)
		printf("renderer %s; map on the %s\n", gl ? gl : "unknown",
		       a.r.gpu ? "GPU" : "CPU");
	if (!rc) {
		frame(&a);
		if (a.o.screenshot && screenshot(&a.r, a.o.screenshot))
			rc = 1;
	}
	if (!rc && a.o.script && run_script(&a, a.o.script))
		rc = 1;
	drape_error e;
	while (!rc && !a.quit && !a.o.exit_after && !glfwWindowShouldClose(a.win)) {
		/* the V-cycles a move left owed run while the mouse rests */
		int refined = editor_refine(&a.s.ed, &e);
		if (refined < 0)
			report(&e);
		if (a.redraw || refined > 0)
			frame(&a);
		if (refined > 0)
			glfwPollEvents();
		else
			glfwWaitEvents();
	}
	if (a.s.ed.dirty) {
		char kept[4200];
		if (editor_keep_unsaved(&a.s.ed, kept, sizeof kept, &e))
			report(&e);
		else
			fprintf(stderr,
			        "drape-preview: quitting with unsaved edits; they are "
			        "kept in %s\n",
			        kept);
	}
	glfwDestroyWindow(a.win);
	glfwTerminate();
	editor_close(&a.s.ed);
	drape_bake_free(a.s.bake);
	hud_free(&a.hud);
	hud_free(&a.help);
	free(a.marks);
	free(a.segments);
	free(a.stroke[0]);
	free(a.o.meshes);
	free(a.s.vertices);
	return rc;
}
