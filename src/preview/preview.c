/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape-preview: the GL companion (work in progress).  It renders the
 * meshes lit by a point light with a shadow map, the shadow remapped per
 * pixel through the edit's inverse map; a left drag on a surface drags a
 * shadow (the solve follows each move, warm-started); Ctrl+Z / Ctrl+Shift+Z
 * undo and redo, Ctrl+S saves.  --script replays the same events.
 *
 * Per pixel, the map is evaluated on the CPU from a read-back buffer of
 * surface positions (drape_map_eval_batch, tabulated), and the shading
 * pass looks the light's shadow map up at x = g^-1(y) instead of y.
 */
#include "drape.h"
#include "editor.h"
#include "render.h"
#include "mesh.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct options {
	const char *bake, *edits, *screenshot, *script;
	const char **meshes;
	int mesh_count, exit_after, stats;
	render_view view;
} options;

typedef struct scene {
	float *vertices; /* 7 per vertex: position, normal, object; 3 per triangle */
	size_t vertex_count;
	double lo[3], hi[3];
	drape_bake *bake;
	editor ed;
} scene;

static void usage(FILE *f)
{
	fprintf(f,
	        "usage: drape-preview [options] scene.vdb MESH...\n"
	        "  --edits FILE      the drape { } file to show, edit and save "
	        "(default\n"
	        "                    edits.drape; its first shadow block)\n"
	        "  --light X,Y,Z     the point light (default: above the scene)\n"
	        "  --camera LX,LY,LZ,AX,AY,AZ,ANGLE\n"
	        "                    location, look_at and horizontal angle, as "
	        "POV-Ray's\n"
	        "  --size WxH        the frame (default 1280x720)\n"
	        "  --script FILE     replay events: press X Y, move X Y, release "
	        "X Y,\n"
	        "                    key ctrl+z | ctrl+shift+z | ctrl+s, "
	        "screenshot PNG\n"
	        "  --screenshot PNG  write the first frame as a PNG\n"
	        "  --exit            quit after the first frame (and the script)\n"
	        "  --stats           print each frame's time by stage\n"
	        "mouse: left drag on a surface drags a shadow; keys: Ctrl+Z undo,\n"
	        "Ctrl+Shift+Z redo, Ctrl+S save (the old file kept as FILE.bak)\n");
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
			if (sscanf(argv[++i], "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &c[0], &c[1],
			           &c[2], &c[3], &c[4], &c[5], &c[6]) != 7 ||
			    !(c[6] > 0 && c[6] < 180))
				return -1;
			o->view.has_camera = 1;
		} else if (!strcmp(a, "--stats")) {
			o->stats = 1;
		} else if (!strcmp(a, "--exit")) {
			o->exit_after = 1;
		} else if (!strcmp(a, "--light") && i + 1 < argc) {
			if (sscanf(argv[++i], "%lf,%lf,%lf", &o->view.light[0],
			           &o->view.light[1], &o->view.light[2]) != 3)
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
	return o->bake && o->mesh_count ? 0 : -1;
}

/* The meshes as flat-shaded triangles. */
static int load_meshes(const options *o, scene *s)
{
	mesh m;
	mesh_init(&m);
	drape_error e;
	for (int i = 0; i < o->mesh_count; i++)
		if (mesh_read_file(&m, o->meshes[i], (uint32_t)i, NULL, &e)) {
			fprintf(stderr, "drape-preview: %s\n", e.message);
			mesh_free(&m);
			return -1;
		}
	s->vertex_count = 3 * m.triangle_count;
	s->vertices = malloc(7 * s->vertex_count * sizeof *s->vertices);
	if (!s->vertices) {
		mesh_free(&m);
		return -1;
	}
	for (int a = 0; a < 3; a++) {
		s->lo[a] = INFINITY;
		s->hi[a] = -INFINITY;
	}
	for (size_t t = 0; t < m.triangle_count; t++) {
		double n[3];
		mesh_triangle_cross(&m, t, n);
		double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
		for (int c = 0; c < 3; c++) {
			const double *p = m.xyz + 3 * m.tri[3 * t + c];
			float *v = s->vertices + 7 * (3 * t + c);
			v[6] = (float)m.object[t];
			for (int a = 0; a < 3; a++) {
				v[a] = (float)p[a];
				v[3 + a] = len > 0 ? (float)(n[a] / len) : 0;
				s->lo[a] = p[a] < s->lo[a] ? p[a] : s->lo[a];
				s->hi[a] = p[a] > s->hi[a] ? p[a] : s->hi[a];
			}
		}
	}
	mesh_free(&m);
	return 0;
}

static int load_edits(const options *o, scene *s)
{
	drape_error e;
	if (drape_bake_read(o->bake, &s->bake, &e) ||
	    editor_open(&s->ed, s->bake, o->bake, o->edits, &e)) {
		if (e.line)
			fprintf(stderr, "%s:%d:%d: %s\n", e.file[0] ? e.file : o->edits,
			        e.line, e.column, e.message);
		else
			fprintf(stderr, "drape-preview: %s\n", e.message);
		return -1;
	}
	return 0;
}

/* ---- interaction: the same for the mouse and for a script ------------- */

typedef struct app {
	options o;
	scene s;
	renderer r;
	GLFWwindow *win;
	int pressed, redraw, close_asked;
	double frame_ms;
} app;

/* The surface point under window pixel (x, y), from the last frame. */
static int pick(const app *a, double x, double y, double p[3])
{
	int col = (int)x, row = a->r.h - 1 - (int)y;
	if (col < 0 || row < 0 || col >= a->r.w || row >= a->r.h)
		return 0;
	const float *v = a->r.pos + 4 * ((size_t)row * (size_t)a->r.w + (size_t)col);
	if (v[3] == 0)
		return 0;
	for (int k = 0; k < 3; k++)
		p[k] = v[k];
	return 1;
}

static void report(const drape_error *e)
{
	fprintf(stderr, "drape-preview: %s\n", e->message);
}

static void on_press(app *a, double x, double y)
{
	double p[3];
	drape_error e;
	if (!pick(a, x, y, p))
		return;
	a->pressed = 1;
	if (editor_add_drag(&a->s.ed, p, p, &e))
		report(&e);
	a->redraw = 1;
}

static void on_move(app *a, double x, double y)
{
	double p[3];
	drape_error e;
	if (!a->pressed || !pick(a, x, y, p))
		return;
	if (editor_move_target(&a->s.ed, p, &e))
		report(&e);
	a->redraw = 1;
}

static void on_release(app *a)
{
	a->pressed = 0;
	editor_end_drag(&a->s.ed);
}

static void on_key(app *a, const char *key)
{
	drape_error e;
	drape_status st = DRAPE_OK;
	if (!strcmp(key, "ctrl+z"))
		st = editor_undo(&a->s.ed, &e);
	else if (!strcmp(key, "ctrl+shift+z"))
		st = editor_redo(&a->s.ed, &e);
	else if (!strcmp(key, "ctrl+s")) {
		st = editor_save(&a->s.ed, &e);
		if (!st)
			fprintf(stderr, "drape-preview: saved %s\n", a->s.ed.path);
	}
	if (st)
		report(&e);
	a->redraw = 1;
}

static void frame(app *a)
{
	double t0 = glfwGetTime();
	render(&a->r, a->s.ed.map);
	glFinish();
	a->frame_ms = 1e3 * (glfwGetTime() - t0);
	glfwSwapBuffers(a->win);
	char title[200];
	snprintf(title, sizeof title,
	         "drape-preview  %s%s  shadow  %zu drags  frame %.0f ms  solve %.0f ms",
	         a->s.ed.path, a->s.ed.dirty ? " (unsaved)" : "",
	         drape_edit_constraint_count(drape_edit_list_get(a->s.ed.list, a->s.ed.index)),
	         a->frame_ms, a->s.ed.solve_ms);
	glfwSetWindowTitle(a->win, title);
	if (a->o.stats)
		printf("frame %.1f ms: passes %.1f, read-back %.1f, map %.1f, "
		       "shading %.1f; solve %.1f ms\n",
		       a->frame_ms, a->r.stage_ms[0], a->r.stage_ms[1], a->r.stage_ms[2],
		       a->r.stage_ms[3], a->s.ed.solve_ms);
	a->redraw = 0;
}

/* Replays a script; each event sees the frame of the ones before it. */
static int run_script(app *a, const char *path)
{
	FILE *f = fopen(path, "r");
	if (!f) {
		fprintf(stderr, "drape-preview: cannot read %s\n", path);
		return -1;
	}
	char line[4200], word[32], arg[4096];
	int n = 0, rc = 0;
	while (!rc && fgets(line, sizeof line, f)) {
		n++;
		double x, y;
		if (line[0] == '#' || sscanf(line, "%31s", word) != 1)
			continue;
		if (a->redraw)
			frame(a);
		if (!strcmp(word, "press") && sscanf(line, "%*s %lf %lf", &x, &y) == 2)
			on_press(a, x, y);
		else if (!strcmp(word, "move") && sscanf(line, "%*s %lf %lf", &x, &y) == 2)
			on_move(a, x, y);
		else if (!strcmp(word, "release"))
			on_release(a);
		else if (!strcmp(word, "key") && sscanf(line, "%*s %4095s", arg) == 1)
			on_key(a, arg);
		else if (!strcmp(word, "screenshot") && sscanf(line, "%*s %4095s", arg) == 1) {
			frame(a);
			rc = screenshot(&a->r, arg);
		} else {
			fprintf(stderr, "%s:%d: cannot read this event: %s", path, n, line);
			rc = -1;
		}
	}
	fclose(f);
	if (!rc && a->redraw)
		frame(a);
	return rc;
}

static void mouse_button(GLFWwindow *w, int button, int action, int mods)
{
	app *a = glfwGetWindowUserPointer(w);
	(void)mods;
	if (button != GLFW_MOUSE_BUTTON_LEFT)
		return;
	double x, y;
	glfwGetCursorPos(w, &x, &y);
	if (action == GLFW_PRESS)
		on_press(a, x, y);
	else
		on_release(a);
}

static void cursor(GLFWwindow *w, double x, double y)
{
	on_move(glfwGetWindowUserPointer(w), x, y);
}

static void key(GLFWwindow *w, int k, int scancode, int action, int mods)
{
	app *a = glfwGetWindowUserPointer(w);
	(void)scancode;
	if (action != GLFW_PRESS || !(mods & GLFW_MOD_CONTROL))
		return;
	if (k == GLFW_KEY_Z)
		on_key(a, mods & GLFW_MOD_SHIFT ? "ctrl+shift+z" : "ctrl+z");
	else if (k == GLFW_KEY_S)
		on_key(a, "ctrl+s");
}

/* Closing with unsaved edits asks once, in the title: close again to
 * discard them. */
static void close_request(GLFWwindow *w)
{
	app *a = glfwGetWindowUserPointer(w);
	if (a->s.ed.dirty && !a->close_asked) {
		a->close_asked = 1;
		glfwSetWindowShouldClose(w, GLFW_FALSE);
		glfwSetWindowTitle(w, "drape-preview: unsaved edits - Ctrl+S saves, "
		                      "closing again discards them");
	}
}

int main(int argc, char **argv)
{
	static app a;
	if (parse_args(argc, argv, &a.o)) {
		usage(stderr);
		return 1;
	}
	if (load_meshes(&a.o, &a.s) || load_edits(&a.o, &a.s))
		return 1;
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
	glfwSetWindowUserPointer(a.win, &a);
	glfwSetMouseButtonCallback(a.win, mouse_button);
	glfwSetCursorPosCallback(a.win, cursor);
	glfwSetKeyCallback(a.win, key);
	glfwSetWindowCloseCallback(a.win, close_request);
	int rc = 0;
	a.r.timed = a.o.stats;
	drape_bake_summary sum;
	drape_bake_summarize(a.s.bake, &sum);
	if (renderer_init(&a.r, a.s.vertices, a.s.vertex_count, a.s.lo, a.s.hi,
	                  sum.voxel_size, &a.o.view)) {
		fprintf(stderr, "drape-preview: OpenGL set-up failed\n");
		rc = 1;
	}
	if (!rc && a.o.stats)
		printf("renderer %s\n", (const char *)glGetString(GL_RENDERER));
	if (!rc) {
		frame(&a);
		if (a.o.screenshot && screenshot(&a.r, a.o.screenshot))
			rc = 1;
	}
	if (!rc && a.o.script && run_script(&a, a.o.script))
		rc = 1;
	while (!rc && !a.o.exit_after && !glfwWindowShouldClose(a.win)) {
		if (a.redraw)
			frame(&a);
		glfwWaitEvents();
	}
	if (a.s.ed.dirty && a.o.exit_after)
		fprintf(stderr, "drape-preview: quitting with unsaved edits (the script "
		                "did not save them)\n");
	glfwDestroyWindow(a.win);
	glfwTerminate();
	editor_close(&a.s.ed);
	drape_bake_free(a.s.bake);
	return rc;
}
