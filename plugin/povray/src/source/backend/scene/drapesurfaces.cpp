/*******************************************************************************
 * drapesurfaces.cpp
 *
 * Drape: the scene's objects as surfaces libdrape can bake.  libdrape
 * samples each top-level object with rays along the three axes and refines
 * closest points with a few more; here POV-Ray answers them with its own
 * intersection code, so every shape it can render (planes, quadrics,
 * isosurfaces, blobs, lathes, text, height fields, meshes, CSG with its
 * transforms, clipped_by and bounded_by) is baked as it renders, with no
 * tessellation and no second implementation of its shapes.
 *
 * Normals point out of the solid, where the object has an inside.
 *
 * Light sources (and their looks_like) and no_image objects are left out:
 * the camera never sees them, so no signal on them can be edited.
 *
 * A surface inside another object is hidden and left out too, where that
 * object is an opaque solid the camera is outside: the part of a floor
 * plane inside a ball sunk into it, the ball below the floor.  So two
 * objects that pass through each other meet at a crease, as the camera
 * sees them.  A room's box or a sky sphere round the camera, and glass,
 * hide nothing.
 *
 * ---------------------------------------------------------------------------
 * Part of povray-drape, a patched POV-Ray 3.7 (AGPL-3.0-or-later, like
 * POV-Ray itself).
 * SPDX-License-Identifier: AGPL-3.0-or-later
 *******************************************************************************/

#include <cxxabi.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <typeinfo>

// frame.h must always be the first POV file included (pulls in platform config)
#include "backend/frame.h"
#include "backend/bounding/bbox.h"
#include "backend/scene/drape.h"
#include "backend/shape/isosurf.h"
#include "backend/scene/objects.h"
#include "backend/scene/scene.h"
#include "backend/scene/threaddata.h"
#include "backend/shape/csg.h"

#include "drape_povray.h"

// this must be the last file included
#include "base/povdebug.h"

namespace pov
{

namespace
{

/// The shape's POV-Ray name, from its class: "sphere", "plane", "union".
std::string TypeName(ObjectPtr object)
{
	int status = 0;
	char *name = abi::__cxa_demangle(typeid(*object).name(), NULL, NULL, &status);
	std::string type = (status == 0 && name != NULL) ? name : typeid(*object).name();
	free(name);
	if(type.rfind("::") != std::string::npos)
		type = type.substr(type.rfind("::") + 2);
	if(type.compare(0, 3, "CSG") == 0)
		type = type.substr(3);
	for(size_t i = 0; i < type.size(); i++)
		type[i] = tolower(type[i]);
	return type;
}

bool Is_Infinite(const BBOX& box)
{
	for(int a = 0; a < 3; a++)
		if(box.Lengths[a] >= BOUND_HUGE * 0.5)
			return true;
	return false;
}

/// The bounds of an object's finite parts: its box when finite, else the
/// union of a union's finite children, the overlap of an intersection's;
/// false when it has none.
bool Finite_Bounds(ObjectPtr object, double lo[3], double hi[3])
{
	if(!Is_Infinite(object->BBox))
	{
		for(int a = 0; a < 3; a++)
		{
			lo[a] = object->BBox.Lower_Left[a];
			hi[a] = lo[a] + object->BBox.Lengths[a];
		}
		return true;
	}
	CSG *csg = dynamic_cast<CSG *>(object);
	if(csg == NULL)
		return false;
	bool overlap = (dynamic_cast<CSGIntersection *>(object) != NULL), any = false;
	for(size_t k = 0; k < csg->children.size(); k++)
	{
		double l[3], h[3];
		if(!Finite_Bounds(csg->children[k], l, h))
			continue;
		for(int a = 0; a < 3; a++)
		{
			lo[a] = !any ? l[a] : overlap ? std::max(lo[a], l[a]) : std::min(lo[a], l[a]);
			hi[a] = !any ? h[a] : overlap ? std::min(hi[a], h[a]) : std::max(hi[a], h[a]);
		}
		any = true;
	}
	return any;
}

/// POV-Ray's normals need not point out of the solid (a difference's
/// cylinder points into its hole): the bake's points want one side, the
/// outside, where the object has one (a step along the normal leaves it).
void Outward(ObjectPtr object, const VECTOR p, VECTOR n, TraceThreadData *td)
{
	double len = sqrt(n[X] * n[X] + n[Y] * n[Y] + n[Z] * n[Z]);
	if(!(len > 0.0))
		return;
	double size = 0.0;
	for(int a = 0; a < 3; a++)
		size = std::max(size, std::min((double)object->BBox.Lengths[a], 1e6));
	double step = 1e-5 * std::max(size, 1.0) / len;
	VECTOR ahead, behind;
	for(int a = 0; a < 3; a++)
	{
		ahead[a] = p[a] + step * n[a];
		behind[a] = p[a] - step * n[a];
	}
	if(object->Inside(ahead, td) && !object->Inside(behind, td))
	{
		n[X] = -n[X];
		n[Y] = -n[Y];
		n[Z] = -n[Z];
	}
}

bool Camera_Sees(ObjectPtr object)
{
	return ((object->Type & LIGHT_SOURCE_OBJECT) == 0) && !Test_Flag(object, NO_IMAGE_FLAG);
}

/// Whether the ray from origin (1 / direction: invdir) meets the box
/// before t_max; an infinite node always may.
bool Segment_Meets(const BBOX_TREE *node, const BBOX_VECT& origin, const BBOX_VECT& invdir, double t_max)
{
	if(node->Infinite)
		return true;
	double lo = 0.0, hi = t_max;
	for(int a = 0; a < 3; a++)
	{
		double t0 = (node->BBox.Lower_Left[a] - origin[a]) * invdir[a];
		double t1 = (node->BBox.Lower_Left[a] + node->BBox.Lengths[a] - origin[a]) * invdir[a];
		if(t0 > t1)
			std::swap(t0, t1);
		// NaN (a ray along the slab's face) keeps the box
		if(t0 > lo)
			lo = t0;
		if(t1 < hi)
			hi = t1;
	}
	return !(lo > hi);
}

}

DrapeSceneSurfaces::DrapeSceneSurfaces(shared_ptr<SceneData> sd, const std::vector<DrapeObjectNote>& notes) :
	sceneData(sd), hiderTree(NULL), objects(NULL), surfaces(NULL)
{
	std::vector<drape_surface_object> list;
	std::vector<size_t> owner(sd->objects.size(), (size_t)-1);
	for(size_t i = 0; i < notes.size(); i++)
	{
		const DrapeObjectNote& note = notes[i];
		std::vector<ObjectPtr> parts;
		for(size_t k = note.first; (k < note.last) && (k < sd->objects.size()); k++)
			if(Camera_Sees(sd->objects[k]))
				parts.push_back(sd->objects[k]);
		if(parts.empty())
			continue;
		for(size_t k = note.first; (k < note.last) && (k < sd->objects.size()); k++)
			owner[k] = pieces.size();
		drape_surface_object o;
		o.infinite = 0;
		for(int a = 0; a < 3; a++)
		{
			o.bounds_min[a] = HUGE_VAL;
			o.bounds_max[a] = -HUGE_VAL;
		}
		for(size_t k = 0; k < parts.size(); k++)
		{
			// POV-Ray's own test (Link_To_Frame): a box too large to
			// bound.  An infinite object's finite parts still size the
			// bake box (a floor plane in a union with the furniture).
			double lo[3], hi[3];
			if(Is_Infinite(parts[k]->BBox))
				o.infinite = 1;
			if(!Finite_Bounds(parts[k], lo, hi))
				continue;
			for(int a = 0; a < 3; a++)
			{
				o.bounds_min[a] = std::min(o.bounds_min[a], lo[a]);
				o.bounds_max[a] = std::max(o.bounds_max[a], hi[a]);
			}
		}
		std::string type = (note.keyword == "object" || note.keyword.empty()) ? TypeName(parts[0]) : note.keyword;
		std::string file = UCS2toASCIIString(note.pos.file);
		if(file.rfind('/') != std::string::npos)
			file = file.substr(file.rfind('/') + 1);
		char where[64];
		snprintf(where, sizeof(where), ":%ld", (long)note.pos.line);
		std::string name = type + " (" + file + where + ")";
		if(!note.identifier.empty())
			name = note.identifier + " (" + type + ", " + file + where + ")";
		// a union split into many parts (Link_To_Frame splits them all
		// the way down): POV-Ray's own bounding box tree of them, so a
		// short ray of the bake meets only the few it passes
		BBOX_TREE *tree = NULL;
		if(parts.size() > 4)
		{
			unsigned int finite = 0, infinite = 0, lights = 0;
			Build_Bounding_Slabs(&tree, parts, finite, infinite, lights);
		}
		trees.push_back(tree);
		pieces.push_back(parts);
		names.push_back(name);
		idents.push_back(note.identifier);
		list.push_back(o);
	}
	drape_surface_object *array = new drape_surface_object[list.size() + 1];
	for(size_t i = 0; i < list.size(); i++)
	{
		array[i] = list[i];
		array[i].name = names[i].c_str();
	}
	objects = array;
	for(size_t i = 0; i < idents.size(); i++)
		identPtrs.push_back(idents[i].c_str());

	long cores = sysconf(_SC_NPROCESSORS_ONLN);
	int threads = (cores < 1) ? 1 : (cores > 64) ? 64 : (int)cores;
	for(int t = 0; t < threads; t++)
		threadData.push_back(new SceneThreadData(sd));

	TraceThreadData *td = (TraceThreadData *)threadData[0];
	for(size_t k = 0; k < sd->objects.size(); k++)
	{
		ObjectPtr object = sd->objects[k];
		if(Camera_Sees(object) && Test_Flag(object, OPAQUE_FLAG) &&
		   !Inside_Object(sd->parsedCamera.Location, object, td))
		{
			hiders.push_back(object);
			hiderOwner.push_back(std::make_pair(object, owner[k]));
		}
	}
	std::sort(hiderOwner.begin(), hiderOwner.end());
	if(hiders.size() > 4)
	{
		unsigned int finite = 0, infinite = 0, lights = 0;
		Build_Bounding_Slabs(&hiderTree, hiders, finite, infinite, lights);
	}

	surfaces = new drape_surfaces;
	surfaces->object_count = list.size();
	surfaces->objects = array;
	surfaces->intersect = Intersect;
	surfaces->user = this;
	surfaces->threads = threads;
	surfaces->hidden = hiders.empty() ? NULL : Hidden;
}

// Whether a hit of one baked object lies inside another that hides it
// (the object's own parts do not hide each other: a union is as POV-Ray
// builds it).
bool DrapeSceneSurfaces::Hides(ObjectPtr hider, size_t object, const VECTOR p, TraceThreadData *td) const
{
	const BBOX& box = hider->BBox;
	for(int a = 0; a < 3; a++)
		if((p[a] < box.Lower_Left[a]) || (p[a] > box.Lower_Left[a] + box.Lengths[a]))
			return false;
	std::vector< std::pair<ObjectPtr, size_t> >::const_iterator it =
		std::lower_bound(hiderOwner.begin(), hiderOwner.end(), std::make_pair(hider, (size_t)0));
	if((it != hiderOwner.end()) && (it->first == hider) && (it->second == object))
		return false;
	return Inside_Object(p, hider, td);
}

/// Whether a hider under a node of the hiders' tree hides the point.
bool DrapeSceneSurfaces::HiddenUnder(const BBOX_TREE *node, size_t object, const VECTOR p, TraceThreadData *td) const
{
	if(!node->Infinite)
		for(int a = 0; a < 3; a++)
			if((p[a] < node->BBox.Lower_Left[a]) || (p[a] > node->BBox.Lower_Left[a] + node->BBox.Lengths[a]))
				return false;
	if(node->Entries == 0)
		return Hides(reinterpret_cast<ObjectPtr>(node->Node), object, p, td);
	for(short c = 0; c < node->Entries; c++)
		if(HiddenUnder(node->Node[c], object, p, td))
			return true;
	return false;
}

int DrapeSceneSurfaces::Hidden(void *user, int thread, size_t object, const double point[3])
{
	DrapeSceneSurfaces& s = *(DrapeSceneSurfaces *)user;
	if((thread < 0) || (thread >= (int)s.threadData.size()))
		return 0;
	try
	{
		TraceThreadData *td = (TraceThreadData *)s.threadData[thread];
		VECTOR p;
		Make_Vector(p, point[X], point[Y], point[Z]);
		if(s.hiderTree != NULL)
			return s.HiddenUnder(s.hiderTree, object, p, td) ? 1 : 0;
		for(size_t h = 0; h < s.hiders.size(); h++)
			if(s.Hides(s.hiders[h], object, p, td))
				return 1;
	}
	catch(...)
	{
	}
	return 0;
}

DrapeSceneSurfaces::~DrapeSceneSurfaces()
{
	for(size_t t = 0; t < threadData.size(); t++)
		delete (SceneThreadData *)threadData[t];
	for(size_t i = 0; i < trees.size(); i++)
		Destroy_BBox_Tree(trees[i]);
	Destroy_BBox_Tree(hiderTree);
	delete[] (drape_surface_object *)objects;
	delete surfaces;
}

/// A ray of the bake, and the hits its parts give.
struct DrapeSceneSurfaces::RayHits
{
	Ray ray;
	BBOX_VECT origin, invdir;
	ObjectBase::BBoxDirection variant;
	double t_max;
	TraceThreadData *td;
	drape_surface_hit *hits;
	int capacity, n;

	RayHits(const double o[3], const double d[3], double tm, TraceThreadData *t, drape_surface_hit *h, int cap) :
		ray(o, d), t_max(tm), td(t), hits(h), capacity(cap), n(0)
	{
		for(int a = 0; a < 3; a++)
		{
			origin[a] = o[a];
			invdir[a] = 1.0 / d[a];
		}
		variant = (ObjectBase::BBoxDirection)((int(invdir[X] < 0.0) << 2) | (int(invdir[Y] < 0.0) << 1) | int(invdir[Z] < 0.0));
	}

	/// Every hit of one part before t_max, its normal turned outward.
	void Part(ObjectPtr part)
	{
		// the part's box first, as Find_Intersection does
		DBL closest = t_max;
		if(!part->Intersect_BBox(variant, origin, invdir, closest))
			return;
		if(!part->Bound.empty() && !Ray_In_Bound(ray, part->Bound, td))
			return;
		IStack stack(td->stackPool);
		if(!part->All_Intersections(ray, stack, td))
			return;
		for(; stack->size() > 0; stack->pop())
		{
			Intersection& hit = stack->top();
			if(!(hit.Depth > 0.0) || !(hit.Depth < t_max))
				continue;
			if(n < capacity)
			{
				VECTOR normal;
				hit.Object->Normal(normal, &hit, td);
				Outward(part, hit.IPoint, normal, td);
				hits[n].t = hit.Depth;
				hits[n].normal[X] = normal[X];
				hits[n].normal[Y] = normal[Y];
				hits[n].normal[Z] = normal[Z];
			}
			n++;
		}
	}

	/// The parts under a node of a bounding box tree whose boxes the ray
	/// passes before t_max, in the tree's order.
	void Tree(const BBOX_TREE *node)
	{
		if(!Segment_Meets(node, origin, invdir, t_max))
			return;
		if(node->Entries == 0)
		{
			Part(reinterpret_cast<ObjectPtr>(node->Node));
			return;
		}
		for(short c = 0; c < node->Entries; c++)
			Tree(node->Node[c]);
	}
};

// Every hit of one top-level object's parts along the ray, as the render
// finds them (a bounded_by that misses the ray hides them, as it does for
// the camera).
int DrapeSceneSurfaces::Intersect(void *user, int thread, size_t object, const double origin[3],
                                  const double direction[3], double t_max, drape_surface_hit *hits, int capacity)
{
	DrapeSceneSurfaces& s = *(DrapeSceneSurfaces *)user;
	if((thread < 0) || (thread >= (int)s.threadData.size()) || (object >= s.pieces.size()))
		return -1;
	try
	{
		VECTOR o, d;
		Make_Vector(o, origin[X], origin[Y], origin[Z]);
		Make_Vector(d, direction[X], direction[Y], direction[Z]);
		TraceThreadData *td = (TraceThreadData *)s.threadData[thread];
		RayHits r(o, d, t_max, td, hits, capacity);
		// an isosurface need not search past the ray's end
		td->isosurfaceData->Depth_Limit = t_max;
		if(s.trees[object] != NULL)
			r.Tree(s.trees[object]);
		else
			for(size_t k = 0; k < s.pieces[object].size(); k++)
				r.Part(s.pieces[object][k]);
		td->isosurfaceData->Depth_Limit = BOUND_HUGE;
		return r.n;
	}
	catch(...)
	{
		((TraceThreadData *)s.threadData[thread])->isosurfaceData->Depth_Limit = BOUND_HUGE;
		return -1;
	}
}

}
