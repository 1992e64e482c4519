# SPDX-License-Identifier: GPL-3.0-or-later
# drape mesh2pov: a mesh as POV-Ray's mesh2, the geometry the bake reads.
set -eu
. "${srcdir:-.}/tests/tap.sh"

"$MKMESH" box 2 "$tmp/box.stl"
run "$DRAPE" mesh2pov "$tmp/box.stl"
check "a mesh becomes one #declare'd mesh2 named after the file" \
	sh -c "[ $rc -eq 0 ] && grep -qx '#declare box_mesh = mesh2 {' '$tmp/out'"
# 2x2 quads per face: 6 * 8 triangles; STL repeats vertices (3 per triangle)
check "every triangle is kept, with normals and indices for each" \
	sh -c "grep -qx '  vertex_vectors { 144,' '$tmp/out' && grep -qx '  face_indices { 48,' '$tmp/out' &&
	       grep -qx '  normal_vectors { 144,' '$tmp/out' && grep -qx '  normal_indices { 48,' '$tmp/out'"
# a cube's corners keep each face's own normal at 30 degrees: only axis
# normals; smooth (180) normals point out of the corners
check "box edges stay sharp at the default crease angle" \
	sh -c "sed -n '/normal_vectors/,/}/p' '$tmp/out' | grep '<' | grep -v -e '<0, 0, -1>' -e '<0, 0, 1>' -e '<0, -1, 0>' -e '<0, 1, 0>' -e '<-1, 0, 0>' -e '<1, 0, 0>' | grep -c . | grep -qx 0"
run "$DRAPE" mesh2pov --crease 180 --name Cube "$tmp/box.stl"
check "--crease 180 smooths the corners, --name names the mesh" \
	sh -c "[ $rc -eq 0 ] && grep -qx '#declare Cube = mesh2 {' '$tmp/out' && grep -q '<-0.577350269, -0.577350269, -0.577350269>' '$tmp/out'"
run "$DRAPE" mesh2pov --name 9lives "$tmp/box.stl"
check "a name that is no POV-Ray identifier is refused" \
	sh -c "[ $rc -eq 2 ] && grep -q 'not a POV-Ray identifier' '$tmp/err' && [ ! -s '$tmp/out' ]"
printf 'v 0 0 0\nv 1 0 0\nf 1 2 3\n' >"$tmp/bad.obj"
run "$DRAPE" mesh2pov "$tmp/bad.obj"
check "a broken mesh names its file and line and writes nothing" \
	sh -c "[ $rc -eq 2 ] && grep -q 'bad.obj:3' '$tmp/err' && [ ! -s '$tmp/out' ]"
run "$DRAPE" mesh2pov --crease 200 "$tmp/box.stl"
check "a crease angle outside 0..180 is a usage error" sh -c "[ $rc -eq 1 ]"

done_testing
