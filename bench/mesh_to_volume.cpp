// SPDX-License-Identifier: GPL-3.0-or-later
//
// The reference bake_bench measures the grid phase against: OpenVDB's own
// meshToVolume (unsigned distance) with a polygon-index grid, for the same
// band and voxel size.  A benchmark of OpenVDB itself, so it calls OpenVDB
// directly, apart from libdrape.
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>

#include <tbb/task_arena.h>

#include <cstddef>
#include <cstdint>

namespace
{

// mesh-to-volume wants the triangles in index space.
struct IndexSpaceMesh {
	const double *xyz;
	const uint32_t *tri;
	size_t vertices, triangles;
	double inv_voxel;
	size_t polygonCount() const
	{
		return triangles;
	}
	size_t pointCount() const
	{
		return vertices;
	}
	size_t vertexCount(size_t) const
	{
		return 3;
	}
	void getIndexSpacePoint(size_t n, size_t v, openvdb::Vec3d &pos) const
	{
		const double *p = xyz + 3 * tri[3 * n + v];
		pos = openvdb::Vec3d(p[0] * inv_voxel, p[1] * inv_voxel,
		                     p[2] * inv_voxel);
	}
};

} // namespace

extern "C" long long bench_mesh_to_volume(const double *xyz, size_t vertices,
                                          const uint32_t *tri, size_t triangles,
                                          double voxel_size, double band,
                                          int threads)
{
	try {
		openvdb::initialize();
		tbb::task_arena arena(threads > 0 ? threads
		                                  : tbb::task_arena::automatic);
		long long n = -1;
		arena.execute([&] {
			auto xform =
			    openvdb::math::Transform::createLinearTransform(
			        voxel_size);
			auto index = openvdb::Int32Grid::create(-1);
			IndexSpaceMesh adapter{xyz, tri, vertices, triangles,
			                       1.0 / voxel_size};
			auto grid =
			    openvdb::tools::meshToVolume<openvdb::FloatGrid>(
			        adapter, *xform, float(band), float(band),
			        openvdb::tools::UNSIGNED_DISTANCE_FIELD,
			        index.get());
			n = (long long)index->activeVoxelCount();
		});
		return n;
	} catch (...) {
		return -1;
	}
}
