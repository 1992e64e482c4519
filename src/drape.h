/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
 * drape.h - public C API of libdrape.
 *
 * Drape moves signals (shadows, textures, caustics, ...) over the surfaces of
 * a scene by an on-surface deformation (Ritschel et al. 2010).  Conventions:
 *
 *  - every fallible call returns a drape_status and fills a caller-owned
 *    drape_error (which may be NULL when the caller does not care);
 *  - types are opaque and created/destroyed in pairs (drape_X_free accepts
 *    NULL);
 *  - the library never prints, exits or aborts on user input and keeps no
 *    global mutable state, so independent objects may be used from any
 *    number of threads.
 */
#ifndef DRAPE_H
#define DRAPE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define DRAPE_API __attribute__((visibility("default")))
#else
#define DRAPE_API
#endif

/* ---- version ------------------------------------------------------------ */

#define DRAPE_VERSION_MAJOR 0
#define DRAPE_VERSION_MINOR 1
#define DRAPE_VERSION_PATCH 0

/* "MAJOR.MINOR.PATCH" of the library actually linked. */
DRAPE_API const char *drape_version(void);

/* ---- errors ------------------------------------------------------------- */

typedef enum drape_status {
	DRAPE_OK = 0,
	DRAPE_E_INVALID,   /* bad argument from the calling program */
	DRAPE_E_INPUT,     /* bad user input: a file's content or an edit */
	DRAPE_E_IO,        /* a file could not be opened, read or written */
	DRAPE_E_NOMEM,     /* out of memory */
	DRAPE_E_CANCELLED, /* a progress callback asked to stop */
	DRAPE_E_INTERNAL   /* a bug in Drape or a library it uses */
} drape_status;

#define DRAPE_ERROR_TEXT 512

/*
 * Where and why a call failed.  Fixed-size buffers so that filling it never
 * allocates (and so works when memory has run out).  line/column are 1-based;
 * 0 means unknown.  file is empty when the error is not about a file.
 */
typedef struct drape_error {
	drape_status code;
	int line;
	int column;
	char file[DRAPE_ERROR_TEXT];
	char message[DRAPE_ERROR_TEXT];
} drape_error;

/* Resets err to DRAPE_OK with empty texts.  NULL is accepted. */
DRAPE_API void drape_error_clear(drape_error *err);

/* A short English name of a status, e.g. "bad input". Never NULL. */
DRAPE_API const char *drape_status_name(drape_status code);

/*
 * Writes "FILE:LINE:COL: message" (the parts that are known) into buf,
 * always NUL-terminated; returns the length the full text would have.
 */
DRAPE_API size_t drape_error_format(const drape_error *err, char *buf,
                                    size_t size);

/* ---- progress ----------------------------------------------------------- */

/*
 * Long operations report through this callback: phase is a short name
 * ("read", "grid", ...), done/total count that phase's work units (total is
 * 0 when unknown).  Return nonzero to cancel: the operation then fails with
 * DRAPE_E_CANCELLED and leaves no partial output.  Called from the thread
 * that called the operation, never concurrently.
 */
typedef int (*drape_progress_fn)(void *user, const char *phase, uint64_t done,
                                 uint64_t total);

typedef struct drape_progress {
	drape_progress_fn fn; /* may be NULL: no reports */
	void *user;
} drape_progress;

/* ---- bake: the scene's offset grid and deformation points --------------- */

typedef struct drape_bake drape_bake;

/* The ranges drape_bake_options accept. */
#define DRAPE_RESOLUTION_MIN 8
#define DRAPE_RESOLUTION_MAX 16384
#define DRAPE_BAND_MIN 1
#define DRAPE_BAND_MAX 64
#define DRAPE_LEVELS_MAX 16

typedef struct drape_bake_options {
	int resolution;  /* voxels across the longest scene axis (256) */
	double band;     /* narrow band half-width in voxels (3) */
	double r0;       /* coarsest spacing; 0: 5 % of the bbox diagonal */
	int levels;      /* hierarchy levels; 0: 5, or from points */
	uint64_t points; /* 0, or the wanted finest-level count */
	uint64_t seed;   /* random seed (1) */
	int threads;     /* 0: all cores */
} drape_bake_options;

DRAPE_API void drape_bake_options_init(drape_bake_options *opt);

/*
 * Triangles in memory, the bake's one way in: pointers, counts and a
 * stride, as a program holds them (a renderer's scene, a DCC's export).
 * Each triangle belongs to an object: the cloth is never tied across
 * objects, and an edge is open when no other triangle of the same object
 * shares it.  Degenerate triangles (a repeated vertex, zero area) are left
 * out and counted.
 */
typedef struct drape_object_info {
	const char *name;    /* for `drape info`; NULL: "object N" */
	uint64_t checksum;   /* of the source (a file's bytes); 0: FNV-1a 64
	                        of the object's triangles as given */
	uint64_t degenerate; /* faces the source already left out */
} drape_object_info;

typedef struct drape_triangles {
	const double *positions; /* x, y, z of vertex i at byte offset
	                            i * position_stride */
	size_t position_stride;  /* bytes; 0: 3 doubles */
	size_t vertex_count;
	const uint32_t *indices; /* 3 per triangle, < vertex_count */
	size_t triangle_count;
	const uint32_t *objects; /* per triangle, < object_count; NULL: 0 */
	size_t object_count;     /* 0: 1 */
	const drape_object_info *info; /* object_count of them, or NULL */
} drape_triangles;

/*
 * Bakes triangles into a bake: the closest-point grid and the deformation
 * point hierarchy.  Progress phases: "topology", "grid", "sampling".
 */
DRAPE_API drape_status drape_bake_triangles(const drape_triangles *tri,
                                            const drape_bake_options *opt,
                                            const drape_progress *progress,
                                            drape_bake **out, drape_error *err);

/*
 * Mesh files (OBJ, PLY, OFF, STL, by extension) as triangles: object i is
 * file i, named by its path, with the checksum of its bytes.  Errors name
 * the file and, for text formats, the line.
 */
typedef struct drape_mesh drape_mesh;

DRAPE_API drape_status drape_mesh_read(const char *const *paths, size_t count,
                                       const drape_progress *progress,
                                       drape_mesh **out, drape_error *err);
/* A view of the mesh's arrays, valid while the mesh lives. */
DRAPE_API void drape_mesh_triangles(const drape_mesh *mesh,
                                    drape_triangles *out);
DRAPE_API void drape_mesh_free(drape_mesh *mesh);

/*
 * Triangles of a bake's surfaces, made from the bake alone (a scene bake
 * has no mesh files): where the signed distance its closest-point grid
 * gives changes sign, by marching tetrahedra, each vertex on the surface.
 * The sign is the side of the nearest deformation point's normal; each
 * triangle belongs to that point's object, named as in the bake.  For
 * drawing (drape-preview), not for baking again.
 */
DRAPE_API drape_status drape_bake_tessellate(const drape_bake *bake,
                                             drape_mesh **out,
                                             drape_error *err);

/*
 * drape_mesh_read, then drape_bake_triangles.  Progress phases: "read",
 * "topology", "grid", "sampling".
 */
DRAPE_API drape_status drape_bake_meshes(const char *const *paths, size_t count,
                                         const drape_bake_options *opt,
                                         const drape_progress *progress,
                                         drape_bake **out, drape_error *err);

/*
 * Surfaces known only through rays: a renderer's scene of planes,
 * primitives and CSG, whatever it can intersect.  The bake samples each
 * object with rays along the three axes, a fraction of a voxel apart
 * (tri-dexel sampling: exact surface points and normals), and asks for a
 * few more rays where it refines closest points; nothing is tessellated.
 */
typedef struct drape_surface_hit {
	double t;         /* along the ray: origin + t * direction */
	double normal[3]; /* at the hit, either orientation, any length > 0 */
} drape_surface_hit;

typedef struct drape_surface_object {
	const char *name; /* for `drape info`, e.g. "Ball (sphere, a.pov:3)" */
	/* Its bounding box, or infinite != 0 (a plane, an unbounded
	 * quadric, a union holding one): then it is clipped to the bake box
	 * and its bounds are those of its finite parts, which size the box
	 * (none: min > max).  An object whose box holds every other finite
	 * one, farther from them on every side than 4 times their size (a
	 * sky sphere; not a room, whose floor the furniture stands on), is
	 * clipped too. */
	double bounds_min[3], bounds_max[3];
	int infinite;
} drape_surface_object;

typedef struct drape_surfaces {
	size_t object_count;
	const drape_surface_object *objects;
	/*
	 * Every intersection of object `object` with the ray origin +
	 * t * direction (direction of unit length), 0 < t < t_max, in any
	 * order: writes at most `capacity` of them to hits and returns how
	 * many there are (more than capacity: asked again with room), or -1
	 * when it cannot.  Called from up to `threads` threads at once, each
	 * with its own `thread` in [0, threads).
	 */
	int (*intersect)(void *user, int thread, size_t object,
	                 const double origin[3], const double direction[3],
	                 double t_max, drape_surface_hit *hits, int capacity);
	void *user;
	int threads; /* at most this many calls at once (>= 1) */
	/*
	 * Whether point, where a ray met object `object`, is hidden inside
	 * another object (an opaque solid that does not hold the camera: the
	 * part of a floor inside a ball sunk into it); hidden hits are not
	 * sampled, so objects that pass through each other meet at a crease.
	 * NULL: nothing is hidden.  Called like intersect.
	 */
	int (*hidden)(void *user, int thread, size_t object,
	              const double point[3]);
} drape_surfaces;

/* The sampled surfaces, before the grid and the points are built. */
typedef struct drape_scan drape_scan;

/*
 * Samples the surfaces inside box (x0, y0, z0, x1, y1, z1; NULL: the
 * bounds of the finite objects grown by DRAPE_SCAN_MARGIN of their
 * longest side on every side).  The scan keeps a pointer to s: it must
 * outlive the scan.  Progress phase: "scan".
 */
#define DRAPE_SCAN_MARGIN 0.1
DRAPE_API drape_status drape_scan_surfaces(const drape_surfaces *s,
                                           const double *box,
                                           const drape_bake_options *opt,
                                           const drape_progress *progress,
                                           drape_scan **out, drape_error *err);

/* The box drape_scan_surfaces would choose for these surfaces: to bake
 * some objects of a scene in the box of all of them. */
DRAPE_API drape_status drape_surfaces_box(const drape_surfaces *s,
                                          double box[6], drape_error *err);

/* What the scan found: the box, and per object its samples and whether
 * it was clipped to the box (infinite, or a backdrop). */
DRAPE_API void drape_scan_box(const drape_scan *scan, double box[6]);
DRAPE_API uint64_t drape_scan_object_samples(const drape_scan *scan,
                                             size_t object, int *clipped);
/* The share of an object's sampled area, 0 to 1, whose other side lies
 * within two voxels, turned the other way: a wall that thin (a floor box:
 * both sides fall within one voxel's reach, and an edit there mixes them)
 * or a gap that narrow; and how far apart those sides typically are (by
 * area; 0 when there are none). */
DRAPE_API double drape_scan_object_thin(const drape_scan *scan, size_t object,
                                        double *thickness);

/* A key for everything the bake of this scan depends on: the samples'
 * positions and normals, the options, the format and libdrape's version.
 * Equal keys, equal bakes (a cache's name). */
DRAPE_API uint64_t drape_scan_key(const drape_scan *scan);

/* Bakes a scan: the closest-point grid (refined with the surfaces'
 * rays) and the deformation points.  Phases "grid", "sampling". */
DRAPE_API drape_status drape_bake_scan(const drape_scan *scan,
                                       const drape_progress *progress,
                                       drape_bake **out, drape_error *err);

DRAPE_API void drape_scan_free(drape_scan *scan);

/* Writes the bake as an OpenVDB file, atomically (temporary file in the
 * same folder, then rename).  Same bake, same bytes.  The closest points
 * are packed (doc/bake.md): a MaskGrid `band` of the narrow band carries
 * them as metadata, which other tools keep as opaque bytes; reading the
 * file gives back the same packed bytes. */
DRAPE_API drape_status drape_bake_write(const drape_bake *bake,
                                        const char *path, drape_error *err);

/* Writes the bake with its closest points as a standard Vec3SGrid
 * `closest_point` of world positions (within 0.01 voxel of the packed
 * ones), as Houdini, Blender and vdb_print read them, instead of the
 * packed band; up to four times the size.  drape reads it too. */
DRAPE_API drape_status drape_bake_export(const drape_bake *bake,
                                         const char *path, drape_error *err);

DRAPE_API drape_status drape_bake_read(const char *path, drape_bake **out,
                                       drape_error *err);

DRAPE_API void drape_bake_free(drape_bake *bake);

/* A summary of a bake, for `drape info` and for programs. */
typedef struct drape_bake_summary {
	int resolution;
	double voxel_size, band;
	double r0, rM;
	int levels;
	uint64_t seed;
	double bounds_min[3], bounds_max[3];
	uint64_t points;           /* finest level */
	uint64_t level_points[16]; /* |H_j|, cumulative */
	double level_radius[16];
	uint64_t bricks, active_voxels;
	uint64_t memory_bytes; /* in-memory size of grid and points */
	size_t mesh_count;
	/* a hash of the points, their levels and the voxel size: what a
	 * solution is tied to (two bakes with the same identity solve an
	 * edit to the same solution) */
	uint64_t identity;
} drape_bake_summary;

DRAPE_API void drape_bake_summarize(const drape_bake *bake,
                                    drape_bake_summary *out);

/* Name, checksum, triangle and degenerate-face counts of the bake's
 * object i (< mesh_count): a mesh file, or an object given in memory. */
DRAPE_API drape_status drape_bake_object_info(
    const drape_bake *bake, size_t i, const char **name, uint64_t *checksum,
    uint64_t *triangles, uint64_t *degenerate, drape_error *err);

/* The surface samples object i of a scene bake had (0 for a mesh). */
DRAPE_API uint64_t drape_bake_object_samples(const drape_bake *bake, size_t i);

/* The smallest distance between two points of level j (measured). */
DRAPE_API drape_status drape_bake_min_distance(const drape_bake *bake,
                                               int level, double *out,
                                               drape_error *err);

/* Closest surface point to p from the offset grid (trilinear); returns 0
 * when p is outside the narrow band. */
DRAPE_API int drape_bake_closest(const drape_bake *bake, const float p[3],
                                 float out[3]);

/* ---- meshes as POV-Ray sees them ---------------------------------------- */

typedef struct drape_mesh_pov_options {
	const char *name;      /* the #declare'd identifier; NULL: from the
	                          file name ("room.obj" -> room_mesh) */
	double crease_degrees; /* faces meeting at a sharper angle keep
	                          their own normals (30); 180: all smooth,
	                          0: all flat */
} drape_mesh_pov_options;

DRAPE_API void drape_mesh_pov_options_init(drape_mesh_pov_options *opt);

/*
 * A mesh file (OBJ, PLY, OFF, STL) as a POV-Ray mesh2 { } with normals:
 * the same vertices and triangles the bake reads (degenerate faces are
 * left out of both), so a scene renders exactly the baked geometry.
 * *text is malloc'ed and NUL-terminated.
 */
DRAPE_API drape_status drape_mesh_pov(const char *path,
                                      const drape_mesh_pov_options *opt,
                                      char **text, size_t *size,
                                      drape_error *err);

/* ---- edits: the drape { } blocks ---------------------------------------- */

/* The shading components an edit can move (a bit set). */
typedef enum drape_component {
	DRAPE_SHADOW = 1 << 0,
	DRAPE_REFLECTION = 1 << 1,
	DRAPE_REFRACTION = 1 << 2,
	DRAPE_TEXTURE = 1 << 3,
	DRAPE_CAUSTIC = 1 << 4,
	DRAPE_INDIRECT = 1 << 5
} drape_component;

/* How many components there are: bits 1 << 0 .. 1 << (COUNT - 1). */
#define DRAPE_COMPONENT_COUNT 6

/* Keyword of a single component bit ("shadow", ...), NULL otherwise. */
DRAPE_API const char *drape_component_name(unsigned component);

typedef enum drape_constraint_kind {
	DRAPE_DRAG, /* x_c moves to y_c */
	DRAPE_PIN   /* x_c stays: y_c == x_c */
} drape_constraint_kind;

/* Where in its source an element was written (line/column 0: unknown). */
typedef struct drape_source_pos {
	int line, column;
} drape_source_pos;

typedef struct drape_constraint {
	drape_constraint_kind kind;
	double from[3], to[3];
	drape_source_pos pos;
} drape_constraint;

typedef struct drape_sketch {
	size_t from_count, to_count;
	const double *from, *to; /* 3 per control point */
	int samples;
	drape_source_pos pos;
} drape_sketch;

typedef struct drape_region {
	int present;
	double center[3];
	double radius;
	int geodesic;
	drape_source_pos pos;
} drape_region;

/* One drape { } block. */
typedef struct drape_edit drape_edit;

DRAPE_API drape_edit *drape_edit_new(void);
DRAPE_API void drape_edit_free(drape_edit *edit);

/* Builders, for programs (the POV-Ray plug-in, the preview).  pos may be
 * NULL.  Fail only on bad arguments or memory. */
DRAPE_API drape_status drape_edit_set_bake(drape_edit *e, const char *path,
                                           const drape_source_pos *pos,
                                           drape_error *err);
/* light: 1-based light number for shadows, 0 = every light. */
DRAPE_API drape_status drape_edit_add_component(drape_edit *e,
                                                unsigned component, int light,
                                                const drape_source_pos *pos,
                                                drape_error *err);
/* Limits a component the edit names (light as for
 * drape_edit_add_component) to the signal of one more object, named by
 * the identifier the scene #declared it with: `shadow light 1 object
 * Chair` moves the shadow Chair casts and no other.  Shadows, reflections
 * and refractions; a name given twice counts once.  Without any, the
 * whole component moves. */
DRAPE_API drape_status drape_edit_add_object(drape_edit *e, unsigned component,
                                             int light, const char *name,
                                             const drape_source_pos *pos,
                                             drape_error *err);
DRAPE_API drape_status drape_edit_add_drag(drape_edit *e, const double from[3],
                                           const double to[3],
                                           const drape_source_pos *pos,
                                           drape_error *err);
/* Moves drag i's target (an editor dragging a handle). */
DRAPE_API drape_status drape_edit_move_target(drape_edit *e, size_t i,
                                              const double to[3],
                                              drape_error *err);
DRAPE_API drape_status drape_edit_remove_constraint(drape_edit *e, size_t i,
                                                    drape_error *err);
DRAPE_API drape_status drape_edit_add_pin(drape_edit *e, const double at[3],
                                          const drape_source_pos *pos,
                                          drape_error *err);
DRAPE_API drape_status drape_edit_set_region(drape_edit *e,
                                             const double center[3],
                                             double radius, int geodesic,
                                             const drape_source_pos *pos,
                                             drape_error *err);
DRAPE_API drape_status drape_edit_add_sketch(drape_edit *e, const double *from,
                                             size_t from_count,
                                             const double *to, size_t to_count,
                                             int samples,
                                             const drape_source_pos *pos,
                                             drape_error *err);
DRAPE_API drape_status drape_edit_remove_sketch(drape_edit *e, size_t i,
                                                drape_error *err);
/* The edit then reaches the whole bake again. */
DRAPE_API void drape_edit_clear_region(drape_edit *e);
DRAPE_API drape_status drape_edit_set_weights(drape_edit *e, double distance,
                                              double surface, drape_error *err);
DRAPE_API drape_status drape_edit_set_vcycles(drape_edit *e, int vcycles,
                                              drape_error *err);
/* The block's drags, pins, region and sketches move with one object of
 * the scene, named by the identifier it was #declared with (`follow
 * Car`): written where they are at an animation's reference frame, they
 * are carried by that object's motion at each frame (drape_edit_carry). */
DRAPE_API drape_status drape_edit_set_follow(drape_edit *e, const char *name,
                                             const drape_source_pos *pos,
                                             drape_error *err);
/* Carries every position of the block (drag sources and targets, pins,
 * the region's centre, the sketches' control points) by the affine map
 * m, row-major 3x4: x'_i = m[4i] x + m[4i+1] y + m[4i+2] z + m[4i+3].
 * The region's radius is kept: the map is meant to be a rigid motion. */
DRAPE_API void drape_edit_carry(drape_edit *e, const double m[12]);

/* Accessors. */
DRAPE_API const char *drape_edit_bake(const drape_edit *e); /* NULL: none */
DRAPE_API unsigned drape_edit_components(const drape_edit *e);
/* Lights whose shadow the edit moves; count 0 with DRAPE_SHADOW set means
 * every light. */
DRAPE_API size_t drape_edit_shadow_lights(const drape_edit *e,
                                          const int **lights);
DRAPE_API size_t drape_edit_constraint_count(const drape_edit *e);
DRAPE_API const drape_constraint *drape_edit_constraint(const drape_edit *e,
                                                        size_t i);
DRAPE_API size_t drape_edit_sketch_count(const drape_edit *e);
DRAPE_API const drape_sketch *drape_edit_sketch(const drape_edit *e, size_t i);
DRAPE_API const drape_region *drape_edit_region(const drape_edit *e);
DRAPE_API void drape_edit_weights(const drape_edit *e, double *distance,
                                  double *surface);
DRAPE_API int drape_edit_vcycles(const drape_edit *e);
/* The object the block follows (NULL: none), and where it was named. */
DRAPE_API const char *drape_edit_follow(const drape_edit *e,
                                        drape_source_pos *pos);
DRAPE_API drape_source_pos drape_edit_pos(const drape_edit *e);
DRAPE_API drape_source_pos drape_edit_bake_pos(const drape_edit *e);
/* Where a component was first named; with light > 0 (shadows), where
 * that light was.  {0, 0} when the edit does not name it. */
DRAPE_API drape_source_pos drape_edit_component_pos(const drape_edit *e,
                                                    unsigned component,
                                                    int light);

/* The objects a component is limited to (light > 0: that light's shadow;
 * 0: the shadow of every light), and where each was named; 0 when the
 * whole component moves.  The arrays belong to the edit. */
DRAPE_API size_t drape_edit_objects(const drape_edit *e, unsigned component,
                                    int light, const char *const **names,
                                    const drape_source_pos **pos);

/* Equal content (positions in the source are not compared). */
DRAPE_API int drape_edit_equal(const drape_edit *a, const drape_edit *b);

/*
 * The block's grammar lives here alone.  A program with a parser of its
 * own reads a block through a drape_reader: libdrape asks it for the next
 * token, and for a number, a vector or a string where the grammar wants
 * one, which the program's parser reads as it likes (povray-drape:
 * expressions, #declare'd names, macros, clock).  drape_edits_parse is
 * the same grammar over a reader of the literal text form.
 */
typedef enum drape_token_kind {
	DRAPE_TOKEN_END,   /* the end of the input */
	DRAPE_TOKEN_WORD,  /* a name */
	DRAPE_TOKEN_PUNCT, /* one character of { } , < > */
	DRAPE_TOKEN_OTHER  /* anything else (a number, a string, ...) */
} drape_token_kind;

#define DRAPE_TOKEN_TEXT 64

typedef struct drape_token {
	drape_token_kind kind;
	char text[DRAPE_TOKEN_TEXT]; /* the token as written, cut to fit */
	drape_source_pos pos;
} drape_token;

/*
 * Each call returns DRAPE_OK or fills err (the reader's own message and
 * position; a reader that reports errors its own way may return
 * DRAPE_E_INPUT with any message, and the parse then stops there).
 * what names the thing the grammar expects, for messages: "the region's
 * radius" (number), "after 'drag'" (vector), "a file name in quotes after
 * 'bake'" (string).
 */
typedef struct drape_reader {
	void *user;
	/* the next token, left unread */
	drape_status (*peek)(void *user, drape_token *tok, drape_error *err);
	/* reads the token peek showed */
	drape_status (*skip)(void *user, drape_error *err);
	drape_status (*number)(void *user, const char *what, double *out,
	                       drape_error *err);
	drape_status (*vector)(void *user, const char *what, double out[3],
	                       drape_error *err);
	/* *out is malloc'ed, NUL-terminated, and set only on success */
	drape_status (*string)(void *user, const char *what, char **out,
	                       drape_error *err);
} drape_reader;

/*
 * Reads one block from its '{' to its '}' (the word "drape" already read,
 * at `at`).  name is the file name for the errors the grammar reports.
 */
DRAPE_API drape_status drape_edit_read(const drape_reader *reader,
                                       const char *name, drape_source_pos at,
                                       drape_edit **out, drape_error *err);

/* A parsed file: zero or more blocks. */
typedef struct drape_edit_list drape_edit_list;

/*
 * Parses the literal form of drape { } blocks from text (size bytes, need
 * not be NUL-terminated).  name is used in error positions.  Never reads
 * past size.
 */
DRAPE_API drape_status drape_edits_parse(const char *text, size_t size,
                                         const char *name,
                                         drape_edit_list **out,
                                         drape_error *err);
DRAPE_API drape_status drape_edits_read(const char *path, drape_edit_list **out,
                                        drape_error *err);
DRAPE_API size_t drape_edit_list_count(const drape_edit_list *l);
DRAPE_API drape_edit *drape_edit_list_get(const drape_edit_list *l, size_t i);
DRAPE_API drape_edit_list *drape_edit_list_new(void);
/* Takes ownership of e. */
DRAPE_API drape_status drape_edit_list_add(drape_edit_list *l, drape_edit *e,
                                           drape_error *err);
DRAPE_API void drape_edit_list_free(drape_edit_list *l);

/* The canonical literal form (valid POV-Ray SDL for povray-drape);
 * *text is malloc'ed and NUL-terminated.  Parsing it gives an equal edit. */
DRAPE_API drape_status drape_edits_format(const drape_edit_list *l, char **text,
                                          drape_error *err);
/* The canonical literal form of one block (as drape_edits_format writes
 * it, without the file's heading comment). */
DRAPE_API drape_status drape_edit_format(const drape_edit *e, char **text,
                                         drape_error *err);
/* Writes the canonical form atomically. */
DRAPE_API drape_status drape_edits_write(const drape_edit_list *l,
                                         const char *path, drape_error *err);
/* As drape_edits_write, keeping what was at path first as backup (its
 * bytes, also written atomically): an interrupted save leaves the old or
 * the new file at path, and the old one at backup. */
DRAPE_API drape_status drape_edits_save(const drape_edit_list *l,
                                        const char *path, const char *backup,
                                        drape_error *err);

/* ---- solving: constraints -> deformed deformation points ---------------- */

/*
 * What a solve needs from a bake that does not depend on the edit: the
 * 18-nearest-neighbour springs of every level, the coarse-to-fine transfer
 * weights (paper Eq. 6).  Build once per bake, reuse for every solve; the
 * bake must outlive it.  A solver serves one solve at a time.
 */
typedef struct drape_solver drape_solver;

/* The deformed points of one edit: position and rotation per point. */
typedef struct drape_solution drape_solution;

DRAPE_API drape_status drape_solver_new(const drape_bake *bake, int threads,
                                        drape_solver **out, drape_error *err);
DRAPE_API void drape_solver_free(drape_solver *solver);

typedef struct drape_solve_options {
	int threads;      /* 0: all cores */
	int vcycles;      /* 0: the edit's (default 10) */
	double tolerance; /* stop early after a V-cycle in which 99 % of the
	                     points moved less than this fraction of r_M;
	                     0: 0.1 */
	int single_level; /* benchmark only: relax the finest level alone */
	/* local/global steps of the coarsest level per V-cycle; 0: 12.  An
	 * editor that re-solves on every mouse move, warm-started, may ask
	 * for fewer: each move then costs less, and the solves after it
	 * carry the coarse solution on */
	int coarse_iterations;
} drape_solve_options;

DRAPE_API void drape_solve_options_init(drape_solve_options *opt);

#define DRAPE_MAX_HISTORY 64
enum {
	DRAPE_PHASE_SETUP,
	DRAPE_PHASE_COARSE,
	DRAPE_PHASE_ROTATIONS,
	DRAPE_PHASE_TRANSFER,
	DRAPE_PHASE_RELAX,
	DRAPE_PHASE_OTHER,
	DRAPE_SOLVE_PHASES
};

typedef struct drape_solve_report {
	size_t points, constraints;
	double constraint_error_max, constraint_error_mean; /* scene units */
	double surface_p50, surface_p99, surface_max;       /* in voxels */
	size_t off_band; /* deformed points outside the narrow band */
	double strain_mean, strain_max; /* | |d| / rest - 1 |, finest springs */
	size_t foldovers;
	int vcycles;            /* V-cycles run (0 where the flow carried) */
	int flow_steps;         /* steps of the region's flow, or 0 */
	uint64_t point_updates; /* relaxation updates of single points */
	double seconds;
	/* where the time went: set-up (constraints, binding, region), the
	 * coarsest level's solve, rotations, Eq. 6 transfers, relaxation,
	 * and the rest (constraint steps, the final rotations, the report) */
	double phase_seconds[DRAPE_SOLVE_PHASES];
	/* after each V-cycle: max constraint error (the convergence curve)
	 * and the largest move of a point in it, in r_M */
	int history_count;
	double history[DRAPE_MAX_HISTORY];
	double moved[DRAPE_MAX_HISTORY];
} drape_solve_report;

/*
 * Solves one edit.  warm: a previous solution of the same bake and solver
 * to start from (dragging), or NULL.  report may be NULL.  Errors name the
 * edit's source position: a constraint too far from any surface, the same
 * point dragged to two places, a pin on a dragged point, a region with no
 * deformation point, a constraint outside its region.
 */
DRAPE_API drape_status
drape_solve(drape_solver *solver, const drape_edit *edit, const char *edit_name,
            const drape_solution *warm, const drape_solve_options *opt,
            drape_solution **out, drape_solve_report *report, drape_error *err);

DRAPE_API void drape_solution_free(drape_solution *solution);

/* Read-only views: rest and deformed positions, rotation quaternions
 * (x, y, z, w), level (-1 for the points the constraints add), count. */
typedef struct drape_solution_points {
	size_t count;
	const float *rest_x, *rest_y, *rest_z;
	const float *x, *y, *z;
	const float *q; /* 4 per point */
	const int32_t *level;
	unsigned components;
	double r_M;
} drape_solution_points;

DRAPE_API void drape_solution_get_points(const drape_solution *s,
                                         drape_solution_points *out);

/* Writes solutions (one PointDataGrid "solution_I" each) atomically. */
DRAPE_API drape_status
drape_solutions_write(const drape_solution *const *solutions, size_t count,
                      const char *path, drape_error *err);
/* Reads all solutions of a file; *out is a malloc'ed array of count. */
DRAPE_API drape_status drape_solutions_read(const char *path,
                                            drape_solution ***out,
                                            size_t *count, drape_error *err);

/* ---- the inverse map: where a shading point takes its signal from ------- */

/*
 * x = g^-1(y) (paper Eq. 5): the weighted blend over the deformed points
 * g~_i near y of g_i + G_i (y - g~_i), then projected onto the surface
 * through the offset grid (paper 4.5).  G_i is the point's local inverse
 * deformation fitted to its neighbours (exact for any affine motion; the
 * paper's R_i^-1 where the fit is degenerate).  The weight is
 * (1 - r^2 / (3 sigma)^2)^4 for r < 3 sigma, a compact stand-in for the
 * Gaussian exp(-r^2 / 2 sigma^2) (within 0.044 of it everywhere) that falls
 * smoothly to zero, so the map blends into the identity without a seam;
 * where no moved point lies within 3 sigma the map is exactly the identity
 * (x == y, bitwise).  Read-only once built: any number of threads may
 * query one map; queries take no locks and allocate nothing.  The bake
 * and the solution must outlive the map.
 */
typedef struct drape_map drape_map;

typedef struct drape_map_options {
	/* the weight's width, scene units; 0: the solution's own (wider
	 * than r_M where the edit stretched the cloth, see drape solve's
	 * report), else the bake's r_M */
	double sigma;
	/* 1: tabulate the map at the offset grid's voxels where an edit
	 * reaches (taking about 0.5 us per voxel there, on `threads`
	 * threads, 0 for all cores), and answer a query inside the table by
	 * trilinear interpolation of the blend before its projection onto
	 * the surface: several times faster, exact for a rigid motion, and
	 * within a small fraction of a voxel of the exact map elsewhere.
	 * Where the table has a gap (the edge of the edit or of the band)
	 * the query is exact.  For renderers; the default is 0, exact. */
	int tabulate;
	int threads;
} drape_map_options;

DRAPE_API void drape_map_options_init(drape_map_options *opt);

/* Fails when the solution comes from another bake. */
DRAPE_API drape_status drape_map_new(const drape_bake *bake,
                                     const drape_solution *solution,
                                     const drape_map_options *opt,
                                     drape_map **out, drape_error *err);
DRAPE_API void drape_map_free(drape_map *map);

DRAPE_API double drape_map_sigma(const drape_map *map);
/* Points of the solution that moved (the rest give the identity). */
DRAPE_API size_t drape_map_moved_points(const drape_map *map);

/* The map's one-byte test: 0 where it is certainly the identity at y (no
 * moved point within reach); 1 where drape_map_eval may move y.  Lets a
 * caller put its own cheaper test (is y on a surface it cares about?)
 * before a full query. */
DRAPE_API int drape_map_reaches(const drape_map *map, const float y[3]);

/*
 * One query: x = g^-1(y), and (when q is not NULL) the blended rotation
 * R^-1 as a quaternion (x, y, z, w): it turns a direction at y (a normal)
 * into the matching direction at x.  Returns 1 where the map moved y, 0
 * where it is the identity (then x = y and q = (0, 0, 0, 1)).  y and x may
 * be the same array.
 */
DRAPE_API int drape_map_eval(const drape_map *map, const float y[3], float x[3],
                             float q[4]);

/*
 * n queries, structure of arrays; q (4 per query, interleaved) may be
 * NULL.  Inputs and outputs may alias.  threads: 0 for all cores.  The
 * results are the same for any thread count.
 */
DRAPE_API void drape_map_eval_batch(const drape_map *map, size_t n,
                                    const float *yx, const float *yy,
                                    const float *yz, float *xx, float *xy,
                                    float *xz, float *q, int threads);

/*
 * How the map changes area on the surface, for the fold report of `drape
 * solve`: at each of the bake's deformation points that the map reaches
 * (blue noise, so counts are shares of area), the determinant of the map's
 * Jacobian on the surface, measured by queries a quarter voxel apart
 * along two tangents: the rest area that a unit of edited area takes its
 * signal from (4: compressed fourfold; 0.5: stretched to twice the area).
 * A determinant of 0 or less is a fold: the signal mirrored or collapsed.
 * And at each drag's target and pin, how far from its source the map
 * answers.
 */
typedef struct drape_map_area {
	size_t samples;          /* deformation points the map reaches */
	size_t folded;           /* of them, with a determinant <= 0 */
	double det_min, det_max; /* over the samples; 1 without any */
	/* max(d, 1/d) - 1 over the unfolded samples: 0 for no change */
	double change_mean, change_max;
	/* the handles: |g^-1(y_c) - x_c| over the solution's drags and pins,
	 * scene units (the map's own answer at each target) */
	size_t handles;
	double handle_max, handle_mean;
} drape_map_area;

DRAPE_API drape_status drape_map_area_report(const drape_map *map, int threads,
                                             drape_map_area *out,
                                             drape_error *err);

/* ---- the arrays beneath, for programs that sample on their own ---------- */

/*
 * A GPU renderer (or any port of the lookups) reads the offset grid and
 * the map as they are laid out here, read-only, valid while the bake or
 * the map lives; drape-preview's GPU map is one such program.
 */
#define DRAPE_BRICK_DIM 8 /* voxels along a brick's side */
#define DRAPE_BRICK_VOXELS                                                     \
	512 /* voxel (i, j, k) of a brick: i*64 + j*8 + k                      \
	     */

/*
 * A brick's offsets: voxel (x, y, z) of the brick (0..7 each), with rank r
 * (the brick's active voxels before it), lies at offset d from its centre, in
 * voxels, d[a] = model[4a] (x - 3.5) + model[4a + 1] (y - 3.5) +
 * model[4a + 2] (z - 3.5) + model[4a + 3] + unit * q[a], where q is the
 * three int8 at data + start + 3 r, or, where start has its top bit, the
 * three int16 (native byte order) at data + (start without it) + 6 r.
 */
typedef struct drape_grid_code {
	float model[12];
	float unit;
	uint32_t start;
	uint16_t rank[8]; /* active voxels of the brick before each mask word */
} drape_grid_code;

typedef struct drape_grid_view {
	double voxel_size; /* voxel (i, j, k) is centred at
	                      (i, j, k) * voxel_size */
	size_t brick_count;
	const int32_t *origin; /* 3 per brick: its voxel (0, 0, 0), in voxels
	                          (multiples of DRAPE_BRICK_DIM) */
	const uint64_t *mask;  /* 8 per brick: bit v % 64 of word v / 64 is
	                          set where voxel v is in the narrow band */
	/* Only the active voxels are stored, brick by brick: voxel v of
	 * brick b has rank code[b].rank[v / 64] + (the set bits of
	 * mask[8 b + v / 64] below bit v % 64), and code[b] gives its
	 * offset to its closest point. */
	const drape_grid_code *code; /* 1 per brick */
	const uint8_t *data;
	size_t data_bytes;
} drape_grid_view;

DRAPE_API void drape_bake_grid(const drape_bake *bake, drape_grid_view *out);

/* The closest surface point of voxel v of brick b (world): 1, or 0 where
 * the voxel is not in the band. */
DRAPE_API int drape_grid_voxel_closest(const drape_grid_view *g, size_t b,
                                       unsigned v, double out[3]);

/*
 * The map's points sorted into cells of its weight's support: cell (i, j,
 * k) covers origin + [i, i + 1) / inv_cell on each axis and has index
 * (i * dim[1] + j) * dim[2] + k; a query scans its cell's 3 x 3 x 3
 * neighbourhood (drape_map_eval).  Each point's attributes are separate
 * arrays of count floats.
 */
typedef struct drape_map_view {
	double sigma; /* the weight's width */
	float inv_r2; /* 1 / (3 sigma)^2 */
	double origin[3], inv_cell;
	int32_t dim[3];
	const uint32_t *start;     /* per cell, and one more: cell c's points
	                              are [start[c], start[c + 1]) */
	const uint8_t *near_moved; /* per cell: a moved point in it or in a
	                              neighbour */
	size_t count;
	const float *g[3];  /* deformed position g~ */
	const float *t[3];  /* g - g~ */
	const float *m[9];  /* R^T - I (R^-1 - I), row-major */
	const float *q[4];  /* R^-1 as a quaternion (x, y, z, w) */
	const float *moved; /* 1, or 0 for a point that stayed */
} drape_map_view;

DRAPE_API void drape_map_get_view(const drape_map *map, drape_map_view *out);

/* ---- pictures of an edit (no GL needed) --------------------------------- */

/*
 * A picture of the deformation field like the paper's Fig. 2: the bake's
 * surfaces (its deformation points drawn as shaded discs), a thin line
 * from each undeformed point to its deformed place, and the constraint
 * handles, red at the source x_c and green at the target y_c.
 */
typedef struct drape_viz_options {
	int width, height;        /* 0: 960 x 720 */
	int has_camera;           /* 0: an automatic camera framing the edit */
	double eye[3], target[3]; /* the camera and the point it looks at */
	double up[3];             /* 0: the axis least along the view */
	double fov_degrees;       /* vertical field of view; 0: 40 */
	int max_lines; /* 0: 3000; the lines drawn are spread evenly */
} drape_viz_options;

DRAPE_API void drape_viz_options_init(drape_viz_options *opt);

/*
 * Renders into *rgb (malloc'ed, 3 bytes per pixel, rows from the top).
 * solution may be NULL (the surfaces only).  *lines counts the field
 * lines drawn (may be NULL).
 */
DRAPE_API drape_status drape_viz_render(const drape_bake *bake,
                                        const drape_solution *solution,
                                        const drape_viz_options *opt,
                                        unsigned char **rgb, int *width,
                                        int *height, size_t *lines,
                                        drape_error *err);

/* Writes an 8-bit RGB PNG atomically. */
DRAPE_API drape_status drape_png_write(const char *path,
                                       const unsigned char *rgb, int width,
                                       int height, drape_error *err);

#ifdef __cplusplus
}
#endif

#endif /* DRAPE_H */
