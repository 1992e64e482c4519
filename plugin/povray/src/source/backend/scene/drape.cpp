/*******************************************************************************
 * drape.cpp
 *
 * Drape: the drape { } blocks of a scene and the remapping of shading
 * queries.  The grammar, the solver, the binding and the inverse map live
 * in the plug-in drape-povray.so (C, linking libdrape), loaded on the
 * first block through the small versioned C ABI of drape_povray.h; a
 * scene without a block never loads it and never reaches this code from
 * the trace loops.  This file only carries POV-Ray's types across.
 *
 * ---------------------------------------------------------------------------
 * Part of povray-drape, a patched POV-Ray 3.7 (AGPL-3.0-or-later, like
 * POV-Ray itself).
 * SPDX-License-Identifier: AGPL-3.0-or-later
 *******************************************************************************/

#include <dlfcn.h>
#include <unistd.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmath>

// frame.h must always be the first POV file included (pulls in platform config)
#include "backend/frame.h"
#include "backend/scene/drape.h"
#include "backend/scene/objects.h"

#include "drape_povray.h"

// this must be the last file included
#include "base/povdebug.h"

namespace pov
{

DrapeEdits::DrapeEdits() : handle(NULL), api(NULL), scene(NULL), textureBlock(-1), reflectionBlock(-1),
                           refractionBlock(-1), causticBlock(-1), indirectBlock(-1)
{
}

DrapeEdits::~DrapeEdits()
{
	if(scene != NULL)
		api->scene_free(scene);
	// the plug-in stays loaded: libraries it pulls in (OpenMP, TBB) keep
	// threads and atexit handlers that must not outlive their code
}

// The plug-in: $DRAPE_POVRAY_PLUGIN, else beside the executable, else in
// ../lib/drape/ (where `make install` puts it).
bool DrapeEdits::Load(std::string& message)
{
	std::vector<std::string> tried;
	const char *env = getenv("DRAPE_POVRAY_PLUGIN");
	if((env != NULL) && (env[0] != '\0'))
		tried.push_back(env);
	else
	{
		char exe[PATH_MAX];
		ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
		if(n > 0)
		{
			exe[n] = '\0';
			std::string dir(exe);
			dir = dir.substr(0, dir.rfind('/'));
			tried.push_back(dir + "/drape-povray.so");
			tried.push_back(dir + "/../lib/drape/drape-povray.so");
		}
	}
	std::string why;
	for(size_t i = 0; i < tried.size(); i++)
	{
		handle = dlopen(tried[i].c_str(), RTLD_NOW | RTLD_LOCAL);
		if(handle != NULL)
		{
			drape_povray_api_fn entry = (drape_povray_api_fn)dlsym(handle, DRAPE_POVRAY_ENTRY);
			api = (entry != NULL) ? entry(DRAPE_POVRAY_ABI) : NULL;
			if(api == NULL)
			{
				message = "the Drape plug-in " + tried[i] + " does not serve this renderer's ABI";
				return false;
			}
			scene = api->scene_new();
			if(scene == NULL)
			{
				message = "out of memory";
				return false;
			}
			return true;
		}
		why += std::string("\n  ") + dlerror();
	}
	message = "cannot load the Drape plug-in drape-povray.so (set DRAPE_POVRAY_PLUGIN to its path):" + why;
	return false;
}

std::vector<DrapeSourcePos>& DrapeEdits::NewBlock(const DrapeSourcePos& at)
{
	blockPos.push_back(std::vector<DrapeSourcePos>(1, at));
	return blockPos.back();
}

// The position the reader recorded for (line, column) of a block; the
// block itself for line 0 (a failure of the block as a whole).
DrapeSourcePos DrapeEdits::Where(int block, int line, int column) const
{
	if((block < 0) || (block >= (int)blockPos.size()))
		block = (int)blockPos.size() - 1;
	const std::vector<DrapeSourcePos>& pos = blockPos[block];
	for(size_t i = 0; (line > 0) && (i < pos.size()); i++)
		if((pos[i].line == line) && (pos[i].column == column))
			return pos[i];
	DrapeSourcePos at = pos[0];
	if(line > 0)
	{
		at.line = line;
		at.column = column;
	}
	return at;
}

bool DrapeEdits::ReadBlock(const drape_reader& reader, const std::string& dir, std::string& message,
                           DrapeSourcePos& where)
{
	drape_povray_failure failure;
	const DrapeSourcePos& at = blockPos.back()[0];
	drape_source_pos start = { (int)at.line, (int)at.column };
	if(api->read_block(scene, &reader, start, dir.c_str(), &failure) < 0)
	{
		message = failure.message;
		where = Where((int)blockPos.size() - 1, failure.line, failure.column);
		return false;
	}
	sceneBaked.push_back(api->block_uses_scene_bake(scene, (int)blockPos.size() - 1) != 0);
	return true;
}

bool DrapeEdits::WantsSceneBake() const
{
	return api->wants_scene_bake(scene) != 0;
}

bool DrapeEdits::BakeScene(const DrapeSceneSurfaces& surfaces, const char *options, const char *output,
                           const std::string& cachePrefix, std::string& log, std::string& message)
{
	drape_povray_failure failure;
	char said[4096];
	said[0] = '\0';
	int rc = api->bake_scene(scene, surfaces.Surfaces(), surfaces.Identifiers(), options, output,
	                         cachePrefix.c_str(), said, sizeof(said), &failure);
	log = said;
	if(rc < 0)
	{
		message = failure.message;
		return false;
	}
	return true;
}

bool DrapeEdits::Follow(const std::vector<ObjectBase *>& objects, const std::vector<DrapeObjectNote>& notes,
                        const DrapeMotions& motions, std::string& message, DrapeSourcePos& where)
{
	for(size_t b = 0; b < blockPos.size(); b++)
	{
		drape_source_pos at;
		const char *name = api->block_follow(scene, (int)b, &at);
		if(name == NULL)
			continue;
		where = Where((int)b, at.line, at.column);
		if(!sceneBaked[b])
		{
			message = "'follow' carries a block by its object's motion since the reference frame its scene is "
			          "baked at: a block with a bake file of its own cannot follow";
			return false;
		}
		const DrapeMotion *motion = NULL;
		bool found = false;
		for(size_t j = 0; j < notes.size(); j++)
		{
			if(notes[j].identifier != name)
				continue;
			found = true;
			for(size_t o = notes[j].first; (o < notes[j].last) && (o < objects.size()) && (motion == NULL); o++)
				motion = DrapeObjectMotion(motions, objects[o]);
		}
		if(!found)
		{
			message = std::string("'") + name + "' names no object of the scene (a top-level object { " + name +
			          " ... } after its #declare)";
			return false;
		}
		if(motion == NULL)
			continue; // it stands as at the reference frame
		// POV-Ray's matrices act on row vectors: x'_i = sum_j x_j M[j][i] + M[3][i]
		double m[12];
		for(int i = 0; i < 3; i++)
		{
			for(int j = 0; j < 3; j++)
				m[4 * i + j] = motion->toFrame.matrix[j][i];
			m[4 * i + 3] = motion->toFrame.matrix[3][i];
		}
		api->carry_block(scene, (int)b, m);
	}
	return true;
}

bool DrapeEdits::Solve(int light_count, bool photons, bool radiosity, const std::string& cachePrefix,
                       std::string& log, std::string& message, DrapeSourcePos& where)
{
	drape_povray_failure failure;
	char said[8192];
	said[0] = '\0';
	int solved = api->solve(scene, 0, cachePrefix.c_str(), said, sizeof(said), &failure);
	log = said;
	if((solved < 0) ||
	   (api->bind(scene, light_count, photons ? 1 : 0, radiosity ? 1 : 0, &failure) < 0))
	{
		message = failure.message;
		where = Where(failure.block, failure.line, failure.column);
		return false;
	}
	shadowBlock.resize(light_count);
	for(int l = 0; l < light_count; l++)
		shadowBlock[l] = api->block_of(scene, DRAPE_SHADOW, l);
	textureBlock = api->block_of(scene, DRAPE_TEXTURE, 0);
	reflectionBlock = api->block_of(scene, DRAPE_REFLECTION, 0);
	refractionBlock = api->block_of(scene, DRAPE_REFRACTION, 0);
	causticBlock = api->block_of(scene, DRAPE_CAUSTIC, 0);
	indirectBlock = api->block_of(scene, DRAPE_INDIRECT, 0);
	return true;
}

size_t DrapeEdits::WarningCount() const
{
	return api->warnings(scene, NULL) + objectWarnings.size();
}

std::string DrapeEdits::Warning(size_t i, DrapeSourcePos& where) const
{
	const drape_povray_failure *list = NULL;
	size_t n = api->warnings(scene, &list);
	if(i >= n)
	{
		where = objectWarnings[i - n].second;
		return objectWarnings[i - n].first;
	}
	where = Where(list[i].block, list[i].line, list[i].column);
	return list[i].message;
}

// One component's (or light's) parts: each name to the pieces of every
// top-level `object { Name ... }`.  flag: the object flag that keeps an
// object out of the component when set (no_shadow, no_reflection), or
// when not set (warnWithout: a photon target); 0: none.  what: its words
// for the warning.
bool DrapeEdits::BindParts(unsigned component, int light, const std::vector<ObjectBase *>& objects,
                           const std::vector<DrapeObjectNote>& notes, unsigned int flag, bool warnWithout, const char *what,
                           DrapeObjectParts& out, std::string& message, DrapeSourcePos& where)
{
	out = DrapeObjectParts();
	size_t count = api->part_count(scene, component, light);
	for(size_t i = 0; i < count; i++)
	{
		const char *const *names = NULL;
		const drape_source_pos *pos = NULL;
		size_t n = 0;
		int block = api->part(scene, component, light, i, &names, &pos, &n);
		out.parts.push_back(DrapeObjectParts::Part(block));
		for(size_t k = 0; k < n; k++)
		{
			size_t found = 0, flagged = 0;
			for(size_t j = 0; j < notes.size(); j++)
			{
				if(notes[j].identifier != names[k])
					continue;
				for(size_t o = notes[j].first; (o < notes[j].last) && (o < objects.size()); o++, found++)
				{
					out.parts.back().objects.Add(objects[o]);
					out.rest.Add(objects[o]);
					if((flag != 0) && ((Test_Flag(objects[o], flag) != 0) != warnWithout))
						flagged++;
				}
			}
			if(found == 0)
			{
				message = std::string("'") + names[k] + "' names no object of the scene (a top-level object { " +
				          names[k] + " ... } after its #declare)";
				where = Where(block, pos[k].line, pos[k].column);
				return false;
			}
			if(flagged == found)
			{
				// a name for every light is bound once per light: said once
				char said[256];
				snprintf(said, sizeof(said), "object %s is %s: the edit moves nothing of it", names[k], what);
				DrapeSourcePos at = Where(block, pos[k].line, pos[k].column);
				bool known = false;
				for(size_t w = 0; w < objectWarnings.size(); w++)
					known = known || ((objectWarnings[w].first == said) && (objectWarnings[w].second.line == at.line) &&
					                  (objectWarnings[w].second.column == at.column));
				if(!known)
					objectWarnings.push_back(std::make_pair(std::string(said), at));
			}
		}
		out.parts.back().objects.Seal();
	}
	out.rest.Seal();
	return true;
}

bool DrapeEdits::BindObjects(const std::vector<ObjectBase *>& objects, const std::vector<DrapeObjectNote>& notes,
                             std::string& message, DrapeSourcePos& where)
{
	objectWarnings.clear();
	shadowParts.assign(shadowBlock.size(), DrapeObjectParts());
	for(size_t l = 0; l < shadowBlock.size(); l++)
		if(!BindParts(DRAPE_SHADOW, (int)l, objects, notes, NO_SHADOW_FLAG, false, "no_shadow", shadowParts[l],
		              message, where))
			return false;
	if(!BindParts(DRAPE_REFLECTION, 0, objects, notes, NO_REFLECTION_FLAG, false, "no_reflection", reflectionParts,
	              message, where) ||
	   !BindParts(DRAPE_REFRACTION, 0, objects, notes, 0, false, "", refractionParts, message, where) ||
	   !BindParts(DRAPE_CAUSTIC, 0, objects, notes, PH_TARGET_FLAG, true, "no photon target (photons { target })",
	              causticParts, message, where))
		return false;
	// a photon carries its part in one byte
	if(causticParts.parts.size() > 255)
	{
		message = "at most 255 drape blocks move caustics for named objects";
		where = Where(causticParts.parts[255].block, 0, 0);
		return false;
	}
	return true;
}

namespace
{

// A moving object's point, direction or normal carried between this
// frame's world and the reference frame's, where the bake and the solve
// are: toRef when into it.
void Carry(const DrapeMotion& m, bool toRef, double v[3], int kind)
{
	VECTOR in = { v[X], v[Y], v[Z] }, out;
	if(kind == 0)
		toRef ? MInvTransPoint(out, in, &m.toFrame) : MTransPoint(out, in, &m.toFrame);
	else if(kind == 1)
		toRef ? MInvTransDirection(out, in, &m.toFrame) : MTransDirection(out, in, &m.toFrame);
	else
	{
		toRef ? MInvTransNormal(out, in, &m.toFrame) : MTransNormal(out, in, &m.toFrame);
		double len = sqrt(out[X] * out[X] + out[Y] * out[Y] + out[Z] * out[Z]);
		if(len > 0.0)
			for(int a = 0; a < 3; a++)
				out[a] /= len;
	}
	v[X] = out[X];
	v[Y] = out[Y];
	v[Z] = out[Z];
}

enum { kPoint = 0, kDirection = 1, kNormal = 2 };

}

// On a moving object, y (and its normal) go back to the reference frame,
// are mapped there, and x comes forward again: the edit rides on it.  (On
// a deforming mesh y goes back by its triangle's motion and x comes
// forward by the motion of the triangle nearest x.)
bool DrapeEdits::MapPoint(int block, const Vector3d& p, const Vector3d *n, Vector3d& x, const DrapeMotion *m) const
{
	m = Carried(block, m);
	if((m != NULL) && !m->edited)
		return false;
	double y[3] = { p[X], p[Y], p[Z] }, out[3];
	double normal[3] = { 0.0, 0.0, 0.0 };
	if(n != NULL)
	{
		normal[X] = (*n)[X];
		normal[Y] = (*n)[Y];
		normal[Z] = (*n)[Z];
	}
	if(m != NULL)
	{
		Carry(*m, true, y, kPoint);
		Carry(*m, true, normal, kNormal);
	}
	if(!api->map_point(scene, block, y, (n != NULL) ? normal : NULL, out))
		return false;
	if(m != NULL)
		Carry(*motions.Forward(m, out), false, out, kPoint);
	x = Vector3d(out[X], out[Y], out[Z]);
	return true;
}

bool DrapeEdits::GatherPoint(int block, bool lift, const Vector3d& p, Vector3d& x, Vector3d& n1, Vector3d& n2,
                             const DrapeMotion *m) const
{
	m = Carried(block, m);
	if((m != NULL) && !m->edited)
		return false;
	double y[3] = { p[X], p[Y], p[Z] }, out[3];
	double a[3] = { n1[X], n1[Y], n1[Z] }, b[3] = { n2[X], n2[Y], n2[Z] };
	if(m != NULL)
	{
		Carry(*m, true, y, kPoint);
		Carry(*m, true, a, kNormal);
		Carry(*m, true, b, kNormal);
	}
	if(!api->gather_point(scene, block, lift ? 1 : 0, y, out, a, b))
		return false;
	if(m != NULL)
	{
		const DrapeMotion *f = motions.Forward(m, out);
		Carry(*f, false, out, kPoint);
		Carry(*f, false, a, kNormal);
		Carry(*f, false, b, kNormal);
	}
	x = Vector3d(out[X], out[Y], out[Z]);
	n1 = Vector3d(a[X], a[Y], a[Z]);
	n2 = Vector3d(b[X], b[Y], b[Z]);
	return true;
}

// A moving mirror's ray is turned in the reference frame, the eye carried
// there too, so it sees at y what it saw at x as the mirror stood then.
bool DrapeEdits::TurnRay(int block, double ior, const Vector3d& from, const Vector3d& incoming, const Vector3d& normal,
                         Vector3d& origin, Vector3d& direction, const DrapeMotion *m) const
{
	m = Carried(block, m);
	if((m != NULL) && !m->edited)
		return false;
	double eye[3] = { from[X], from[Y], from[Z] }, in[3] = { incoming[X], incoming[Y], incoming[Z] };
	double n[3] = { normal[X], normal[Y], normal[Z] };
	double o[3] = { origin[X], origin[Y], origin[Z] }, d[3] = { direction[X], direction[Y], direction[Z] };
	if(m != NULL)
	{
		Carry(*m, true, eye, kPoint);
		Carry(*m, true, in, kDirection);
		Carry(*m, true, n, kNormal);
		Carry(*m, true, o, kPoint);
		Carry(*m, true, d, kDirection);
	}
	if(!api->turn_ray(scene, block, ior, eye, in, n, o, d))
		return false;
	if(m != NULL)
	{
		const DrapeMotion *f = motions.Forward(m, o);
		Carry(*f, false, o, kPoint);
		Carry(*f, false, d, kDirection);
		double len = sqrt(d[X] * d[X] + d[Y] * d[Y] + d[Z] * d[Z]);
		if(len > 0.0)
			for(int a = 0; a < 3; a++)
				d[a] /= len;
	}
	origin = Vector3d(o[X], o[Y], o[Z]);
	direction = Vector3d(d[X], d[Y], d[Z]);
	return true;
}

}
