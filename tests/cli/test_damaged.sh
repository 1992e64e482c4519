# SPDX-License-Identifier: GPL-3.0-or-later
# The bake and solution readers on damaged files: each validation branch
# of vdb/vdb_file.cpp has a file wrong in exactly that one thing (written
# by tests/vdb_forge with OpenVDB itself), and each is refused with exit 2
# and its own message naming the file.
set -eu
. "${srcdir:-.}/tests/tap.sh"
FORGE=${DRAPE_BUILD:?}/tests/vdb_forge

"$MKMESH" plane 4 "$tmp/plane.obj"
"$DRAPE" bake -q -r 32 --points 800 "$tmp/plane.obj" -o "$tmp/plane.vdb"
echo 'drape { texture drag <0.5, 0.5, 0>, <0.55, 0.5, 0> }' >"$tmp/e.drape"
"$DRAPE" solve -q "$tmp/plane.vdb" "$tmp/e.drape" -o "$tmp/sol.vdb"
levels=$("$DRAPE" info --json "$tmp/plane.vdb" | sed 's/.*"levels":\[//' | grep -o '"level":' | wc -l)
last=$((levels - 1))

# refused NAME TEXT OP...: the bake damaged by OP is refused by drape info
# with TEXT, naming the file
refused() {
	what=$1 text=$2
	shift 2
	"$FORGE" "$tmp/plane.vdb" "$tmp/$what.vdb" "$@" || return 1
	run "$DRAPE" info "$tmp/$what.vdb"
	[ "$rc" -eq 2 ] || { echo "exit status $rc"; cat "$tmp/out" "$tmp/err"; return 1; }
	has_text "$tmp/err" "$what.vdb: $text"
}
check "a bake without drape_format is not a Drape bake" \
	refused noformat "not a Drape bake (no drape_format metadata)" drop-meta drape_format
check "a solution given as a bake is named as one" \
	refused kind "this is a solution (from drape solve), not a bake" meta drape_kind string solution
check "a bake of another format asks for a new bake" \
	refused format "bake format 99, this drape reads 1 to 2; bake again" meta drape_format int32 99
check "a bake without r0 has incomplete metadata" \
	refused nor0 "incomplete or bad Drape metadata" drop-meta r0
check "a bake of 0 levels has bad metadata" \
	refused nolevels "incomplete or bad Drape metadata" meta levels int32 0
check "a bake of -1 meshes has bad metadata" \
	refused meshes "incomplete or bad Drape metadata" meta mesh_count int32 -1
# the numbers later steps divide by or loop on (r0 0 spun the solver's
# neighbour search; NaN bounds and a mesh count of 1000 were accepted)
check "a bake whose r0 is 0 is refused as damaged" \
	refused r0zero "bad Drape metadata (resolution" meta r0 double 0
check "a bake whose band is NaN is refused as damaged" \
	refused bandnan "bad Drape metadata (resolution" meta band double nan
check "a bake whose r0 does not fit rM and the levels is refused" \
	refused r0off "bad Drape metadata (resolution" meta r0 double 1000
check "a bake counting 1000 objects it does not name is refused" \
	refused phantom "the metadata counts 1000 objects but names only 1" meta mesh_count int32 1000
check "level sizes that shrink are refused" \
	refused shrink "bad level sizes in the metadata" meta level_${last}_points int64 1
check "a bake without its band grid is refused" \
	refused nogrid "no MaskGrid named 'band' (nor a Vec3SGrid named 'closest_point')" drop-grid band
check "a band without its packed closest points is refused" \
	refused nopacked "'band' lacks its metadata 'closest_point' of type drape_packed_offsets" drop-grid-meta band closest_point
check "packed closest points of another type are refused" \
	refused packedtype "'band' lacks its metadata 'closest_point' of type drape_packed_offsets" grid-meta band closest_point string x
check "a bake without its deformation points is refused" \
	refused nopoints "no PointDataGrid named 'deformation_points'" drop-grid deformation_points
check "a band grid under a non-uniform scale is refused" \
	refused stretched "'band' must have a uniform linear transform" stretch-grid band
check "more points in the metadata than in the grid is refused" \
	refused count "'deformation_points' holds" meta level_${last}_points int64 100000
check "points without their normals are refused" \
	refused non "'deformation_points' lacks the attribute 'N'" drop-attr deformation_points N
check "a negative point id is refused" \
	refused badid "bad point id -5" set-int deformation_points id -5
check "a point on a level that cannot hold its id is refused" \
	refused badlevel "point 0 has level 7, inconsistent with the level sizes" set-int deformation_points level 7

# the seal, before OpenVDB sees a byte: one flipped bit and a cut file were
# read by OpenVDB (aborts inside it, gigabytes allocated, or silently other
# answers)
flipped() {
	size=$(wc -c <"$tmp/plane.vdb")
	for at in 60 $((size / 3)) $((size - 5)); do
		cp "$tmp/plane.vdb" "$tmp/flip.vdb"
		byte=$(od -An -tu1 -j "$at" -N1 "$tmp/flip.vdb" | tr -d ' ')
		printf "\\$(printf %o $((byte ^ 4)))" |
			dd of="$tmp/flip.vdb" bs=1 seek="$at" conv=notrunc 2>/dev/null
		cmp -s "$tmp/plane.vdb" "$tmp/flip.vdb" && { echo "byte $at not changed"; return 1; }
		run "$DRAPE" info "$tmp/flip.vdb"
		[ "$rc" -eq 2 ] && has_text "$tmp/err" "flip.vdb: the file is damaged" || return 1
	done
}
check "a bake with one flipped bit anywhere is refused as damaged" flipped
cut_short() {
	for keep in 100 $(($(wc -c <"$tmp/plane.vdb") / 2)); do
		head -c "$keep" "$tmp/plane.vdb" >"$tmp/cut.vdb"
		run "$DRAPE" info "$tmp/cut.vdb"
		[ "$rc" -eq 2 ] && has_text "$tmp/err" "cut.vdb: the file is damaged" || return 1
	done
}
check "a bake cut short is refused as damaged" cut_short
check "a bake without its seal names drape bake to write it again" \
	refused unsealed "no Drape checksum: the file was written by an older drape or rewritten by another program; write it again with drape bake" unseal
check "a grid relabelled as another type is refused by name before it is read" \
	refused bool "grid 'band' is of type Tree_bool_5_4_3, not Tree_mask_5_4_3" retype band Tree_bool_5_4_3
check "a grid a bake has no place for is refused" \
	refused extra "a grid named 'closest' has no place in a Drape bake" rename-grid band closest

# solution_refused NAME TEXT OP...: likewise for the solution, read by
# drape remap
solution_refused() {
	what=$1 text=$2
	shift 2
	"$FORGE" "$tmp/sol.vdb" "$tmp/$what.vdb" "$@" || return 1
	run sh -c "echo '0.5 0.5 0' | '$DRAPE' remap '$tmp/plane.vdb' '$tmp/$what.vdb'"
	[ "$rc" -eq 2 ] || { echo "exit status $rc"; cat "$tmp/out" "$tmp/err"; return 1; }
	has_text "$tmp/err" "$what.vdb: $text"
}
# (the seed case below also names the seed it found)
check "a solution file without drape_kind is not a solution" \
	solution_refused snokind "not a Drape solution (from 'drape solve')" drop-meta drape_kind
check "a solution file claiming more solutions than it holds is refused" \
	solution_refused smissing "no PointDataGrid 'solution_1'" meta solutions int32 2
check "a solution without its rM is refused" \
	solution_refused snorm "'solution_0' lacks the solution metadata" drop-grid-meta solution_0 rM
check "a solution claiming more bake points than it holds is refused" \
	solution_refused sbig "'solution_0' lacks the solution metadata" grid-meta solution_0 bake_points int64 99999999
check "a solution without its rotations is refused" \
	solution_refused snorient "'solution_0' lacks the attribute 'orient'" drop-attr solution_0 orient
check "a solution cut short is refused as damaged" \
	sh -c "head -c 2000 '$tmp/sol.vdb' >'$tmp/scut.vdb' && echo '0.5 0.5 0' | '$DRAPE' remap '$tmp/plane.vdb' '$tmp/scut.vdb' 2>&1 | grep -q 'scut.vdb: the file is damaged'"
check "a solution with a bad point id is refused" \
	solution_refused sbadid "bad point id -3" set-int solution_0 id -3
seed_named() {
	solution_refused sseed "the solution belongs to another bake" grid-meta solution_0 bake_seed int64 77 &&
		has_text "$tmp/err" "seed 77, bake " && has_text "$tmp/err" ", seed 1, and is "
}
check "a solution of another bake (its seed) is refused, naming both seeds" seed_named
# the same point count and seed, but another bake: the mesh moved by a
# thousandth (the solution records its bake's identity)
other_bake() {
	awk '$1 == "v" { printf "v %.6f %s %s\n", $2 + 0.001, $3, $4; next } { print }' \
		"$tmp/plane.obj" >"$tmp/moved.obj"
	"$DRAPE" bake -q -r 32 --points 800 "$tmp/moved.obj" -o "$tmp/moved.vdb" || return 1
	run sh -c "echo '0.5 0.5 0' | '$DRAPE' remap '$tmp/moved.vdb' '$tmp/sol.vdb'"
	[ "$rc" -eq 2 ] && has_text "$tmp/err" "the solution belongs to another bake" &&
		has_text "$tmp/err" "solve again on this bake"
}
check "a solution of another bake with the same point count and seed is refused" other_bake

# the forge itself changes only what it is asked to: an empty operation
# list gives a file that reads as the original
untouched() {
	"$FORGE" "$tmp/plane.vdb" "$tmp/same.vdb" drop-meta no_such_key &&
		"$DRAPE" info "$tmp/plane.vdb" | sed 1d >"$tmp/a.txt" &&
		"$DRAPE" info "$tmp/same.vdb" | sed 1d >"$tmp/b.txt" &&
		diff "$tmp/a.txt" "$tmp/b.txt"
}
check "vdb_forge leaves a bake readable when it changes nothing that matters" untouched

done_testing
