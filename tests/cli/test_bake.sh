# SPDX-License-Identifier: GPL-3.0-or-later
# drape bake and drape info end to end: real files in, errors out.
set -eu
. "${srcdir:-.}/tests/tap.sh"

"$MKMESH" corner 6 "$tmp/corner.obj"
"$MKMESH" sphere 10 "$tmp/sphere.stl"
"$MKMESH" box 2 "$tmp/box.ply"
"$MKMESH" plane 2 "$tmp/plane.off"

run "$DRAPE" bake -q -r 48 --points 2000 "$tmp/corner.obj" "$tmp/sphere.stl" \
	"$tmp/box.ply" "$tmp/plane.off" -o "$tmp/scene.vdb"
check "bake of four formats exits 0 and writes the file" \
	sh -c "[ $rc -eq 0 ] && [ -s '$tmp/scene.vdb' ]"
check "no temporary file is left beside it" \
	sh -c "! ls '$tmp' | grep -q 'tmp'"

run "$DRAPE" info "$tmp/scene.vdb"
check "info shows levels, voxels and all four meshes" \
	sh -c "[ $rc -eq 0 ] && grep -q 'active voxels' '$tmp/out' && grep -q '^  level ' '$tmp/out' && grep -q '  3  .*plane.off' '$tmp/out' && grep -q 'checksum' '$tmp/out'"

run "$DRAPE" info --json "$tmp/scene.vdb"
check "info --json is one object with the level table" \
	sh -c "[ $rc -eq 0 ] && [ \$(wc -l < '$tmp/out') -eq 1 ] && grep -q '^{\"file\":' '$tmp/out' && grep -q '\"levels\":\[{\"level\":0' '$tmp/out' && grep -q '\"min_distance\":' '$tmp/out'"

if command -v vdb_print >/dev/null 2>&1; then
	run vdb_print -l "$tmp/scene.vdb"
	check "vdb_print opens it and shows both grids and the attributes" \
		sh -c "[ $rc -eq 0 ] && grep -q 'Name: band' '$tmp/out' && grep -q 'Type: Tree_mask_5_4_3' '$tmp/out' && grep -q 'closest_point: <binary data>' '$tmp/out' && grep -q 'Name: deformation_points' '$tmp/out' && grep -q 'drape_format: 2' '$tmp/out'"
else
	skip "vdb_print opens it and shows both grids and the attributes" "vdb_print is not installed (libopenvdb-tools, scripts/setup)"
fi

# drape export: the closest points as a standard float grid, which drape
# reads back to the same points within a hundredth of a voxel
run "$DRAPE" export "$tmp/scene.vdb" "$tmp/export.vdb"
check "export writes a bake more than twice the size" \
	sh -c "[ $rc -eq 0 ] && [ \$(wc -c < '$tmp/export.vdb') -gt \$((2 * \$(wc -c < '$tmp/scene.vdb'))) ]"
if command -v vdb_print >/dev/null 2>&1; then
	run vdb_print -l "$tmp/export.vdb"
	check "an exported bake holds a Vec3SGrid closest_point of world points" \
		sh -c "[ $rc -eq 0 ] && grep -q 'Name: closest_point' '$tmp/out' && grep -q 'Type: Tree_vec3s_5_4_3' '$tmp/out' && ! grep -q 'Name: band' '$tmp/out'"
else
	skip "an exported bake holds a Vec3SGrid closest_point of world points" "vdb_print is not installed (libopenvdb-tools, scripts/setup)"
fi
"$DRAPE" info --json "$tmp/scene.vdb" | sed 's/"file":"[^"]*","file_size":[0-9]*,//' >"$tmp/packed.json"
"$DRAPE" info --json "$tmp/export.vdb" | sed 's/"file":"[^"]*","file_size":[0-9]*,//' >"$tmp/exported.json"
check "drape reads an exported bake as the same bake" cmp "$tmp/packed.json" "$tmp/exported.json"
run "$DRAPE" export "$tmp/scene.vdb" "$tmp/scene.vdb"
check "export refuses to write over its input" sh -c "[ $rc -eq 1 ] && grep -q 'export' '$tmp/err'"
run "$DRAPE" export "$tmp/scene.vdb"
check "export without an output is a usage error" sh -c "[ $rc -eq 1 ] && grep -q 'give a bake and an output file' '$tmp/err'"

# Same inputs, same seed: same bytes, whatever the thread count.
"$DRAPE" bake -q -r 40 --points 1500 -j 1 "$tmp/corner.obj" -o "$tmp/j1.vdb"
"$DRAPE" bake -q -r 40 --points 1500 -j 2 "$tmp/corner.obj" -o "$tmp/j2.vdb"
check "1 and 2 threads give identical files" cmp "$tmp/j1.vdb" "$tmp/j2.vdb"

# Bad input: exit 2, a message naming the file (and line), no output file.
bad() { # NAME FILE EXPECTED-TEXT
	rm -f "$tmp/bad.vdb"
	run "$DRAPE" bake -q -r 16 "$2" -o "$tmp/bad.vdb"
	check "$1" sh -c "[ $rc -eq 2 ] && grep -qF -- \"$3\" '$tmp/err' && [ ! -e '$tmp/bad.vdb' ] && ! ls '$tmp' | grep -q 'bad.vdb.tmp'"
}
bad "missing file" "$tmp/none.obj" "drape: $tmp/none.obj: cannot open"
: >"$tmp/empty.obj"
bad "empty file" "$tmp/empty.obj" "$tmp/empty.obj: the file is empty"
echo "v 0 0 0" >"$tmp/mesh.xyz"
bad "unknown format" "$tmp/mesh.xyz" "unknown mesh format '.xyz'"
printf 'v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n' >"$tmp/inf.obj"
bad "infinite coordinate" "$tmp/inf.obj" "$tmp/inf.obj:3: vertex 3 has a NaN or infinite coordinate"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n' >"$tmp/range.obj"
bad "index out of range" "$tmp/range.obj" "$tmp/range.obj:4: face 1 refers to a vertex beyond"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n' >"$tmp/range.off"
bad "OFF index out of range" "$tmp/range.off" "$tmp/range.off:6:"
bad "a directory" "$tmp" "unknown mesh format"

# An existing output survives a failed bake.
cp "$tmp/j1.vdb" "$tmp/keep.vdb"
run "$DRAPE" bake -q -r 16 "$tmp/range.obj" -o "$tmp/keep.vdb"
check "a failed bake leaves the old output untouched" cmp "$tmp/j1.vdb" "$tmp/keep.vdb"

run "$DRAPE" info "$tmp/range.obj"
check "info on a non-vdb file exits 2 naming it" \
	sh -c "[ $rc -eq 2 ] && grep -q \"drape: $tmp/range.obj: \" '$tmp/err'"

# A real mesh from Debian's libcgal-demo, when installed.
data=/usr/share/doc/libcgal-dev/data.tar.gz
if [ -f "$data" ] && tar -xzf "$data" -C "$tmp" data/meshes/elephant.off 2>/dev/null; then
	run "$DRAPE" bake -q -r 64 --points 3000 "$tmp/data/meshes/elephant.off" -o "$tmp/elephant.vdb"
	check "the CGAL elephant bakes" sh -c "[ $rc -eq 0 ] && [ -s '$tmp/elephant.vdb' ]"
	run "$DRAPE" info --json "$tmp/elephant.vdb"
	check "the elephant's finest level holds about 3000 points" \
		sh -c "n=\$(sed 's/.*\"points\":\([0-9]*\),\"bounds_min.*/\1/' '$tmp/out'); [ \$n -gt 1500 ] && [ \$n -lt 6000 ]"
else
	echo "ok $((tap_n + 1)) # SKIP libcgal-demo not installed"
	tap_n=$((tap_n + 1))
fi

# a spacing larger than the surfaces leaves no point: refused, not a bake
# of nothing that only a later solve would refuse
run "$DRAPE" bake -q -r 32 --r0 1e9 "$tmp/corner.obj" -o "$tmp/nopoints.vdb"
check "--r0 larger than the surfaces is refused with exit 2, and nothing is written" \
	sh -c "[ $rc -eq 2 ] && grep -q 'no deformation points' '$tmp/err' && [ ! -e '$tmp/nopoints.vdb' ]"

# a resolution whose grid cannot fit in memory is refused before any work,
# with the estimate (a unit box at 16384: some 900 GB; skipped where the
# machine has that much)
"$MKMESH" box 2 "$tmp/unitbox.obj"
mem_kb=$(sed -n 's/^MemTotal: *\([0-9]*\) kB/\1/p' /proc/meminfo 2>/dev/null || echo 0)
if [ "${mem_kb:-0}" -gt 0 ] && [ "$mem_kb" -lt 500000000 ]; then
	run "$DRAPE" bake -q -r 16384 "$tmp/unitbox.obj" -o "$tmp/huge.vdb"
	check "a resolution that cannot fit in memory is refused up front, with the estimate" \
		sh -c "[ $rc -eq 2 ] && grep -q 'grid (.* voxels in the band) needs about' '$tmp/err' && [ ! -e '$tmp/huge.vdb' ]"
else
	skip "a resolution that cannot fit in memory is refused up front" "this machine has $mem_kb kB"
fi
# 11.4 M points take 190 M candidates, about 21 GB while the hierarchy is
# sampled (3 M points peaked at 5.5 GB): past 0.8 of a machine of up to 25.6 GB
if [ "${mem_kb:-0}" -gt 0 ] && [ "$mem_kb" -lt 25000000 ]; then
	run "$DRAPE" bake -q -r 64 --points 11400000 "$tmp/unitbox.obj" -o "$tmp/huge.vdb"
	check "a point count whose sampling cannot fit in memory is refused up front, with the estimate" \
		sh -c "[ $rc -eq 2 ] && grep -q 'sampling the points (.* candidates for about .* points) needs about' '$tmp/err' && [ ! -e '$tmp/huge.vdb' ]"
else
	skip "a point count that cannot fit in memory is refused up front" "this machine has $mem_kb kB"
fi

done_testing
