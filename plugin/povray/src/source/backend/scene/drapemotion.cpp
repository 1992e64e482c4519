/*******************************************************************************
 * drapemotion.cpp
 *
 * Drape: edits that ride on moving objects.  An animation's scene is baked
 * and solved once, at its reference frame (the first); at any other frame
 * each part of an object that moved is matched with the same part then,
 * and its motion is what POV-Ray itself composed from the transforms the
 * scene applied to it (translate, rotate, scale, matrix, transform, those
 * of every CSG and object { } around it): its transforms now after the
 * inverse of its transforms then.  A shading point on it is carried back
 * by that motion, mapped in the bake's frame, and carried forward, so the
 * edited signal stays where the edit put it on the object.
 *
 * The motion is checked, not trusted: rays against the part as it stood,
 * carried by the motion, must meet the part as it stands now.  A part
 * whose shape changed otherwise (a sphere whose centre follows clock, a
 * deforming mesh), or an object the reference frame did not have, keeps
 * its own signal at this frame, with a warning.
 *
 * ---------------------------------------------------------------------------
 * Part of povray-drape, a patched POV-Ray 3.7 (AGPL-3.0-or-later, like
 * POV-Ray itself).
 * SPDX-License-Identifier: AGPL-3.0-or-later
 *******************************************************************************/

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <typeinfo>

// frame.h must always be the first POV file included (pulls in platform config)
#include "backend/frame.h"
#include "backend/scene/drape.h"
#include "backend/scene/objects.h"
#include "backend/scene/scene.h"
#include "backend/scene/threaddata.h"

// this must be the last file included
#include "base/povdebug.h"

namespace pov
{

namespace
{

const int kProbeRays = 32;

/// The primitives under an object, in the order its CSG holds them:
/// what an intersection names.
void Primitives(ObjectPtr object, std::vector<ObjectPtr>& out)
{
	CompoundObject *compound = dynamic_cast<CompoundObject *>(object);
	if((compound == NULL) || compound->children.empty())
	{
		out.push_back(object);
		return;
	}
	for(size_t k = 0; k < compound->children.size(); k++)
		Primitives(compound->children[k], out);
}

void NotePrimitives(const SceneData& sd, const DrapeObjectNote& note, std::vector<ObjectPtr>& out)
{
	for(size_t k = note.first; (k < note.last) && (k < sd.objects.size()); k++)
		Primitives(sd.objects[k], out);
}

/// What POV-Ray composed from the transforms applied to an object.
TRANSFORM Placement(ConstObjectPtr object)
{
	TRANSFORM t;
	if(object->UV_Trans != NULL)
		t = *object->UV_Trans;
	else
	{
		MIdentity(t.matrix);
		MIdentity(t.inverse);
	}
	return t;
}

bool Same(const TRANSFORM& a, const TRANSFORM& b)
{
	for(int i = 0; i < 4; i++)
		for(int j = 0; j < 4; j++)
			if(a.matrix[i][j] != b.matrix[i][j])
				return false;
	return true;
}

bool Finite(const BBOX& box)
{
	for(int a = 0; a < 3; a++)
		if(!(box.Lengths[a] < BOUND_HUGE * 0.5))
			return false;
	return true;
}

/// A counter-based hash in [0, 1): the same probes on every run.
double Unit(unsigned i, unsigned k)
{
	unsigned long long h = ((unsigned long long)i << 32) ^ (k * 0x9e3779b97f4a7c15ULL);
	h ^= h >> 33;
	h *= 0xff51afd7ed558ccdULL;
	h ^= h >> 33;
	h *= 0xc4ceb9fe1a85ec53ULL;
	h ^= h >> 33;
	return (double)(h >> 11) / 9007199254740992.0;
}

bool ByDepth(const std::pair<DBL, Vector3d>& a, const std::pair<DBL, Vector3d>& b)
{
	return a.first < b.first;
}

/// The points where a ray meets a primitive, nearest first.
void Hits(ObjectPtr object, const VECTOR origin, const VECTOR direction, TraceThreadData *td,
          std::vector<Vector3d>& out)
{
	out.clear();
	Ray ray(origin, direction);
	IStack stack(td->stackPool);
	std::vector< std::pair<DBL, Vector3d> > hits;
	if(object->All_Intersections(ray, stack, td))
		for(; stack->size() > 0; stack->pop())
			if(stack->top().Depth > 0.0)
				hits.push_back(std::make_pair(stack->top().Depth, Vector3d(stack->top().IPoint)));
	std::sort(hits.begin(), hits.end(), ByDepth);
	for(size_t i = 0; i < hits.size(); i++)
		out.push_back(hits[i].second);
}

/// Whether the primitive as it stood (ref), carried by the motion, is the
/// primitive as it stands now (cur): rays through its box then, carried,
/// must meet both at the same points.  A ray grazing an edge may differ
/// by rounding: one such ray is forgiven.
bool SameShape(ObjectPtr ref, TraceThreadData *refData, ObjectPtr cur, TraceThreadData *curData,
               const TRANSFORM& motion, const double lo[3], const double hi[3])
{
	double size = 0.0;
	for(int a = 0; a < 3; a++)
		size += (hi[a] - lo[a]) * (hi[a] - lo[a]);
	size = sqrt(size) + 1e-9;
	int differ = 0;
	std::vector<Vector3d> then, now;
	for(unsigned i = 0; i < (unsigned)kProbeRays; i++)
	{
		// from a point on a sphere round the box, towards a point in it
		double z = 2.0 * Unit(i, 1) - 1.0, phi = 2.0 * M_PI * Unit(i, 2), r = sqrt(std::max(0.0, 1.0 - z * z));
		VECTOR o, d, co, cd;
		for(int a = 0; a < 3; a++)
		{
			double centre = 0.5 * (lo[a] + hi[a]);
			double u = (a == 0) ? r * cos(phi) : (a == 1) ? r * sin(phi) : z;
			o[a] = centre + size * u;
			d[a] = lo[a] + (hi[a] - lo[a]) * Unit(i, 3 + a) - o[a];
		}
		MTransPoint(co, o, &motion);
		MTransDirection(cd, d, &motion);
		// POV-Ray's shapes want unit directions
		double dl = sqrt(d[X] * d[X] + d[Y] * d[Y] + d[Z] * d[Z]), cl = sqrt(cd[X] * cd[X] + cd[Y] * cd[Y] + cd[Z] * cd[Z]);
		for(int a = 0; a < 3; a++)
		{
			d[a] /= dl;
			cd[a] /= cl;
		}
		Hits(ref, o, d, refData, then);
		Hits(cur, co, cd, curData, now);
		bool same = (then.size() == now.size());
		for(size_t k = 0; same && (k < then.size()); k++)
		{
			VECTOR p, carried;
			Assign_Vector(p, *then[k]);
			MTransPoint(carried, p, &motion);
			double gap = 0.0, scale = 0.0;
			for(int a = 0; a < 3; a++)
			{
				gap = std::max(gap, fabs(carried[a] - now[k][a]));
				scale = std::max(scale, fabs(carried[a]));
			}
			same = gap <= 1e-6 * (size + scale);
		}
		if(!same && (++differ > 1))
			return false;
	}
	return true;
}

std::string Name(const DrapeObjectNote& note)
{
	std::string file = UCS2toASCIIString(note.pos.file);
	if(file.rfind('/') != std::string::npos)
		file = file.substr(file.rfind('/') + 1);
	char where[64];
	snprintf(where, sizeof(where), ":%ld", (long)note.pos.line);
	std::string what = note.identifier.empty() ? (note.keyword.empty() ? "object" : note.keyword) : note.identifier;
	return what + " (" + file + where + ")";
}

std::string Key(const DrapeObjectNote& note)
{
	char offset[32];
	snprintf(offset, sizeof(offset), "\n%lld", (long long)note.pos.offset);
	return UCS2toASCIIString(note.pos.file) + offset;
}

}

const DrapeMotion *DrapeObjectMotion(const DrapeMotions& motions, ObjectBase *object)
{
	std::vector<ObjectPtr> parts;
	Primitives(object, parts);
	for(size_t k = 0; k < parts.size(); k++)
	{
		const DrapeMotion *m = motions.Of(parts[k]);
		if((m != NULL) && m->edited)
			return m;
	}
	return NULL;
}

void DrapeFindMotions(shared_ptr<SceneData> sd, const std::vector<DrapeObjectNote>& notes,
                      shared_ptr<SceneData> ref, const std::vector<DrapeObjectNote>& refNotes, double clock,
                      DrapeMotions& out)
{
	out = DrapeMotions();
	SceneThreadData curData(sd), refData(ref);

	// the box of the reference frame's finite objects: where probes of an
	// infinite one (a plane) go
	double sceneLo[3] = { -1.0, -1.0, -1.0 }, sceneHi[3] = { 1.0, 1.0, 1.0 };
	bool any = false;
	for(size_t k = 0; k < ref->objects.size(); k++)
	{
		const BBOX& box = ref->objects[k]->BBox;
		if(!Finite(box))
			continue;
		for(int a = 0; a < 3; a++)
		{
			double l = box.Lower_Left[a], h = l + box.Lengths[a];
			sceneLo[a] = any ? std::min(sceneLo[a], l) : l;
			sceneHi[a] = any ? std::max(sceneHi[a], h) : h;
		}
		any = true;
	}

	std::map< std::string, std::vector<size_t> > then;
	for(size_t j = 0; j < refNotes.size(); j++)
		then[Key(refNotes[j])].push_back(j);
	std::map<std::string, size_t> seen;
	char when[64];
	snprintf(when, sizeof(when), "%g", clock);

	for(size_t i = 0; i < notes.size(); i++)
	{
		std::vector<ObjectPtr> now, was;
		NotePrimitives(*sd, notes[i], now);
		std::string key = Key(notes[i]);
		size_t nth = seen[key]++;
		std::map< std::string, std::vector<size_t> >::const_iterator match = then.find(key);
		bool known = (match != then.end()) && (nth < match->second.size());
		if(known)
			NotePrimitives(*ref, refNotes[match->second[nth]], was);

		bool same = known && (was.size() == now.size());
		for(size_t k = 0; same && (k < now.size()); k++)
			same = (typeid(*was[k]) == typeid(*now[k]));
		TRANSFORM identity;
		MIdentity(identity.matrix);
		MIdentity(identity.inverse);
		std::vector<TRANSFORM> motion(now.size(), identity);
		std::vector<bool> moved(now.size(), false);
		for(size_t k = 0; same && (k < now.size()); k++)
		{
			TRANSFORM p = Placement(now[k]), q = Placement(was[k]);
			// reference -> now: the inverse of then, then now
			memcpy(motion[k].matrix, q.inverse, sizeof(MATRIX));
			memcpy(motion[k].inverse, q.matrix, sizeof(MATRIX));
			Compose_Transforms(&motion[k], &p);
			moved[k] = !Same(p, q);
			double lo[3], hi[3];
			const BBOX& box = was[k]->BBox;
			for(int a = 0; a < 3; a++)
			{
				lo[a] = Finite(box) ? (double)box.Lower_Left[a] : sceneLo[a];
				hi[a] = Finite(box) ? lo[a] + box.Lengths[a] : sceneHi[a];
			}
			try
			{
				same = SameShape(was[k], &refData, now[k], &curData, motion[k], lo, hi);
			}
			catch(...)
			{
				same = false;
			}
		}
		if(!same)
			out.warnings.push_back(Name(notes[i]) +
			                       (known ? " changed since the reference frame (clock " + std::string(when) +
			                                    ") other than by its transforms (translate, rotate, scale, matrix): "
			                                    "no edit on it at this frame"
			                              : " is not in the reference frame (clock " + std::string(when) +
			                                    ") the scene was baked at: no edit on it at this frame"));
		for(size_t k = 0; k < now.size(); k++)
		{
			if(same && !moved[k])
				continue;
			DrapeMotion m;
			m.toFrame = motion[k];
			m.edited = same;
			out.primitives.push_back(std::make_pair((const ObjectBase *)now[k], out.motions.size()));
			out.motions.push_back(m);
		}
	}
	std::sort(out.primitives.begin(), out.primitives.end());
}

}
