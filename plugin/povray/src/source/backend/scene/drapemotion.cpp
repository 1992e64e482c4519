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
#include "backend/shape/mesh.h"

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

/// Whether two meshes have the same triangles, by their vertices' indices,
/// over as many vertices: one mesh, deformed, where its vertices moved.
bool SameTriangles(const Mesh *a, const Mesh *b)
{
	const MESH_DATA *p = a->Data, *q = b->Data;
	if((p == NULL) || (q == NULL) || (p->Number_Of_Triangles != q->Number_Of_Triangles) ||
	   (p->Number_Of_Vertices != q->Number_Of_Vertices))
		return false;
	for(long t = 0; t < p->Number_Of_Triangles; t++)
		if((p->Triangles[t].P1 != q->Triangles[t].P1) || (p->Triangles[t].P2 != q->Triangles[t].P2) ||
		   (p->Triangles[t].P3 != q->Triangles[t].P3))
			return false;
	return true;
}

bool SameVertices(const Mesh *a, const Mesh *b)
{
	return memcmp(a->Data->Vertices, b->Data->Vertices, sizeof(SNGL_VECT) * a->Data->Number_Of_Vertices) == 0;
}

/// A mesh's vertex where the scene put it.
void WorldVertex(const Mesh *m, long i, VECTOR out)
{
	for(int a = 0; a < 3; a++)
		out[a] = m->Data->Vertices[i][a];
	if(m->Trans != NULL)
		MTransPoint(out, out, m->Trans);
}

/// The columns of a triangle's frame: its two edges from its first
/// vertex, and its normal scaled to their size; false where it is
/// degenerate.
bool TriangleFrame(const VECTOR v[3], double f[3][3])
{
	for(int a = 0; a < 3; a++)
	{
		f[0][a] = v[1][a] - v[0][a];
		f[1][a] = v[2][a] - v[0][a];
	}
	double n[3] = { f[0][1] * f[1][2] - f[0][2] * f[1][1], f[0][2] * f[1][0] - f[0][0] * f[1][2],
	                f[0][0] * f[1][1] - f[0][1] * f[1][0] };
	double area = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
	if(!(area > 0.0))
		return false;
	for(int a = 0; a < 3; a++)
		f[2][a] = n[a] / sqrt(area);
	return true;
}

/// The affine map that takes triangle then onto triangle now, vertex by
/// vertex, and the one's normal onto the other's: what carries a point by
/// its barycentric coordinates, and lifts off the surface alike.  False
/// where either triangle is degenerate.
bool TriangleMotion(const VECTOR then[3], const VECTOR now[3], TRANSFORM& out)
{
	double e[3][3], f[3][3];
	if(!TriangleFrame(then, e) || !TriangleFrame(now, f))
		return false;
	// A = F E^-1, columns e[c] and f[c]: A e[c] = f[c]
	double det = e[0][0] * (e[1][1] * e[2][2] - e[2][1] * e[1][2]) - e[1][0] * (e[0][1] * e[2][2] - e[2][1] * e[0][2]) +
	             e[2][0] * (e[0][1] * e[1][2] - e[1][1] * e[0][2]);
	if(!(fabs(det) > 0.0))
		return false;
	// inv[c][r]: row c of E^-1 (E's column c's dual), by cofactors
	double inv[3][3];
	for(int c = 0; c < 3; c++)
	{
		int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
		for(int r = 0; r < 3; r++)
		{
			int r1 = (r + 1) % 3, r2 = (r + 2) % 3;
			inv[c][r] = (e[c1][r1] * e[c2][r2] - e[c1][r2] * e[c2][r1]) / det;
		}
	}
	MIdentity(out.matrix);
	// POV-Ray's matrices act on row vectors: x'_j = sum_i x_i M[i][j] + M[3][j]
	for(int i = 0; i < 3; i++)
		for(int j = 0; j < 3; j++)
		{
			double a = 0.0;
			for(int c = 0; c < 3; c++)
				a += f[c][j] * inv[c][i];
			out.matrix[i][j] = a;
		}
	for(int j = 0; j < 3; j++)
	{
		double t = now[0][j];
		for(int i = 0; i < 3; i++)
			t -= then[0][i] * out.matrix[i][j];
		out.matrix[3][j] = t;
	}
	MInvers(out.inverse, out.matrix);
	return true;
}

/// The squared distance from p to triangle abc (corners c[0..8]).
double TriangleDistance2(const double p[3], const double *c)
{
	// the closest point by its region (Ericson, Real-Time Collision
	// Detection, 5.1.5), in barycentric terms
	double ab[3], ac[3], ap[3];
	for(int a = 0; a < 3; a++)
	{
		ab[a] = c[3 + a] - c[a];
		ac[a] = c[6 + a] - c[a];
		ap[a] = p[a] - c[a];
	}
	double d1 = ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2], d2 = ac[0] * ap[0] + ac[1] * ap[1] + ac[2] * ap[2];
	double aa = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2], cc = ac[0] * ac[0] + ac[1] * ac[1] + ac[2] * ac[2];
	double bc = ab[0] * ac[0] + ab[1] * ac[1] + ab[2] * ac[2];
	double det = aa * cc - bc * bc, v = 0.0, w = 0.0;
	if(det > 0.0)
	{
		v = (cc * d1 - bc * d2) / det;
		w = (aa * d2 - bc * d1) / det;
	}
	if((v < 0.0) || (w < 0.0) || (v + w > 1.0))
	{
		// outside: the nearest of the three edges
		double best = -1.0;
		for(int e = 0; e < 3; e++)
		{
			const double *s = c + 3 * e, *t = c + 3 * ((e + 1) % 3);
			double st[3] = { t[0] - s[0], t[1] - s[1], t[2] - s[2] }, sp[3] = { p[0] - s[0], p[1] - s[1], p[2] - s[2] };
			double l = st[0] * st[0] + st[1] * st[1] + st[2] * st[2];
			double u = (l > 0.0) ? (st[0] * sp[0] + st[1] * sp[1] + st[2] * sp[2]) / l : 0.0;
			u = std::min(1.0, std::max(0.0, u));
			double d = 0.0;
			for(int a = 0; a < 3; a++)
				d += (sp[a] - u * st[a]) * (sp[a] - u * st[a]);
			if((best < 0.0) || (d < best))
				best = d;
		}
		return best;
	}
	double d = 0.0;
	for(int a = 0; a < 3; a++)
	{
		double q = ap[a] - v * ab[a] - w * ac[a];
		d += q * q;
	}
	return d;
}

/// A deforming mesh's reference triangles, gridded by centroid in cells as
/// big as its biggest triangle, so the nearest one is in a cell next to
/// a point's (or it is farther than a cell from every triangle).
void IndexDeformed(const Mesh *then, size_t first, DrapeDeformedMesh& out)
{
	long n = then->Data->Number_Of_Triangles;
	out.first = first;
	out.corners.resize(9 * (size_t)n);
	double hi[3];
	out.cell = 0.0;
	for(long t = 0; t < n; t++)
	{
		const MESH_TRIANGLE& tri = then->Data->Triangles[t];
		long index[3] = { tri.P1, tri.P2, tri.P3 };
		double *c = &out.corners[9 * (size_t)t];
		for(int v = 0; v < 3; v++)
		{
			VECTOR w;
			WorldVertex(then, index[v], w);
			for(int a = 0; a < 3; a++)
				c[3 * v + a] = w[a];
		}
		for(int a = 0; a < 3; a++)
		{
			double l = std::min(c[a], std::min(c[3 + a], c[6 + a])), h = std::max(c[a], std::max(c[3 + a], c[6 + a]));
			out.cell = std::max(out.cell, h - l);
			out.lo[a] = (t == 0) ? l : std::min(out.lo[a], l);
			hi[a] = (t == 0) ? h : std::max(hi[a], h);
		}
	}
	// at most 64 cells along the mesh's longest side: a grid of 65^3 cells
	// at worst, however small its triangles
	double span = 0.0;
	for(int a = 0; (a < 3) && (n > 0); a++)
		span = std::max(span, hi[a] - out.lo[a]);
	out.cell = std::max(std::max(out.cell, span / 64.0), 1e-9);
	size_t cells = 1;
	for(int a = 0; a < 3; a++)
	{
		out.dims[a] = (int)floor(((n > 0) ? hi[a] - out.lo[a] : 0.0) / out.cell) + 1;
		cells *= (size_t)out.dims[a];
	}
	std::vector<size_t> cellOf((size_t)n);
	out.cellStart.assign(cells + 1, 0);
	for(long t = 0; t < n; t++)
	{
		const double *c = &out.corners[9 * (size_t)t];
		size_t k = 0;
		for(int a = 2; a >= 0; a--)
		{
			int i = (int)floor(((c[a] + c[3 + a] + c[6 + a]) / 3.0 - out.lo[a]) / out.cell);
			i = std::min(out.dims[a] - 1, std::max(0, i));
			k = k * (size_t)out.dims[a] + (size_t)i;
		}
		cellOf[(size_t)t] = k;
		out.cellStart[k + 1]++;
	}
	for(size_t k = 0; k < cells; k++)
		out.cellStart[k + 1] += out.cellStart[k];
	out.order.resize((size_t)n);
	std::vector<size_t> fill(out.cellStart.begin(), out.cellStart.end() - 1);
	for(long t = 0; t < n; t++)
		out.order[fill[cellOf[(size_t)t]]++] = (size_t)t;
}

/// Each triangle's motion of a mesh that deformed; how many were degenerate.
size_t DeformedTriangles(const Mesh *then, const Mesh *now, std::vector<DrapeMotion>& out)
{
	size_t degenerate = 0;
	for(long t = 0; t < now->Data->Number_Of_Triangles; t++)
	{
		const MESH_TRIANGLE& tri = now->Data->Triangles[t];
		VECTOR a[3], b[3];
		long index[3] = { tri.P1, tri.P2, tri.P3 };
		for(int v = 0; v < 3; v++)
		{
			WorldVertex(then, index[v], a[v]);
			WorldVertex(now, index[v], b[v]);
		}
		DrapeMotion m;
		MIdentity(m.toFrame.matrix);
		MIdentity(m.toFrame.inverse);
		m.edited = TriangleMotion(a, b, m.toFrame);
		if(!m.edited)
			degenerate++;
		out.push_back(m);
	}
	return degenerate;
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

const DrapeMotion *DrapeMotions::Of(const ObjectBase *object, const void *hit) const
{
	const DrapeMotion *m = Of(object);
	if((m == NULL) || (m->count == 0))
		return m;
	const MESH_TRIANGLE *t = static_cast<const MESH_TRIANGLE *>(hit), *t0 = static_cast<const MESH_TRIANGLE *>(m->triangles);
	if((t == NULL) || (t < t0) || (t >= t0 + m->count))
		return m;
	return &triangles[m->first + (size_t)(t - t0)];
}

long DrapeDeformedMesh::Nearest(const double p[3]) const
{
	int at[3];
	for(int a = 0; a < 3; a++)
		at[a] = (int)floor((p[a] - lo[a]) / cell);
	// ring by ring of cells round p's: a triangle in ring r is at least
	// (r - 1) cells away, so the search ends once that passes the best
	long best = -1;
	double bestD = 0.0;
	int reach = std::max(dims[0], std::max(dims[1], dims[2])) + 1;
	for(int r = 0; r <= reach; r++)
	{
		if((best >= 0) && ((r - 1) * cell > 0.0) && ((r - 1) * cell) * ((r - 1) * cell) > bestD)
			break;
		for(int i = at[0] - r; i <= at[0] + r; i++)
			for(int j = at[1] - r; j <= at[1] + r; j++)
				for(int k = at[2] - r; k <= at[2] + r; k++)
				{
					if((std::abs(i - at[0]) != r) && (std::abs(j - at[1]) != r) && (std::abs(k - at[2]) != r))
						continue; // inside the ring: seen
					if((i < 0) || (j < 0) || (k < 0) || (i >= dims[0]) || (j >= dims[1]) || (k >= dims[2]))
						continue;
					size_t c = ((size_t)k * (size_t)dims[1] + (size_t)j) * (size_t)dims[0] + (size_t)i;
					for(size_t q = cellStart[c]; q < cellStart[c + 1]; q++)
					{
						double d = TriangleDistance2(p, &corners[9 * order[q]]);
						if((best < 0) || (d < bestD) || ((d == bestD) && ((long)order[q] < best)))
						{
							best = (long)order[q];
							bestD = d;
						}
					}
				}
	}
	return best;
}

const DrapeMotion *DrapeMotions::Forward(const DrapeMotion *m, const double x[3]) const
{
	if((m == NULL) || (m->mesh == 0) || (m->mesh > meshes.size()))
		return m;
	const DrapeDeformedMesh& mesh = meshes[m->mesh - 1];
	long t = mesh.Nearest(x);
	if(t < 0)
		return m;
	const DrapeMotion *f = &triangles[mesh.first + (size_t)t];
	return f->edited ? f : m;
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

		// the same parts, of the same types: each then rides or not on
		// its own, so a union whose rods change keeps its turning arm's
		bool same = known && (was.size() == now.size());
		for(size_t k = 0; same && (k < now.size()); k++)
			same = (typeid(*was[k]) == typeid(*now[k]));
		TRANSFORM identity;
		MIdentity(identity.matrix);
		MIdentity(identity.inverse);
		std::vector<TRANSFORM> motion(now.size(), identity);
		std::vector<bool> moved(now.size(), false), rides(now.size(), false);
		std::vector<size_t> changed, deformFirst(now.size(), 0), deformCount(now.size(), 0);
		for(size_t k = 0; same && (k < now.size()); k++)
		{
			// a mesh whose vertices moved, its triangles the same (as an
			// exporter writes an animated mesh2): each triangle rides on
			// its own motion
			const Mesh *meshNow = dynamic_cast<const Mesh *>(now[k]), *meshThen = dynamic_cast<const Mesh *>(was[k]);
			if((meshNow != NULL) && (meshThen != NULL) && SameTriangles(meshThen, meshNow) &&
			   !SameVertices(meshThen, meshNow))
			{
				deformFirst[k] = out.triangles.size();
				DeformedTriangles(meshThen, meshNow, out.triangles);
				deformCount[k] = out.triangles.size() - deformFirst[k];
				out.meshes.push_back(DrapeDeformedMesh());
				IndexDeformed(meshThen, deformFirst[k], out.meshes.back());
				for(size_t t = deformFirst[k]; t < out.triangles.size(); t++)
					out.triangles[t].mesh = out.meshes.size();
				moved[k] = rides[k] = true;
				continue;
			}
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
				rides[k] = SameShape(was[k], &refData, now[k], &curData, motion[k], lo, hi);
			}
			catch(...)
			{
				rides[k] = false;
			}
			if(!rides[k])
				changed.push_back(k);
		}
		std::string since = " since the reference frame (clock " + std::string(when) + ")";
		if(!same)
			out.warnings.push_back(Name(notes[i]) +
			                       (known ? " changed" + since +
			                                    " other than by its transforms (translate, rotate, scale, matrix): "
			                                    "no edit on it at this frame"
			                              : " is not in the reference frame (clock " + std::string(when) +
			                                    ") the scene was baked at: no edit on it at this frame"));
		else if(changed.size() == now.size())
			out.warnings.push_back(Name(notes[i]) + " changed" + since +
			                       " other than by its transforms (translate, rotate, scale, matrix): "
			                       "no edit on it at this frame");
		else if(!changed.empty())
		{
			std::string list;
			char n[32];
			for(size_t c = 0; c < changed.size(); c++)
			{
				snprintf(n, sizeof(n), "%s%zu", (c == 0) ? "" : (c + 1 == changed.size()) ? " and " : ", ",
				         changed[c] + 1);
				list += n;
			}
			snprintf(n, sizeof(n), "%zu", now.size());
			out.warnings.push_back(Name(notes[i]) + ": " + (changed.size() == 1 ? "part " : "parts ") + list +
			                       " of its " + n + " changed" + since +
			                       " other than by their transforms (translate, rotate, scale, matrix): "
			                       "no edit on " + (changed.size() == 1 ? "it" : "them") +
			                       " at this frame; the other parts keep theirs");
		}
		for(size_t k = 0; k < now.size(); k++)
		{
			bool ok = same && rides[k];
			if(ok && !moved[k])
				continue;
			DrapeMotion m;
			m.toFrame = motion[k];
			m.edited = ok;
			if(deformCount[k] > 0)
			{
				// no one motion for the whole: only a hit's triangle has one
				m.edited = false;
				m.triangles = dynamic_cast<const Mesh *>(now[k])->Data->Triangles;
				m.first = deformFirst[k];
				m.count = deformCount[k];
			}
			out.primitives.push_back(std::make_pair((const ObjectBase *)now[k], out.motions.size()));
			out.motions.push_back(m);
		}
	}
	std::sort(out.primitives.begin(), out.primitives.end());
}

}
