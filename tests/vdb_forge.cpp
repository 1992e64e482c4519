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
//
// Exit status 0, or 1 with a message when the operation does not apply.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointDataGrid.h>

#include <cstdio>
#include <cstdlib>
#include <string>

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
		} else {
			return fail("unknown operation " + op);
		}
		if (rc)
			return rc;
	}
	io::File out(argv[2]);
	out.write(grids, *meta);
	out.close();
	return 0;
}
