/*******************************************************************************
 * drape.h
 *
 * Drape: on-surface signal deformation.  The drape { } blocks of a scene,
 * read, solved and bound once per frame by the plug-in drape-povray.so,
 * and the remapping of shading queries (x = g^-1(y)) that the trace code
 * asks for.  What needs no POV-Ray type (the block's grammar, the binding
 * of components and lights, the lifts and turned rays) lives in the
 * plug-in; this class carries POV-Ray's vectors and positions across.
 *
 * ---------------------------------------------------------------------------
 * Part of povray-drape, a patched POV-Ray 3.7 (AGPL-3.0-or-later, like
 * POV-Ray itself).
 * SPDX-License-Identifier: AGPL-3.0-or-later
 *******************************************************************************/

#ifndef POVRAY_BACKEND_DRAPE_H
#define POVRAY_BACKEND_DRAPE_H

#include <algorithm>
#include <string>
#include <vector>

#include "backend/math/vector.h"
#include "backend/math/matrices.h"

struct drape_povray_api;
struct drape_povray_scene;
struct drape_reader;
struct drape_surfaces;
struct drape_surface_hit;

namespace pov
{

class SceneData;
class ObjectBase;

/// Where in the scene an element of a drape { } block was written.
struct DrapeSourcePos
{
	UCS2String file;
	POV_LONG line, column, offset;
};

/// A top-level object of the scene, as the parser met it: the range of
/// sceneData->objects it became (a union may be split into its parts),
/// where it was written, its first word, and the identifier of an
/// `object { Name ... }`.
struct DrapeObjectNote
{
	size_t first, last;
	DrapeSourcePos pos;
	std::string keyword, identifier;
};

/// How a part of the scene stands at this frame to the reference frame the
/// scene was baked at (an animation's first frame): carried by the
/// transforms the scene applied to it (rigid motion most often), or changed
/// otherwise, or new since then; then no edit applies to it at this frame.
struct DrapeMotion
{
	TRANSFORM toFrame; ///< the reference frame's world -> this frame's
	bool edited;       ///< false: changed or new, its signal stays
	/// A deforming mesh (its vertices moved, its triangles the same): each
	/// triangle's own motion, DrapeMotions::triangles[first + i] for the
	/// triangle at triangles + i; count 0 for every other primitive.
	const void *triangles;
	size_t first, count;
	/// a triangle's: its mesh, DrapeMotions::meshes[mesh - 1] (0: none)
	size_t mesh;
	DrapeMotion() : edited(false), triangles(NULL), first(0), count(0), mesh(0) {}
};

/// A deforming mesh's triangles as they were at the reference frame, to
/// find the one nearest a point there: a point a map sends elsewhere on
/// the mesh comes forward on its own triangle, not on the hit's.
struct DrapeDeformedMesh
{
	size_t first;                  ///< its triangles' first motion
	std::vector<double> corners;   ///< 9 a triangle, the reference's world
	double cell, lo[3];            ///< a grid of triangles by centroid
	int dims[3];
	std::vector<size_t> cellStart; ///< triangles of cell c: order[cellStart[c] ..]
	std::vector<size_t> order;
	/// The triangle (index in the mesh) nearest p, or -1 when none.
	long Nearest(const double p[3]) const;
};

/// This frame's moving and changed parts: each primitive (what an
/// intersection names) with its motion, sorted by primitive.
struct DrapeMotions
{
	std::vector<DrapeMotion> motions;
	std::vector< std::pair<const ObjectBase *, size_t> > primitives;
	/// what the user should know: an object changed or new
	std::vector<std::string> warnings;
	/// the triangles' motions of the deforming meshes, and the meshes
	std::vector<DrapeMotion> triangles;
	std::vector<DrapeDeformedMesh> meshes;
	/// The motion of one primitive, or NULL where it stands as it did.
	const DrapeMotion *Of(const ObjectBase *object) const
	{
		std::vector< std::pair<const ObjectBase *, size_t> >::const_iterator i =
			std::lower_bound(primitives.begin(), primitives.end(), std::make_pair(object, (size_t)0));
		return ((i == primitives.end()) || (i->first != object)) ? NULL : &motions[i->second];
	}
	/// The motion at a hit: hit is what the intersection holds besides the
	/// object (a mesh's triangle), for a deforming mesh's triangles.
	const DrapeMotion *Of(const ObjectBase *object, const void *hit) const;
	/// The motion that carries x (in the reference frame) forward, for a
	/// hit shaded with m: m itself, but on a deforming mesh the motion of
	/// the triangle nearest x.
	const DrapeMotion *Forward(const DrapeMotion *m, const double x[3]) const;
};

/// The motion a Trace shades one hit with, restored when its shading ends
/// (a reflected ray shades another object in between).
class DrapeMotionScope
{
	public:
		DrapeMotionScope(const DrapeMotion *& slot_, const DrapeMotion *motion) : slot(slot_), saved(slot_)
		{
			slot = motion;
		}
		~DrapeMotionScope() { slot = saved; }
	private:
		const DrapeMotion *& slot;
		const DrapeMotion *saved;
};

/// Finds how each top-level object of this frame (sd, notes) stands to the
/// reference frame's (ref, refNotes): objects are matched by where they
/// were written (and their order there), their primitives in order; each
/// primitive's motion is its transforms now after the inverse of its
/// transforms then, checked by rays against both shapes.  clock: the
/// reference frame's, for the warnings.
void DrapeFindMotions(shared_ptr<SceneData> sd, const std::vector<DrapeObjectNote>& notes,
                      shared_ptr<SceneData> ref, const std::vector<DrapeObjectNote>& refNotes, double clock,
                      DrapeMotions& out);

/// The motion of a top-level object's part (its first primitive that moved
/// rigidly), or NULL where none moved.
const DrapeMotion *DrapeObjectMotion(const DrapeMotions& motions, ObjectBase *object);

/// The notes, and where the parser is inside the top-level object now.
struct DrapeObjectNotes
{
	std::vector<DrapeObjectNote> list;
	bool open;        ///< inside a top-level object
	int innerObjects; ///< `object {` words met inside it
	DrapeObjectNotes() : open(false), innerObjects(0) {}
};

/// The scene's objects as libdrape's drape_surfaces: each top-level
/// object one, intersected by POV-Ray itself (every shape, CSG included),
/// from as many threads as the machine has, each with its own thread data.
class DrapeSceneSurfaces
{
	public:
		DrapeSceneSurfaces(shared_ptr<SceneData> sd, const std::vector<DrapeObjectNote>& notes);
		~DrapeSceneSurfaces();
		const drape_surfaces *Surfaces() const { return surfaces; }
		const char *const *Identifiers() const { return identPtrs.empty() ? NULL : &identPtrs[0]; }
		size_t Count() const { return pieces.size(); }
	private:
		static int Intersect(void *user, int thread, size_t object, const double origin[3],
		                     const double direction[3], double t_max, drape_surface_hit *hits, int capacity);
		static int Hidden(void *user, int thread, size_t object, const double point[3]);
		struct RayHits;
		shared_ptr<SceneData> sceneData;
		/// what can hide a surface: the opaque solids the camera is
		/// outside, and the baked object each is part of (or none)
		std::vector<ObjectPtr> hiders;
		std::vector< std::pair<ObjectPtr, size_t> > hiderOwner; ///< sorted
		BBOX_TREE *hiderTree; ///< NULL: a few, tried in turn
		bool Hides(ObjectPtr hider, size_t object, const VECTOR p, TraceThreadData *td) const;
		bool HiddenUnder(const BBOX_TREE *node, size_t object, const VECTOR p, TraceThreadData *td) const;
		std::vector< std::vector<ObjectPtr> > pieces;
		/// each piece's bounding box tree (NULL: a few parts, tried in turn)
		std::vector<BBOX_TREE *> trees;
		std::vector<std::string> names, idents;
		std::vector<const char *> identPtrs;
		std::vector<void *> threadData;
		void *objects; ///< drape_surface_object[]
		drape_surfaces *surfaces;
};

/// The objects a ray of a per-object edit may find: those of the set
/// (only), or every object but them.  Sorted, so a test is a binary
/// search over the few pieces a name stands for.
class DrapeObjectFilter
{
	public:
		explicit DrapeObjectFilter(bool only_) : only(only_) {}
		void Add(const ObjectBase *object) { objects.push_back(object); }
		void Seal()
		{
			std::sort(objects.begin(), objects.end());
			objects.erase(std::unique(objects.begin(), objects.end()), objects.end());
		}
		const std::vector<const ObjectBase *>& Objects() const { return objects; }
		bool Admits(const ObjectBase *object) const
		{
			return std::binary_search(objects.begin(), objects.end(), object) == only;
		}
	private:
		std::vector<const ObjectBase *> objects;
		bool only;
};

/// A component, or a light's shadow, moved for named objects by one or
/// more blocks: each block's objects, and the rest (every object no
/// block names), which keeps its signal where it is.
struct DrapeObjectParts
{
	struct Part
	{
		int block;
		DrapeObjectFilter objects;
		Part(int b) : block(b), objects(true) {}
	};
	std::vector<Part> parts;
	DrapeObjectFilter rest;
	DrapeObjectParts() : rest(false) {}
};

class DrapeEdits
{
	public:
		DrapeEdits();
		~DrapeEdits();

		/// Loads the plug-in; false with a message when it cannot.
		bool Load(std::string& message);

		/// A new block whose 'drape' word is at at: the list where its
		/// reader records the position of each token it reads.
		std::vector<DrapeSourcePos>& NewBlock(const DrapeSourcePos& at);

		/// Reads the block NewBlock began through reader (the plug-in's
		/// grammar over POV-Ray's parser).  dir: the scene file's folder.
		/// False with a message and where.
		bool ReadBlock(const drape_reader& reader, const std::string& dir, std::string& message,
		               DrapeSourcePos& where);

		/// True when a block names no bake: it wants the scene's own.
		bool WantsSceneBake() const;

		/// Bakes the scene's surfaces: into output (drape bake
		/// SCENE.pov), or for the blocks that name no bake, through the
		/// cache cachePrefix-KEY.vdb.  options: drape bake's (NULL: the
		/// defaults).  log: what was done.  False with a message.
		bool BakeScene(const DrapeSceneSurfaces& surfaces, const char *options, const char *output,
		               const std::string& cachePrefix, std::string& log, std::string& message);

		/// Before Solve: each block that follows an object (`follow Car`)
		/// is carried by that object's motion at this frame (motions: this
		/// frame's, none at the reference frame itself), among the scene's
		/// top-level objects (notes; objects: the scene's list).  False
		/// with a message and where, at a name no object of the scene has.
		bool Follow(const std::vector<ObjectBase *>& objects, const std::vector<DrapeObjectNote>& notes,
		            const DrapeMotions& motions, std::string& message, DrapeSourcePos& where);

		/// Solves every block, then binds each component (and each of
		/// light_count lights' shadow) to the one block that moves it.
		/// photons, radiosity: whether the scene computes them.
		/// cachePrefix: where solutions are kept and read again (as for
		/// BakeScene); log: a line per block on whether it was solved.
		bool Solve(int light_count, bool photons, bool radiosity, const std::string& cachePrefix, std::string& log,
		           std::string& message, DrapeSourcePos& where);

		/// After Solve: the objects each per-object edit names, looked up
		/// among the scene's top-level objects (notes; objects: the
		/// scene's list they index).  False with a message and where, at
		/// a name that no `object { Name ... }` of the scene has.
		bool BindObjects(const std::vector<ObjectBase *>& objects, const std::vector<DrapeObjectNote>& notes,
		                 std::string& message, DrapeSourcePos& where);

		/// The blocks that move light light_index's shadow (0-based) for
		/// named objects; NULL when none does.
		const DrapeObjectParts *ShadowParts(int light_index) const
		{
			if((light_index < 0) || (light_index >= (int)shadowParts.size()) || shadowParts[light_index].parts.empty())
				return NULL;
			return &shadowParts[light_index];
		}
		/// The same for reflections (ior 0) and refractions.
		const DrapeObjectParts *RayParts(double ior) const
		{
			const DrapeObjectParts& p = (ior == 0.0) ? reflectionParts : refractionParts;
			return p.parts.empty() ? NULL : &p;
		}
		/// The same for caustics.
		const DrapeObjectParts *CausticParts() const
		{
			return causticParts.parts.empty() ? NULL : &causticParts;
		}
		bool PartCausticPoint(int block, const Vector3d& p, Vector3d& x, Vector3d& n1, Vector3d& n2,
		                      const DrapeMotion *m) const
		{
			return GatherPoint(block, false, p, x, n1, n2, m);
		}
		/// ShadowPoint and TurnRay for one block's part.
		bool PartShadowPoint(int block, const Vector3d& p, const Vector3d& n, Vector3d& x, const DrapeMotion *m) const
		{
			return MapPoint(block, p, &n, x, m);
		}
		bool PartTurnRay(int block, double ior, const Vector3d& from, const Vector3d& incoming,
		                 const Vector3d& normal, Vector3d& origin, Vector3d& direction, const DrapeMotion *m) const
		{
			return TurnRay(block, ior, from, incoming, normal, origin, direction, m);
		}

		/// The moving and changed parts of this frame (parsedrape.cpp).
		void SetMotions(const DrapeMotions& m) { motions = m; }
		/// The motion of the object an intersection names (a primitive),
		/// or NULL where it stands as it did in the bake's frame.
		const DrapeMotion *MotionOf(const ObjectBase *object, const void *hit) const
		{
			return motions.primitives.empty() ? NULL : motions.Of(object, hit);
		}
		/// Where block i's 'drape' word is.
		DrapeSourcePos BlockAt(int block) const { return Where(block, 0, 0); }

		/// What Solve found that changes nothing: count, and each one.
		size_t WarningCount() const;
		std::string Warning(size_t i, DrapeSourcePos& where) const;

		/// True when the shadow of light light_index (0-based, in scene
		/// order) is moved at p: then x is where its shadow ray leaves,
		/// lifted off the surface along the remapped normal n.  m: the
		/// motion of the object p is on (every hook takes it), NULL when
		/// it stands as in the bake's frame.
		bool ShadowPoint(int light_index, const Vector3d& p, const Vector3d& n, Vector3d& x,
		                 const DrapeMotion *m) const
		{
			if(light_index < 0 || light_index >= (int)shadowBlock.size() || shadowBlock[light_index] < 0)
				return false;
			return MapPoint(shadowBlock[light_index], p, &n, x, m);
		}

		/// True when the solid texture at p is taken from x instead.
		bool TexturePoint(const Vector3d& p, Vector3d& x, const DrapeMotion *m) const
		{
			if(textureBlock < 0)
				return false;
			return MapPoint(textureBlock, p, NULL, x, m);
		}

		/// True when the reflection (ior 0) or refraction (relative ior;
		/// 1 for a plain transmission) leaving origin is moved: origin
		/// and direction become the ray that x = g^-1(origin) sends
		/// instead, for the eye at from (looking along incoming), so
		/// what the eye saw reflected at x is seen at origin.
		bool TurnRay(double ior, const Vector3d& from, const Vector3d& incoming, const Vector3d& normal,
		             Vector3d& origin, Vector3d& direction, const DrapeMotion *m) const
		{
			int block = (ior == 0.0) ? reflectionBlock : refractionBlock;
			if(block < 0)
				return false;
			return TurnRay(block, ior, from, incoming, normal, origin, direction, m);
		}
		/// True when the photons (caustic) or the radiosity (indirect)
		/// gathered at p are gathered at x instead: then the two normals
		/// are turned by the map's rotation into x's frame.  Indirect
		/// light is gathered a voxel off x's surface, as shadow rays
		/// leave; photons lie on the surface and are gathered at x.
		bool CausticPoint(const Vector3d& p, Vector3d& x, Vector3d& n1, Vector3d& n2, const DrapeMotion *m) const
		{
			if(causticBlock < 0)
				return false;
			return GatherPoint(causticBlock, false, p, x, n1, n2, m);
		}
		bool IndirectPoint(const Vector3d& p, Vector3d& x, Vector3d& n1, Vector3d& n2, const DrapeMotion *m) const
		{
			if(indirectBlock < 0)
				return false;
			return GatherPoint(indirectBlock, true, p, x, n1, n2, m);
		}

	private:
		/// A block with a bake file of its own is not carried: that bake
		/// stands for the scene as it was baked, not the reference frame.
		const DrapeMotion *Carried(int block, const DrapeMotion *m) const
		{
			return ((m != NULL) && sceneBaked[block]) ? m : NULL;
		}
		bool MapPoint(int block, const Vector3d& p, const Vector3d *n, Vector3d& x, const DrapeMotion *m) const;
		bool TurnRay(int block, double ior, const Vector3d& from, const Vector3d& incoming, const Vector3d& normal,
		             Vector3d& origin, Vector3d& direction, const DrapeMotion *m) const;
		bool GatherPoint(int block, bool lift, const Vector3d& p, Vector3d& x, Vector3d& n1, Vector3d& n2,
		                 const DrapeMotion *m) const;
		DrapeSourcePos Where(int block, int line, int column) const;
		bool BindParts(unsigned component, int light, const std::vector<ObjectBase *>& objects,
		               const std::vector<DrapeObjectNote>& notes, unsigned int flag, bool warnWithout, const char *what,
		               DrapeObjectParts& out, std::string& message, DrapeSourcePos& where);

		void *handle;
		const drape_povray_api *api;
		drape_povray_scene *scene;
		/// per block: the 'drape' word first, then each token read
		std::vector< std::vector<DrapeSourcePos> > blockPos;
		std::vector<int> shadowBlock; // per light: the block, or -1
		std::vector<DrapeObjectParts> shadowParts; // per light
		DrapeObjectParts reflectionParts, refractionParts, causticParts;
		/// BindObjects' warnings, after the plug-in's
		std::vector< std::pair<std::string, DrapeSourcePos> > objectWarnings;
		int textureBlock, reflectionBlock, refractionBlock, causticBlock, indirectBlock;
		DrapeMotions motions;
		std::vector<bool> sceneBaked; ///< per block: it maps with the scene's own bake
};

}

#endif
