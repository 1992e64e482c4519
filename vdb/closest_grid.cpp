// SPDX-License-Identifier: GPL-3.0-or-later
//
// The offset volume (paper 4.5): OpenVDB's mesh-to-volume finds the narrow
// band and, per voxel, a nearby triangle; a CGAL AABB tree seeded with that
// triangle then gives the exact closest surface point.
#include "drape_vdb.h"

#include "../src/error_internal.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <new>
#include <vector>

namespace
{

using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

// mesh-to-volume wants the triangles in index space.
struct IndexSpaceMesh {
	const mesh *m;
	double inv_voxel;
	size_t polygonCount() const
	{
		return m->triangle_count;
	}
	size_t pointCount() const
	{
		return m->vertex_count;
	}
	size_t vertexCount(size_t) const
	{
		return 3;
	}
	void getIndexSpacePoint(size_t n, size_t v, openvdb::Vec3d &pos) const
	{
		const double *p = m->xyz + 3 * m->tri[3 * n + v];
		pos = openvdb::Vec3d(p[0] * inv_voxel, p[1] * inv_voxel,
		                     p[2] * inv_voxel);
	}
};

openvdb::Int32Grid::Ptr band_with_hints(const mesh *m, double voxel_size,
                                        double band)
{
	openvdb::initialize();
	auto xform =
	    openvdb::math::Transform::createLinearTransform(voxel_size);
	auto hints = openvdb::Int32Grid::create(-1);
	IndexSpaceMesh adapter{m, 1.0 / voxel_size};
	openvdb::tools::meshToVolume<openvdb::FloatGrid>(
	    adapter, *xform, float(band), float(band),
	    openvdb::tools::UNSIGNED_DISTANCE_FIELD, hints.get());
	return hints;
}

// Barycentric weight below which the closest point counts as on an edge.
constexpr double kOnEdge = 1e-7;

K::Point_3 closest_point(const mesh *m, const AabbTree &tree,
                         const Triangles &tris, const K::Point_3 &q,
                         int32_t hint, double *distance)
{
	AabbTree::Point_and_primitive_id best;
	if (hint >= 0 && size_t(hint) < tris.size()) {
		const K::Triangle_3 &ht = tris[size_t(hint)];
		K::Point_3 hp = K().construct_projected_point_3_object()(ht, q);
		best = tree.closest_point_and_primitive(
		    q, std::make_pair(hp, tris.begin() + hint));
	} else {
		best = tree.closest_point_and_primitive(q);
	}
	size_t t = size_t(best.second - tris.begin());
	const K::Point_3 p = best.first;
	*distance = std::sqrt(CGAL::squared_distance(p, q));
	uint8_t open = m->open_edges[t];
	const uint32_t *v = m->tri + 3 * t;
	if (!open && !m->open_vertex[v[0]] && !m->open_vertex[v[1]] &&
	    !m->open_vertex[v[2]])
		return p;
	const K::Triangle_3 &tri = tris[t];
	const K::Vector_3 n =
	    CGAL::cross_product(tri[1] - tri[0], tri[2] - tri[0]);
	const double nn = n.squared_length();
	const double w0 = CGAL::cross_product(tri[1] - p, tri[2] - p) * n / nn;
	const double w1 = CGAL::cross_product(tri[2] - p, tri[0] - p) * n / nn;
	const double w2 = 1.0 - w0 - w1;
	// edge k joins v_k and v_{k+1}: it is opposite v_{k+2}
	// at a vertex the closest triangle may be one whose own edges there
	// are all inner ones, so boundary vertices count as open too
	const bool on_open =
	    ((open & 1) && w2 < kOnEdge) || ((open & 2) && w0 < kOnEdge) ||
	    ((open & 4) && w1 < kOnEdge) ||
	    (m->open_vertex[v[0]] && w1 < kOnEdge && w2 < kOnEdge) ||
	    (m->open_vertex[v[1]] && w0 < kOnEdge && w2 < kOnEdge) ||
	    (m->open_vertex[v[2]] && w0 < kOnEdge && w1 < kOnEdge);
	if (!on_open)
		return p;
	// Paper 4.5: past an open edge the surface continues in its plane.
	return q - n * (((q - tri[0]) * n) / nn);
}

template <typename F> drape_status guarded(drape_error *err, F &&f)
{
	try {
		return f();
	} catch (const std::bad_alloc &) {
		return err_fail(err, DRAPE_E_NOMEM,
		                "out of memory building the offset grid");
	} catch (const std::exception &e) {
		return err_fail(err, DRAPE_E_INTERNAL, "offset grid: %s",
		                e.what());
	}
}

} // namespace

extern "C" drape_status dvdb_build_closest_grid(const mesh *m,
                                                double voxel_size, double band,
                                                int threads, offset_grid *g,
                                                drape_error *err)
{
	if (!m->open_edges || m->triangle_count == 0 || !(voxel_size > 0))
		return err_fail(err, DRAPE_E_INVALID,
		                "closest grid: bad arguments");
	return guarded(err, [&]() -> drape_status {
		tbb::task_arena arena(threads > 0 ? threads
		                                  : tbb::task_arena::automatic);
		drape_status st = DRAPE_OK;
		arena.execute([&] {
			Triangles tris;
			tris.reserve(m->triangle_count);
			for (size_t t = 0; t < m->triangle_count; t++) {
				const double *a = m->xyz + 3 * m->tri[3 * t];
				const double *b =
				    m->xyz + 3 * m->tri[3 * t + 1];
				const double *c =
				    m->xyz + 3 * m->tri[3 * t + 2];
				tris.emplace_back(K::Point_3(a[0], a[1], a[2]),
				                  K::Point_3(b[0], b[1], b[2]),
				                  K::Point_3(c[0], c[1], c[2]));
			}
			// CGAL builds its tree on one thread: overlap that with
			// the parallel mesh-to-volume.
			openvdb::Int32Grid::Ptr hints;
			AabbTree tree;
			tbb::parallel_invoke(
			    [&] {
				    hints =
				        band_with_hints(m, voxel_size, band);
			    },
			    [&] {
				    tree.insert(tris.begin(), tris.end());
				    tree.build();
			    });

			openvdb::tree::LeafManager<const openvdb::Int32Tree>
			    leaves(hints->tree());
			st = grid_alloc(g, leaves.leafCount(), 1, err);
			if (st)
				return;
			g->voxel_size = voxel_size;
			const double limit = band * voxel_size;
			std::atomic<bool> out_of_memory(false);
			tbb::parallel_for(
			    tbb::blocked_range<size_t>(0, leaves.leafCount(),
			                               16),
			    [&](const tbb::blocked_range<size_t> &r) {
				    for (size_t l = r.begin(); l != r.end();
				         l++) {
					    const auto &leaf = leaves.leaf(l);
					    const openvdb::Coord o =
					        leaf.origin();
					    g->origin[3 * l + 0] = o.x();
					    g->origin[3 * l + 1] = o.y();
					    g->origin[3 * l + 2] = o.z();
					    const auto &mask =
					        leaf.getValueMask();
					    for (openvdb::Index w = 0; w < 8;
					         w++)
						    g->mask[8 * l + w] =
						        mask.getWord<uint64_t>(
						            w);
					    // the active voxels' points
					    float out[3 * GRID_BRICK_VOXELS];
					    uint64_t *bits = g->mask + 8 * l;
					    for (auto it = leaf.cbeginValueOn();
					         it; ++it) {
						    const openvdb::Coord c =
						        it.getCoord();
						    const K::Point_3 q(
						        c.x() * voxel_size,
						        c.y() * voxel_size,
						        c.z() * voxel_size);
						    double d;
						    const K::Point_3 p =
						        closest_point(m, tree,
						                      tris, q,
						                      *it, &d);
						    const unsigned o = it.pos();
						    // The band by the exact
						    // distance:
						    // mesh-to-volume's own edge
						    // of the band varies by a
						    // few voxels with thread
						    // timing.
						    if (!(d < limit)) {
							    bits[o >> 6] &=
							        ~(uint64_t(1)
							          << (o & 63));
							    continue;
						    }
						    float *v = out + 3 * o;
						    v[0] = float(p.x());
						    v[1] = float(p.y());
						    v[2] = float(p.z());
					    }
					    if (grid_stage_brick(g, l, out))
						    out_of_memory = true;
				    }
			    });
			if (out_of_memory) {
				st = err_fail(err, DRAPE_E_NOMEM,
				              "out of memory packing the grid");
				return;
			}
			grid_drop_empty_bricks(g);
			st = grid_index(g, err);
		});
		return st;
	});
}
