// SPDX-License-Identifier: GPL-3.0-or-later
//
// vdb_forge - damages a Drape bake or solution in one chosen way, for the
// tests of the readers' validation (tests/cli/test_damaged.sh): a test of
// what a reader refuses needs files that are wrong in exactly one thing,
// which only OpenVDB itself can write.
//
//   vdb_forge IN.vdb OUT.vdb OP...
//     meta NAME TYPE VALUE   set file metadata (TYPE: int32 int64 double
//                            string)
//     drop-meta NAME         remove file metadata
//     grid-meta GRID NAME TYPE VALUE, drop-grid-meta GRID NAME
//                            the same for a grid's own metadata
//     drop-grid NAME         remove a grid
//     rename-grid OLD NEW
//     stretch-grid NAME      give a grid a non-uniform scale
//     drop-attr GRID ATTR    remove a point attribute
//     set-int GRID ATTR VALUE  set an int32 attribute of the first point
//     retype GRID TYPE       relabel a grid's type in its descriptor (the
//                            same length), as a bit error could
//     unseal                 write the file without a seal (no checksum)
//
// The output is sealed again (src/vdb_seal.h), so that each damage reaches
// the check behind the checksum that it is meant to test; only `unseal`
// leaves it without.  Exit status 0, or 1 with a message when the
// operation does not apply.
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointDataGrid.h>

#include "vdb_seal.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace openvdb;

static int fail(const std::string &why)
{
	std::fprintf(stderr, "vdb_forge: %s\n", why.c_str());
	return 1;
}

static GridBase::Ptr find(GridPtrVec &grids, const std::string &name)
{
	for (auto &g : grids)
		if (g->getName() == name)
			return g;
	return nullptr;
}

static int set_meta(MetaMap &meta, const std::string &name,
                    const std::string &type, const std::string &value)
{
	meta.removeMeta(name);
	if (type == "int32")
		meta.insertMeta(name, Int32Metadata(std::atoi(value.c_str())));
	else if (type == "int64")
		meta.insertMeta(name, Int64Metadata(std::atoll(value.c_str())));
	else if (type == "double")
		meta.insertMeta(
		    name, DoubleMetadata(std::strtod(value.c_str(), nullptr)));
	else if (type == "string")
		meta.insertMeta(name, StringMetadata(value));
	else
		return fail("unknown metadata type " + type);
	return 0;
}

static int set_int(GridPtrVec &grids, const std::string &grid,
                   const std::string &attr, int32_t value)
{
	auto pg = gridPtrCast<points::PointDataGrid>(find(grids, grid));
	if (!pg)
		return fail("no point grid " + grid);
	auto leaf = pg->tree().beginLeaf();
	if (!leaf || leaf->attributeSet().find(attr) ==
	                 points::AttributeSet::INVALID_POS)
		return fail("no attribute " + attr);
	points::AttributeWriteHandle<int32_t> h(leaf->attributeArray(attr));
	h.set(0, value);
	return 0;
}

// The file's bytes from OpenVDB, sealed unless asked not to, with the
// descriptor of grid `retype` relabelled `type`.
static int write_file(const char *path, const GridPtrVec &grids, MetaMap meta,
                      bool seal, const std::string &retype,
                      const std::string &type)
{
	meta.removeMeta(VDB_SEAL_CHECKSUM);
	meta.removeMeta(VDB_SEAL_GRIDS);
	if (seal) {
		std::vector<char> hold(17 * grids.size() + 1);
		vdb_seal_placeholder(hold.data(), int(grids.size()));
		meta.insertMeta(VDB_SEAL_GRIDS, StringMetadata(hold.data()));
		meta.insertMeta(VDB_SEAL_CHECKSUM, StringMetadata(std::string(
		                                       VDB_SEAL_DIGITS, '0')));
	}
	std::ostringstream os(std::ios_base::binary);
	io::Stream(os).write(grids, meta);
	std::string bytes = os.str();
	std::vector<std::string> names, types;
	for (const auto &g : grids) {
		names.push_back(g->getName());
		types.push_back(g->type());
		if (g->getName() != retype)
			continue;
		if (type.size() != g->type().size())
			return fail(
			    "retype needs a type name of the same length");
		// the descriptor: name, then the type right after it
		std::string head;
		for (const std::string &s : {names.back(), g->type()}) {
			const uint32_t n = uint32_t(s.size());
			head.append(reinterpret_cast<const char *>(&n), 4);
			head += s;
		}
		const size_t at = bytes.find(head);
		if (at == std::string::npos)
			return fail("no descriptor of " + retype);
		bytes.replace(at + 8 + names.back().size(), type.size(), type);
		types.back() = type;
	}
	if (seal) {
		std::vector<const char *> n, t;
		for (size_t k = 0; k < names.size(); k++) {
			n.push_back(names[k].c_str());
			t.push_back(types[k].c_str());
		}
		drape_error e;
		if (vdb_seal(reinterpret_cast<unsigned char *>(&bytes[0]),
		             bytes.size(), n.data(), t.data(), int(n.size()),
		             &e))
			return fail(e.message);
	}
	std::ofstream out(path, std::ios_base::binary);
	out.write(bytes.data(), std::streamsize(bytes.size()));
	return out.good() ? 0 : fail(std::string("cannot write ") + path);
}

int main(int argc, char **argv)
{
	if (argc < 4)
		return fail("usage: vdb_forge IN.vdb OUT.vdb OP...");
	initialize();
	io::File in(argv[1]);
	in.open(false);
	GridPtrVec grids = *in.getGrids();
	MetaMap::Ptr meta = in.getMetadata();
	in.close();
	bool seal = true;
	std::string retype, retype_to;
	for (int i = 3; i < argc;) {
		std::string op = argv[i];
		auto arg = [&](int k) -> std::string {
			return i + k < argc ? argv[i + k] : "";
		};
		int rc = 0;
		if (op == "meta" && i + 3 < argc) {
			rc = set_meta(*meta, arg(1), arg(2), arg(3));
			i += 4;
		} else if (op == "drop-meta") {
			meta->removeMeta(arg(1));
			i += 2;
		} else if ((op == "grid-meta" && i + 4 < argc) ||
		           op == "drop-grid-meta") {
			auto g = find(grids, arg(1));
			if (!g)
				return fail("no grid " + arg(1));
			if (op == "grid-meta") {
				rc = set_meta(*g, arg(2), arg(3), arg(4));
				i += 5;
			} else {
				g->removeMeta(arg(2));
				i += 3;
			}
		} else if (op == "drop-grid") {
			auto g = find(grids, arg(1));
			if (!g)
				return fail("no grid " + arg(1));
			for (auto it = grids.begin(); it != grids.end(); ++it)
				if (*it == g) {
					grids.erase(it);
					break;
				}
			i += 2;
		} else if (op == "rename-grid") {
			auto g = find(grids, arg(1));
			if (!g)
				return fail("no grid " + arg(1));
			g->setName(arg(2));
			i += 3;
		} else if (op == "stretch-grid") {
			auto g = find(grids, arg(1));
			if (!g)
				return fail("no grid " + arg(1));
			g->transform().preScale(Vec3d(1, 2, 1));
			i += 2;
		} else if (op == "drop-attr") {
			auto pg = gridPtrCast<points::PointDataGrid>(
			    find(grids, arg(1)));
			if (!pg)
				return fail("no point grid " + arg(1));
			points::dropAttribute(pg->tree(), arg(2));
			i += 3;
		} else if (op == "set-int") {
			rc = set_int(grids, arg(1), arg(2),
			             std::atoi(arg(3).c_str()));
			i += 4;
		} else if (op == "retype" && i + 2 < argc) {
			retype = arg(1);
			retype_to = arg(2);
			i += 3;
		} else if (op == "unseal") {
			seal = false;
			i += 1;
		} else {
			return fail("unknown operation " + op);
		}
		if (rc)
			return rc;
	}
	return write_file(argv[2], grids, *meta, seal, retype, retype_to);
}
