// SPDX-License-Identifier: GPL-3.0-or-later
//
// The bake as an OpenVDB file: the narrow band as a MaskGrid `band` whose
// metadata `closest_point` holds the packed closest points (src/grid_file.c),
// the deformation points as a PointDataGrid, the settings as file metadata.
// An exported bake, and a bake of format 1, holds the closest points as a
// standard Vec3SGrid `closest_point` of world positions instead.  Reading
// flattens them into the C arrays the core samples directly.
#include "drape_vdb.h"

#include "../src/error_internal.h"
#include "../src/vdb_seal.h"

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/tools/PointIndexGrid.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <new>
#include <string>
#include <vector>

namespace
{

using openvdb::Int32Metadata;
using openvdb::Int64Metadata;
using openvdb::StringMetadata;
using openvdb::Vec3f;

const char *const kGridName = "closest_point";
const char *const kBandName = "band";
// the packed closest points as the band grid's metadata: a type of
// Drape's, which OpenVDB and the tools built on it keep as opaque bytes
const char *const kPackedName = "closest_point";
const char *const kPackedType = "drape_packed_offsets";
const char *const kPointsName = "deformation_points";

std::string key(const char *prefix, size_t i, const char *suffix)
{
	return std::string(prefix) + std::to_string(i) + suffix;
}

std::string hex64(uint64_t v)
{
	char hex[17];
	snprintf(hex, sizeof hex, "%016" PRIx64, v);
	return hex;
}

openvdb::Vec3SGrid::Ptr grid_to_vdb(const offset_grid &g)
{
	auto out = openvdb::Vec3SGrid::create(Vec3f(0.0f));
	out->setName(kGridName);
	out->setTransform(
	    openvdb::math::Transform::createLinearTransform(g.voxel_size));
	out->setVectorType(openvdb::VEC_CONTRAVARIANT_ABSOLUTE);
	out->setSaveFloatAsHalf(false);
	auto &tree = out->tree();
	for (size_t b = 0; b < g.brick_count; b++) {
		const int32_t *o = g.origin + 3 * b;
		auto *leaf = tree.touchLeaf(openvdb::Coord(o[0], o[1], o[2]));
		for (unsigned i = 0; i < GRID_BRICK_VOXELS; i++)
			if (grid_voxel_active(g.mask + 8 * b, i)) {
				float v[3];
				grid_voxel_point(&g, b, i, v);
				leaf->setValueOn(i, Vec3f(v[0], v[1], v[2]));
			}
	}
	return out;
}

// The band as a MaskGrid and the packed closest points on it, brick by
// brick in the tree's order (the order reading gives them).
drape_status band_to_vdb(const offset_grid &g, openvdb::MaskGrid::Ptr &out,
                         drape_error *err)
{
	out = openvdb::MaskGrid::create(false);
	out->setName(kBandName);
	out->setTransform(
	    openvdb::math::Transform::createLinearTransform(g.voxel_size));
	auto &tree = out->tree();
	for (size_t b = 0; b < g.brick_count; b++) {
		const int32_t *o = g.origin + 3 * b;
		auto *leaf = tree.touchLeaf(openvdb::Coord(o[0], o[1], o[2]));
		auto &mask = leaf->getValueMask();
		for (openvdb::Index w = 0; w < 8; w++)
			mask.getWord<uint64_t>(w) = g.mask[8 * b + w];
	}
	std::vector<uint32_t> order;
	order.reserve(g.brick_count);
	for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
		const openvdb::Coord o = leaf->origin();
		order.push_back(
		    uint32_t(grid_find_brick(&g, o.x(), o.y(), o.z())));
	}
	uint8_t *bytes;
	size_t size;
	drape_status st = grid_encode(&g, order.data(), &bytes, &size, err);
	if (st)
		return st;
	openvdb::UnknownMetadata packed(kPackedType);
	packed.setValue(openvdb::UnknownMetadata::ByteVec(bytes, bytes + size));
	free(bytes);
	out->insertMeta(kPackedName, packed);
	return DRAPE_OK;
}

// A PointDataGrid over world positions, to which attributes are added in
// the order of the positions.
struct PointsBuilder {
	std::vector<Vec3f> pos;
	openvdb::tools::PointIndexGrid::Ptr index;
	openvdb::points::PointDataGrid::Ptr grid;

	PointsBuilder(std::vector<Vec3f> positions, double voxel_size,
	              const std::string &name)
	    : pos(std::move(positions))
	{
		namespace pts = openvdb::points;
		auto xform =
		    openvdb::math::Transform::createLinearTransform(voxel_size);
		pts::PointAttributeVector<Vec3f> wrap(pos);
		index = openvdb::tools::createPointIndexGrid<
		    openvdb::tools::PointIndexGrid>(wrap, *xform);
		grid = pts::createPointDataGrid<pts::NullCodec,
		                                pts::PointDataGrid>(
		    *index, wrap, *xform);
		grid->setName(name);
	}

	template <typename T>
	void add(const char *name, const std::vector<T> &values)
	{
		namespace pts = openvdb::points;
		pts::appendAttribute<T>(grid->tree(), name);
		pts::populateAttribute(grid->tree(), index->tree(), name,
		                       pts::PointAttributeVector<T>(values));
	}
};

openvdb::points::PointDataGrid::Ptr points_to_vdb(const drape_bake &b)
{
	const size_t n = b.point_count;
	std::vector<Vec3f> pos(n), nrm(n);
	std::vector<int32_t> level(n), object(n), id(n);
	int lv = 0;
	for (size_t i = 0; i < n; i++) {
		while (i >= b.level_end[lv])
			lv++;
		pos[i] = Vec3f(b.px[i], b.py[i], b.pz[i]);
		nrm[i] = Vec3f(b.nx[i], b.ny[i], b.nz[i]);
		level[i] = lv;
		object[i] = b.object[i];
		id[i] = int32_t(i);
	}
	// about a dozen points per voxel
	PointsBuilder pb(pos, 2.0 * b.rM, kPointsName);
	pb.add("rest", pb.pos);
	pb.add("N", nrm);
	pb.add("level", level);
	pb.add("object", object);
	pb.add("id", id);
	return pb.grid;
}

openvdb::MetaMap bake_metadata(const drape_bake &b)
{
	openvdb::MetaMap m;
	m.insertMeta("drape_format", Int32Metadata(DRAPE_FORMAT_VERSION));
	m.insertMeta("creator",
	             StringMetadata(std::string("drape ") + drape_version()));
	m.insertMeta("resolution", Int32Metadata(b.resolution));
	m.insertMeta("voxel_size", openvdb::DoubleMetadata(b.grid.voxel_size));
	m.insertMeta("band", openvdb::DoubleMetadata(b.band));
	m.insertMeta("seed", Int64Metadata(int64_t(b.seed)));
	m.insertMeta("r0", openvdb::DoubleMetadata(b.r0));
	m.insertMeta("rM", openvdb::DoubleMetadata(b.rM));
	m.insertMeta("levels", Int32Metadata(b.levels));
	m.insertMeta("bounds_min",
	             openvdb::Vec3DMetadata(openvdb::Vec3d(b.bounds_min)));
	m.insertMeta("bounds_max",
	             openvdb::Vec3DMetadata(openvdb::Vec3d(b.bounds_max)));
	for (int j = 0; j < b.levels; j++)
		m.insertMeta(key("level_", size_t(j), "_points"),
		             Int64Metadata(int64_t(b.level_end[j])));
	m.insertMeta("mesh_count", Int32Metadata(int32_t(b.mesh_count)));
	for (size_t i = 0; i < b.mesh_count; i++) {
		char hex[17];
		snprintf(hex, sizeof hex, "%016" PRIx64, b.meshes[i].checksum);
		m.insertMeta(key("mesh_", i, "_name"),
		             StringMetadata(b.meshes[i].name));
		m.insertMeta(key("mesh_", i, "_checksum"), StringMetadata(hex));
		m.insertMeta(key("mesh_", i, "_triangles"),
		             Int64Metadata(int64_t(b.meshes[i].triangles)));
		m.insertMeta(key("mesh_", i, "_degenerate"),
		             Int64Metadata(int64_t(b.meshes[i].degenerate)));
		if (b.meshes[i].samples)
			m.insertMeta(
			    key("mesh_", i, "_samples"),
			    Int64Metadata(int64_t(b.meshes[i].samples)));
	}
	return m;
}

// The bytes of a sealed .vdb file holding grids and meta (see
// src/vdb_seal.h), into a malloc'ed buffer.
drape_status encode(const openvdb::GridPtrVec &grids, openvdb::MetaMap meta,
                    void **bytes, size_t *size, drape_error *err)
{
	const int count = int(grids.size());
	std::string offsets(size_t(count) * (VDB_SEAL_DIGITS + 1) + 1, '\0');
	vdb_seal_placeholder(&offsets[0], count);
	offsets.resize(strlen(offsets.c_str()));
	meta.insertMeta(VDB_SEAL_GRIDS, StringMetadata(offsets));
	meta.insertMeta(VDB_SEAL_CHECKSUM,
	                StringMetadata(std::string(VDB_SEAL_DIGITS, '0')));
	std::vector<std::string> names, types;
	for (const auto &g : grids) {
		names.push_back(g->getName());
		types.push_back(g->type());
	}
	std::vector<const char *> name_ptr, type_ptr;
	for (int k = 0; k < count; k++) {
		name_ptr.push_back(names[size_t(k)].c_str());
		type_ptr.push_back(types[size_t(k)].c_str());
	}
	std::ostringstream os(std::ios_base::binary);
	openvdb::io::Stream(os).write(grids, meta);
	std::string s = os.str();
	unsigned char *p = static_cast<unsigned char *>(malloc(s.size()));
	if (!p)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	memcpy(p, s.data(), s.size());
	drape_status st =
	    vdb_seal(p, s.size(), name_ptr.data(), type_ptr.data(), count, err);
	if (st) {
		free(p);
		return st;
	}
	*bytes = p;
	*size = s.size();
	return DRAPE_OK;
}

template <typename F>
drape_status guarded(drape_error *err, const char *path, F &&f)
{
	try {
		return f();
	} catch (const std::bad_alloc &) {
		return err_fail_at(err, DRAPE_E_NOMEM, path, 0, 0,
		                   "out of memory");
	} catch (const std::ios_base::failure &) {
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "the file is damaged: its OpenVDB data runs "
		                   "past the end of the file");
	} catch (const openvdb::IoError &e) {
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "not a readable OpenVDB file (%s)",
		                   e.what());
	} catch (const std::exception &e) {
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0, "%s",
		                   e.what());
	}
}

// The bytes of a file as an input stream, without a copy, in pieces: a
// reader may leave one metadata entry out (a large value it reads in
// place), the count of its grid's metadata patched to match.
struct MemoryBuffer : std::streambuf {
	struct Piece {
		const char *p;
		size_t n;
	};
	std::vector<Piece> pieces;
	size_t next = 0;
	char count[4];

	MemoryBuffer(const void *bytes, size_t size)
	{
		pieces.push_back({static_cast<const char *>(bytes), size});
	}

	// m inside pieces[0], the whole file, before anything is read
	void leave_out(const vdb_meta_span &m)
	{
		const char *p = pieces[0].p;
		const size_t size = pieces[0].n;
		const uint32_t fewer = m.count - 1;
		memcpy(count, &fewer, 4);
		pieces = {{p, m.count_at},
		          {count, 4},
		          {p + m.count_at + 4, m.entry_at - m.count_at - 4},
		          {p + m.entry_end, size - m.entry_end}};
	}

	int_type underflow() override
	{
		while (next < pieces.size()) {
			const Piece &pc = pieces[next++];
			if (pc.n) {
				char *p = const_cast<char *>(pc.p);
				setg(p, p, p + pc.n);
				return traits_type::to_int_type(*p);
			}
		}
		return traits_type::eof();
	}
};

// A .vdb read: its seal verified first (the header, the metadata and
// every grid's descriptor walked against the file's size, the checksum
// over all of it) so that OpenVDB, which parses the whole stream at once
// and trusts every length in it, only ever sees what drape wrote.  Each
// grid is then checked by name and type against what the caller expects
// before OpenVDB reads it.  A bake's packed closest points are taken in
// place and left out of what OpenVDB reads.
struct VdbInput {
	std::unique_ptr<MemoryBuffer> buffer;
	std::unique_ptr<std::istream> in;
	std::unique_ptr<openvdb::io::Stream> stream;
	openvdb::MetaMap::Ptr meta;
	std::vector<vdb_grid_span> grids;
	bool has_packed = false;
	vdb_meta_span packed;
};

// What a reader expects of a grid by its name: its type, or "" when the
// name is not one of the file's kind.
using GridTypeOf = std::string (*)(const std::string &name);

drape_status open_vdb(const void *bytes, size_t size, const char *path,
                      const char *kind, GridTypeOf type_of, VdbInput &f,
                      drape_error *err)
{
	openvdb::initialize();
	const auto *p = static_cast<const unsigned char *>(bytes);
	vdb_layout layout;
	drape_status st = vdb_walk(p, size, path, &layout, err);
	if (st)
		return st;
	const unsigned char *v;
	size_t len;
	// (damage is named before anything a damaged byte could have said)
	const bool format =
	    vdb_find_meta(p, size, &layout, "drape_format", &v, &len);
	if (!format && !layout.checksum_at)
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "not a Drape %s (no drape_format metadata)",
		                   kind);
	f.grids.resize(size_t(layout.grid_count) + 1);
	int count = 0;
	st = vdb_unseal(p, size, path, &layout, f.grids.data(),
	                layout.grid_count, &count, err);
	if (st)
		return st;
	if (!format)
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "not a Drape %s (no drape_format metadata)",
		                   kind);
	// a bake has no drape_kind; a solution says so
	const bool solution =
	    vdb_find_meta(p, size, &layout, "drape_kind", &v, &len) &&
	    std::string(reinterpret_cast<const char *>(v), len) == "solution";
	if (solution != (strcmp(kind, "solution") == 0))
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0, "%s",
		                   solution ? "this is a solution (from drape "
		                              "solve), not a bake"
		                            : "not a Drape solution (from "
		                              "'drape solve')");
	f.grids.resize(size_t(count));
	for (const auto &g : f.grids) {
		const std::string name(g.name, g.name_len),
		    type(g.type, g.type_len);
		const std::string want = type_of(name);
		if (want.empty())
			return err_fail_at(
			    err, DRAPE_E_INPUT, path, 0, 0,
			    "a grid named '%s' has no place in a "
			    "Drape %s",
			    name.c_str(), kind);
		if (type != want)
			return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
			                   "grid '%s' is of type %s, not %s",
			                   name.c_str(), type.c_str(),
			                   want.c_str());
	}
	f.buffer.reset(new MemoryBuffer(bytes, size));
	for (const auto &g : f.grids)
		if (std::string(g.name, g.name_len) == kBandName &&
		    vdb_find_grid_meta(p, size, &g, kPackedName, kPackedType,
		                       &f.packed)) {
			f.has_packed = true;
			f.buffer->leave_out(f.packed);
			break;
		}
	f.in.reset(new std::istream(f.buffer.get()));
	// OpenVDB reads counts and loops on them without looking at the
	// stream: a forged count ran a loop of four billion map insertions
	// over a 19 KB file.  A read past the end throws instead, so that no
	// work outlasts the file's bytes.
	f.in->exceptions(std::ios_base::failbit | std::ios_base::badbit);
	f.stream.reset(new openvdb::io::Stream(*f.in, false));
	f.meta = f.stream->getMetadata();
	return DRAPE_OK;
}

template <typename T>
bool get_meta(const openvdb::MetaMap &m, const std::string &name, T &out)
{
	auto p = m.getMetadata<openvdb::TypedMetadata<T>>(name);
	if (!p)
		return false;
	out = p->value();
	return true;
}

} // namespace

extern "C" drape_status dvdb_encode_bake(const struct drape_bake *b,
                                         int float_grid, void **bytes,
                                         size_t *size, drape_error *err)
{
	return guarded(err, nullptr, [&]() -> drape_status {
		openvdb::initialize();
		openvdb::GridPtrVec grids;
		if (float_grid) {
			grids.push_back(grid_to_vdb(b->grid));
		} else {
			openvdb::MaskGrid::Ptr band;
			drape_status st = band_to_vdb(b->grid, band, err);
			if (st)
				return st;
			grids.push_back(band);
		}
		grids.push_back(points_to_vdb(*b));
		return encode(grids, bake_metadata(*b), bytes, size, err);
	});
}

static drape_status read_points(const openvdb::points::PointDataGrid &pg,
                                drape_bake *b, const char *path,
                                drape_error *err)
{
	namespace pts = openvdb::points;
	const size_t n = size_t(pts::pointCount(pg.tree()));
	if (n != b->level_end[b->levels - 1])
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "'%s' holds %zu points, the metadata says "
		                   "%zu",
		                   kPointsName, n, b->level_end[b->levels - 1]);
	drape_status st = bake_alloc_points(b, n, err);
	if (st)
		return st;
	std::vector<char> seen(n, 0);
	for (auto leaf = pg.tree().cbeginLeaf(); leaf; ++leaf) {
		for (const char *name : {"rest", "N", "level", "object", "id"})
			if (leaf->attributeSet().find(name) ==
			    pts::AttributeSet::INVALID_POS)
				return err_fail_at(
				    err, DRAPE_E_INPUT, path, 0, 0,
				    "'%s' lacks the attribute '%s'",
				    kPointsName, name);
		pts::AttributeHandle<Vec3f> rest(
		    leaf->constAttributeArray("rest"));
		pts::AttributeHandle<Vec3f> nrm(leaf->constAttributeArray("N"));
		pts::AttributeHandle<int32_t> level(
		    leaf->constAttributeArray("level"));
		pts::AttributeHandle<int32_t> object(
		    leaf->constAttributeArray("object"));
		pts::AttributeHandle<int32_t> id(
		    leaf->constAttributeArray("id"));
		for (auto it = leaf->beginIndexOn(); it; ++it) {
			const int32_t i = id.get(*it);
			if (i < 0 || size_t(i) >= n || seen[size_t(i)])
				return err_fail_at(err, DRAPE_E_INPUT, path, 0,
				                   0, "bad point id %d",
				                   int(i));
			seen[size_t(i)] = 1;
			const int32_t lv = level.get(*it);
			const bool level_ok =
			    lv >= 0 && lv < b->levels &&
			    size_t(i) < b->level_end[lv] &&
			    (lv == 0 || size_t(i) >= b->level_end[lv - 1]);
			if (!level_ok)
				return err_fail_at(
				    err, DRAPE_E_INPUT, path, 0, 0,
				    "point %d has level %d, inconsistent with the "
				    "level sizes",
				    int(i), int(lv));
			const Vec3f p = rest.get(*it), nv = nrm.get(*it);
			b->px[i] = p.x();
			b->py[i] = p.y();
			b->pz[i] = p.z();
			b->nx[i] = nv.x();
			b->ny[i] = nv.y();
			b->nz[i] = nv.z();
			b->object[i] = object.get(*it);
		}
	}
	return DRAPE_OK;
}

// A grid's bricks (origins, masks) into b's grid, in the tree's order, once
// its transform is a uniform scale.
template <typename GridT>
drape_status read_bricks(const GridT &grid, const char *name, drape_bake *b,
                         const char *path, drape_error *err)
{
	const openvdb::Vec3d vs = grid.voxelSize();
	if (!grid.transform().isLinear() || vs.x() != vs.y() ||
	    vs.x() != vs.z() || !(vs.x() > 0))
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "'%s' must have a uniform linear transform",
		                   name);
	drape_status st = grid_alloc(&b->grid, grid.tree().leafCount(), 0, err);
	if (st)
		return st;
	b->grid.voxel_size = vs.x();
	size_t l = 0;
	for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf, ++l) {
		const openvdb::Coord o = leaf->origin();
		b->grid.origin[3 * l + 0] = o.x();
		b->grid.origin[3 * l + 1] = o.y();
		b->grid.origin[3 * l + 2] = o.z();
		for (openvdb::Index w = 0; w < 8; w++)
			b->grid.mask[8 * l + w] =
			    leaf->getValueMask().template getWord<uint64_t>(w);
	}
	return DRAPE_OK;
}

static drape_status read_grid(const openvdb::Vec3SGrid &vg, drape_bake *b,
                              const char *path, drape_error *err)
{
	drape_status st = read_bricks(vg, kGridName, b, path, err);
	if (st)
		return st;
	// pack brick by brick: the whole grid as floats would be eight times
	// the packed size
	st = grid_pack_begin(&b->grid, err);
	if (st)
		return st;
	std::vector<float> points(3 * GRID_BRICK_VOXELS);
	size_t l = 0;
	for (auto leaf = vg.tree().cbeginLeaf(); leaf; ++leaf, ++l) {
		for (auto it = leaf->cbeginValueOn(); it; ++it) {
			const Vec3f v = *it;
			points[3 * it.pos() + 0] = v.x();
			points[3 * it.pos() + 1] = v.y();
			points[3 * it.pos() + 2] = v.z();
		}
		grid_pack_brick(&b->grid, l, points.data());
	}
	grid_pack_end(&b->grid);
	return grid_index(&b->grid, err);
}

static drape_status read_band(const openvdb::MaskGrid &mg, const VdbInput &file,
                              drape_bake *b, const char *path, drape_error *err)
{
	drape_status st = read_bricks(mg, kBandName, b, path, err);
	if (st)
		return st;
	if (!file.has_packed)
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "'%s' lacks its metadata '%s' of type %s",
		                   kBandName, kPackedName, kPackedType);
	st = grid_decode(&b->grid, file.packed.value, file.packed.value_len,
	                 err);
	if (st && err) {
		const std::string why = err->message;
		return err_fail_at(err, st, path, 0, 0, "%s", why.c_str());
	}
	if (st)
		return st;
	return grid_index(&b->grid, err);
}

static std::string bake_grid_type(const std::string &name)
{
	if (name == kBandName)
		return openvdb::MaskGrid::gridType();
	if (name == kGridName)
		return openvdb::Vec3SGrid::gridType();
	if (name == kPointsName)
		return openvdb::points::PointDataGrid::gridType();
	return "";
}

extern "C" drape_status dvdb_decode_bake(const void *bytes, size_t size,
                                         const char *path, struct drape_bake *b,
                                         drape_error *err)
{
	return guarded(err, path, [&]() -> drape_status {
		VdbInput file;
		drape_status opened = open_vdb(bytes, size, path, "bake",
		                               bake_grid_type, file, err);
		if (opened)
			return opened;
		auto &meta = file.meta;
		int32_t format = 0;
		if (!meta || !get_meta(*meta, "drape_format", format))
			return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
			                   "not a Drape bake (no drape_format "
			                   "metadata)");
		if (format < DRAPE_FORMAT_FLOAT_GRID ||
		    format > DRAPE_FORMAT_VERSION)
			return err_fail_at(
			    err, DRAPE_E_INPUT, path, 0, 0,
			    "bake format %d, this drape reads %d to %d; "
			    "bake again",
			    int(format), DRAPE_FORMAT_FLOAT_GRID,
			    DRAPE_FORMAT_VERSION);
		int64_t seed = 0;
		int32_t meshes = 0;
		bool ok = get_meta(*meta, "resolution", b->resolution) &&
		          get_meta(*meta, "band", b->band) &&
		          get_meta(*meta, "seed", seed) &&
		          get_meta(*meta, "r0", b->r0) &&
		          get_meta(*meta, "rM", b->rM) &&
		          get_meta(*meta, "levels", b->levels) &&
		          get_meta(*meta, "mesh_count", meshes);
		openvdb::Vec3d lo, hi;
		ok = ok && get_meta(*meta, "bounds_min", lo) &&
		     get_meta(*meta, "bounds_max", hi);
		if (!ok || b->levels < 1 || b->levels > DRAPE_MAX_LEVELS ||
		    meshes < 0 || meshes > 1 << 20)
			return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
			                   "incomplete or bad Drape metadata");
		/* the numbers every later step divides by or loops on: a
		 * zero r0 would spin the solver's neighbour search, a NaN
		 * bound would place every query nowhere */
		auto positive = [](double v) {
			return std::isfinite(v) && v > 0;
		};
		bool bounds_ok = true;
		for (int k = 0; k < 3; k++)
			bounds_ok = bounds_ok && std::isfinite(lo[k]) &&
			            std::isfinite(hi[k]) && lo[k] <= hi[k];
		double ratio = b->rM > 0 ? b->r0 / b->rM : 0;
		if (!positive(b->band) || !positive(b->r0) ||
		    !positive(b->rM) || b->resolution < 1 ||
		    b->resolution > (1 << 16) ||
		    std::fabs(ratio - std::ldexp(1.0, b->levels - 1)) >
		        1e-3 * ratio ||
		    !bounds_ok)
			return err_fail_at(
			    err, DRAPE_E_INPUT, path, 0, 0,
			    "bad Drape metadata (resolution %d, band %g, r0 %g, "
			    "rM %g over %d levels, or the bounds): the file is "
			    "damaged; bake it again with drape bake",
			    b->resolution, double(b->band), double(b->r0),
			    double(b->rM), b->levels);
		b->seed = uint64_t(seed);
		for (int k = 0; k < 3; k++) {
			b->bounds_min[k] = lo[k];
			b->bounds_max[k] = hi[k];
		}
		size_t prev = 0;
		for (int j = 0; j < b->levels; j++) {
			int64_t c = 0;
			if (!get_meta(*meta,
			              key("level_", size_t(j), "_points"), c) ||
			    c < int64_t(prev) || c > (int64_t(1) << 31))
				return err_fail_at(err, DRAPE_E_INPUT, path, 0,
				                   0,
				                   "bad level sizes in the "
				                   "metadata");
			b->level_end[j] = size_t(c);
			prev = size_t(c);
		}
		b->meshes = static_cast<bake_mesh_info *>(
		    calloc(size_t(meshes) + 1, sizeof *b->meshes));
		if (!b->meshes)
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		b->mesh_count = size_t(meshes);
		for (size_t i = 0; i < b->mesh_count; i++) {
			std::string name, sum;
			int64_t tris = 0, degen = 0, samples = 0;
			if (!get_meta(*meta, key("mesh_", i, "_name"), name))
				return err_fail_at(
				    err, DRAPE_E_INPUT, path, 0, 0,
				    "the metadata counts %d objects but names "
				    "only %zu: the file is damaged",
				    int(meshes), i);
			get_meta(*meta, key("mesh_", i, "_checksum"), sum);
			get_meta(*meta, key("mesh_", i, "_triangles"), tris);
			get_meta(*meta, key("mesh_", i, "_degenerate"), degen);
			get_meta(*meta, key("mesh_", i, "_samples"), samples);
			b->meshes[i].name = strdup(name.c_str());
			if (!b->meshes[i].name)
				return err_fail(err, DRAPE_E_NOMEM,
				                "out of memory");
			b->meshes[i].checksum =
			    strtoull(sum.c_str(), nullptr, 16);
			b->meshes[i].triangles = uint64_t(tris);
			b->meshes[i].degenerate = uint64_t(degen);
			b->meshes[i].samples =
			    uint64_t(samples < 0 ? 0 : samples);
		}

		openvdb::Vec3SGrid::Ptr vg;
		openvdb::MaskGrid::Ptr mg;
		openvdb::points::PointDataGrid::Ptr pg;
		auto grids = file.stream->getGrids();
		for (auto &g : *grids) {
			if (g->getName() == kGridName)
				vg =
				    openvdb::gridPtrCast<openvdb::Vec3SGrid>(g);
			else if (g->getName() == kBandName)
				mg = openvdb::gridPtrCast<openvdb::MaskGrid>(g);
			else if (g->getName() == kPointsName)
				pg = openvdb::gridPtrCast<
				    openvdb::points::PointDataGrid>(g);
		}
		if (!vg == !mg)
			return err_fail_at(
			    err, DRAPE_E_INPUT, path, 0, 0, "%s",
			    vg ? "both a MaskGrid 'band' and a Vec3SGrid "
			         "'closest_point': which holds the closest points?"
			       : "no MaskGrid named 'band' (nor a Vec3SGrid "
			         "named 'closest_point')");
		if (!pg)
			return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
			                   "no PointDataGrid named '%s'",
			                   kPointsName);
		drape_status st = mg ? read_band(*mg, file, b, path, err)
		                     : read_grid(*vg, b, path, err);
		if (!st)
			st = read_points(*pg, b, path, err);
		return st;
	});
}

// ---- solutions -------------------------------------------------------------

extern "C" drape_status dvdb_encode_solutions(const drape_solution *const *sols,
                                              size_t count, void **bytes,
                                              size_t *size, drape_error *err)
{
	return guarded(err, nullptr, [&]() -> drape_status {
		openvdb::initialize();
		openvdb::GridPtrVec grids;
		for (size_t k = 0; k < count; k++) {
			const drape_solution &s = *sols[k];
			// P is stored relative to its voxel, which does not
			// give the float back bit for bit; "world" keeps the
			// position as solved, so a solution read again maps as
			// it did
			std::vector<Vec3f> pos(s.count), rest(s.count),
			    world(s.count);
			std::vector<openvdb::math::Quats> orient(s.count);
			std::vector<int32_t> level(s.count), id(s.count);
			for (size_t i = 0; i < s.count; i++) {
				pos[i] = Vec3f(s.x[i], s.y[i], s.z[i]);
				world[i] = pos[i];
				rest[i] = Vec3f(s.rx[i], s.ry[i], s.rz[i]);
				orient[i] = openvdb::math::Quats(
				    s.q[4 * i], s.q[4 * i + 1], s.q[4 * i + 2],
				    s.q[4 * i + 3]);
				level[i] = s.level[i];
				id[i] = int32_t(i);
			}
			PointsBuilder pb(pos, 2.0 * s.r_M,
			                 key("solution_", k, ""));
			pb.add("rest", rest);
			pb.add("world", world);
			pb.add("orient", orient);
			pb.add("level", level);
			pb.add("id", id);
			auto &g = *pb.grid;
			g.insertMeta("components",
			             Int32Metadata(int32_t(s.components)));
			g.insertMeta("rM", openvdb::DoubleMetadata(s.r_M));
			g.insertMeta("bake_seed",
			             Int64Metadata(int64_t(s.bake_seed)));
			g.insertMeta("bake_points",
			             Int64Metadata(int64_t(s.n)));
			g.insertMeta("bake_identity",
			             StringMetadata(hex64(s.bake_identity)));
			if (s.map_sigma > 0)
				g.insertMeta(
				    "map_sigma",
				    openvdb::DoubleMetadata(s.map_sigma));
			grids.push_back(pb.grid);
		}
		openvdb::MetaMap meta;
		meta.insertMeta("drape_format",
		                Int32Metadata(DRAPE_SOLUTION_FORMAT));
		meta.insertMeta("drape_kind", StringMetadata("solution"));
		meta.insertMeta(
		    "creator",
		    StringMetadata(std::string("drape ") + drape_version()));
		meta.insertMeta("solutions", Int32Metadata(int32_t(count)));
		return encode(grids, meta, bytes, size, err);
	});
}

static drape_status read_solution(const openvdb::points::PointDataGrid &pg,
                                  drape_solution **out, const char *path,
                                  drape_error *err)
{
	namespace pts = openvdb::points;
	const size_t n = size_t(pts::pointCount(pg.tree()));
	int32_t components = 0;
	int64_t seed = 0, bake_points = 0;
	double rM = 0;
	auto meta = [&](const char *name, auto &v) {
		return get_meta(static_cast<const openvdb::MetaMap &>(pg), name,
		                v);
	};
	if (!meta("components", components) || !meta("rM", rM) ||
	    !meta("bake_seed", seed) || !meta("bake_points", bake_points) ||
	    bake_points < 0 || size_t(bake_points) > n)
		return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
		                   "'%s' lacks the solution metadata",
		                   pg.getName().c_str());
	drape_solution *s = solution_alloc(n);
	if (!s)
		return err_fail(err, DRAPE_E_NOMEM, "out of memory");
	s->n = size_t(bake_points);
	s->components = unsigned(components);
	s->r_M = rM;
	s->bake_seed = uint64_t(seed);
	s->bake_points = size_t(bake_points);
	/* solutions written before it was recorded have none (0) */
	/* absent where the inverse map's default width serves */
	double map_sigma = 0;
	if (meta("map_sigma", map_sigma) && map_sigma > 0 &&
	    std::isfinite(map_sigma))
		s->map_sigma = map_sigma;
	std::string identity;
	if (meta("bake_identity", identity))
		s->bake_identity = strtoull(identity.c_str(), nullptr, 16);
	std::vector<char> seen(n, 0);
	for (auto leaf = pg.tree().cbeginLeaf(); leaf; ++leaf) {
		for (const char *name : {"rest", "orient", "level", "id"})
			if (leaf->attributeSet().find(name) ==
			    pts::AttributeSet::INVALID_POS) {
				drape_solution_free(s);
				return err_fail_at(
				    err, DRAPE_E_INPUT, path, 0, 0,
				    "'%s' lacks the attribute '%s'",
				    pg.getName().c_str(), name);
			}
		pts::AttributeHandle<Vec3f> P(leaf->constAttributeArray("P"));
		// solutions written before "world" was kept have P alone
		const bool exact = leaf->attributeSet().find("world") !=
		                   pts::AttributeSet::INVALID_POS;
		std::unique_ptr<pts::AttributeHandle<Vec3f>> world;
		if (exact)
			world.reset(new pts::AttributeHandle<Vec3f>(
			    leaf->constAttributeArray("world")));
		pts::AttributeHandle<Vec3f> rest(
		    leaf->constAttributeArray("rest"));
		pts::AttributeHandle<openvdb::math::Quats> orient(
		    leaf->constAttributeArray("orient"));
		pts::AttributeHandle<int32_t> level(
		    leaf->constAttributeArray("level"));
		pts::AttributeHandle<int32_t> id(
		    leaf->constAttributeArray("id"));
		for (auto it = leaf->beginIndexOn(); it; ++it) {
			const int32_t i = id.get(*it);
			if (i < 0 || size_t(i) >= n || seen[size_t(i)]) {
				drape_solution_free(s);
				return err_fail_at(err, DRAPE_E_INPUT, path, 0,
				                   0, "bad point id %d",
				                   int(i));
			}
			seen[size_t(i)] = 1;
			// positions: voxel-relative P back to world space
			const openvdb::Vec3d w =
			    exact ? openvdb::Vec3d(world->get(*it))
			          : pg.transform().indexToWorld(
			                P.get(*it) + it.getCoord().asVec3d());
			const Vec3f r = rest.get(*it);
			const openvdb::math::Quats q = orient.get(*it);
			s->x[i] = float(w.x());
			s->y[i] = float(w.y());
			s->z[i] = float(w.z());
			s->rx[i] = r.x();
			s->ry[i] = r.y();
			s->rz[i] = r.z();
			s->q[4 * i] = q.x();
			s->q[4 * i + 1] = q.y();
			s->q[4 * i + 2] = q.z();
			s->q[4 * i + 3] = q.w();
			s->level[i] = level.get(*it);
		}
	}
	*out = s;
	return DRAPE_OK;
}

static std::string solution_grid_type(const std::string &name)
{
	if (name.compare(0, 9, "solution_") == 0)
		return openvdb::points::PointDataGrid::gridType();
	return "";
}

extern "C" drape_status dvdb_decode_solutions(const void *bytes, size_t size,
                                              const char *path,
                                              drape_solution ***out,
                                              size_t *count, drape_error *err)
{
	*out = nullptr;
	*count = 0;
	return guarded(err, path, [&]() -> drape_status {
		VdbInput file;
		drape_status opened = open_vdb(bytes, size, path, "solution",
		                               solution_grid_type, file, err);
		if (opened)
			return opened;
		auto &meta = file.meta;
		std::string kind;
		int32_t n = 0;
		if (!meta || !get_meta(*meta, "drape_kind", kind) ||
		    kind != "solution" || !get_meta(*meta, "solutions", n) ||
		    n < 0 || n > 1 << 16)
			return err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
			                   "not a Drape solution (from 'drape "
			                   "solve')");
		auto grids = file.stream->getGrids();
		auto **list = static_cast<drape_solution **>(
		    calloc(size_t(n) + 1, sizeof(drape_solution *)));
		if (!list)
			return err_fail(err, DRAPE_E_NOMEM, "out of memory");
		for (int32_t k = 0; k < n; k++) {
			openvdb::points::PointDataGrid::Ptr pg;
			for (auto &g : *grids)
				if (g->getName() ==
				    key("solution_", size_t(k), ""))
					pg = openvdb::gridPtrCast<
					    openvdb::points::PointDataGrid>(g);
			drape_status st =
			    pg ? read_solution(*pg, &list[k], path, err)
			       : err_fail_at(err, DRAPE_E_INPUT, path, 0, 0,
			                     "no PointDataGrid 'solution_%d'",
			                     int(k));
			if (st) {
				for (int32_t j = 0; j < k; j++)
					drape_solution_free(list[j]);
				free(list);
				return st;
			}
		}
		*out = list;
		*count = size_t(n);
		return DRAPE_OK;
	});
}
