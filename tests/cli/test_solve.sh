# SPDX-License-Identifier: GPL-3.0-or-later
# drape solve end to end, and the errors bad edits get.
set -eu
. "${srcdir:-.}/tests/tap.sh"

"$MKMESH" plane 4 "$tmp/plane.obj"
"$DRAPE" bake -q -r 64 --points 3000 "$tmp/plane.obj" -o "$tmp/plane.vdb"

cat >"$tmp/ok.drape" <<'E'
drape {
  texture
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
drape { shadow light 2 pin <0.2, 0.2, 0> drag <0.7, 0.7, 0>, <0.7, 0.8, 0> }
E
run "$DRAPE" solve "$tmp/plane.vdb" "$tmp/ok.drape" -o "$tmp/sol.vdb"
check "solve exits 0 and reports both blocks" \
	sh -c "[ $rc -eq 0 ] && grep -q '^block 0 (line 1)' '$tmp/out' && grep -q '^block 1 (line 5)' '$tmp/out' && grep -q 'constraint error' '$tmp/out' && grep -q 'foldovers' '$tmp/out' && [ -s '$tmp/sol.vdb' ]"

if command -v vdb_print >/dev/null 2>&1; then
	run vdb_print -l "$tmp/sol.vdb"
	check "the solution opens in vdb_print, one point grid per block" \
		sh -c "[ $rc -eq 0 ] && grep -q 'Name: solution_0' '$tmp/out' && grep -q 'Name: solution_1' '$tmp/out' && grep -q 'drape_kind: solution' '$tmp/out'"
else
	skip "the solution opens in vdb_print, one point grid per block" "vdb_print is not installed (libopenvdb-tools, scripts/setup)"
fi

run "$DRAPE" solve --json --block 1 "$tmp/plane.vdb" "$tmp/ok.drape" -o "$tmp/sol1.vdb"
check "--json --block 1 prints one object for block 1" \
	sh -c "[ $rc -eq 0 ] && [ \$(wc -l < '$tmp/out') -eq 1 ] && grep -q '^{\"block\":1,' '$tmp/out' && grep -q '\"history\":\[' '$tmp/out'"

# a drag in a region, half the way to its edge: the region's flow, its
# fold report, and the map's answer at the target (drape remap reads the
# solution's own sigma)
cat >"$tmp/region.drape" <<'E'
drape { shadow drag <0.4, 0.5, 0>, <0.6, 0.5, 0> region { <0.4, 0.5, 0>, 0.4 } }
E
run "$DRAPE" solve "$tmp/plane.vdb" "$tmp/region.drape" -o "$tmp/region.vdb"
check "a block with a region is carried by its flow; the report says where the handle lands and that nothing folds" \
	sh -c "[ $rc -eq 0 ] && grep -q \"region's flow, [0-9]* steps\" '$tmp/out' && grep -q '^  folded area        0 of [0-9]* samples' '$tmp/out' && grep -q '^  handles (map)' '$tmp/out' && grep -q '^  area change' '$tmp/out' && grep -q '^  map weight' '$tmp/out'"
run "$DRAPE" solve --json "$tmp/plane.vdb" "$tmp/region.drape" -o "$tmp/region.vdb"
check "--json carries the fold report" \
	sh -c "[ $rc -eq 0 ] && grep -q '\"folded_samples\":0,' '$tmp/out' && grep -q '\"flow_steps\":[1-9]' '$tmp/out' && grep -q '\"handle_error_max\":' '$tmp/out'"
voxel=$("$DRAPE" info "$tmp/plane.vdb" | sed -n 's/.*voxel \([0-9.e-]*\),.*/\1/p')
run sh -c "echo '0.6 0.5 0' | '$DRAPE' remap '$tmp/plane.vdb' '$tmp/region.vdb'"
check "the map at the drag's target answers its source within a voxel ($voxel)" \
	sh -c "[ $rc -eq 0 ] && awk -v v='$voxel' '{ d = sqrt((\$1 - 0.4)^2 + (\$2 - 0.5)^2 + \$3^2); print \"# \" d / v \" voxels\"; exit !(d <= v) }' '$tmp/out'"

"$DRAPE" solve -q -j 1 "$tmp/plane.vdb" "$tmp/ok.drape" -o "$tmp/t1.vdb"
"$DRAPE" solve -q -j 2 "$tmp/plane.vdb" "$tmp/ok.drape" -o "$tmp/t2.vdb"
check "1 and 2 threads write identical solutions" cmp "$tmp/t1.vdb" "$tmp/t2.vdb"

bad() { # NAME TEXT EXPECTED
	printf '%s\n' "$2" >"$tmp/bad.drape"
	rm -f "$tmp/bad.vdb"
	run "$DRAPE" solve -q "$tmp/plane.vdb" "$tmp/bad.drape" -o "$tmp/bad.vdb"
	check "$1" sh -c "[ $rc -eq 2 ] && grep -qF -- \"$3\" '$tmp/err' && [ ! -e '$tmp/bad.vdb' ]"
}
bad "a parse error names file, line and column" \
	"drape {
  texture
  drag <0.5, 0.5>, <0.6, 0.5, 0>
}" "$tmp/bad.drape:3:17: expected ',' between vector components"
bad "a constraint off every surface names its line" \
	"drape { texture
  drag <0.5, 0.5, 0.7>, <0.6, 0.5, 0> }" "$tmp/bad.drape:2:3: the drag's source <0.5, 0.5, 0.7> is farther than 3 voxels from any surface"
bad "one point dragged to two places" \
	"drape { texture
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
  drag <0.5, 0.5, 0>, <0.4, 0.5, 0> }" "$tmp/bad.drape:3:3: the same point is dragged to two places (also at line 2)"
bad "two drags of a region's flow whose paths cross name both lines" \
	"drape { texture
  region { <0.5, 0.5, 0>, 0.4 }
  drag <0.4, 0.5, 0>, <0.6, 0.5, 0>
  drag <0.6, 0.5, 0>, <0.4, 0.5, 0> }" "$tmp/bad.drape:4:3: the region's flow: this handle meets the one at line 3 on their way (their paths cross)"
bad "a pin and a drag on one point" \
	"drape { texture
  pin <0.5, 0.5, 0>
  drag <0.5, 0.5, 0>, <0.4, 0.5, 0> }" "$tmp/bad.drape:3:3: this drag moves a point that the pin at line 2 holds in place"
bad "a region with no point" \
	"drape { texture drag <0.5, 0.5, 0>, <0.52, 0.5, 0>
  region { <0.5, 0.5, 0>, 0.000001 } }" "$tmp/bad.drape:2:3: the region contains no deformation point"
bad "a drag that starts outside its region" \
	"drape { texture drag <0.9, 0.9, 0>, <0.8, 0.9, 0>
  region { <0.2, 0.2, 0>, 0.2 } }" "$tmp/bad.drape:1:17: this drag starts outside the region given at line 2"

# many drags: identical ones merged into one constraint (the solve does
# not grow with them), too many refused at the line that passes the limit
awk 'BEGIN { print "drape { texture"; for (i = 0; i < 20000; i++) print "  drag <0.5, 0.5, 0>, <0.55, 0.5, 0>"; print "}" }' >"$tmp/same.drape"
run "$DRAPE" solve "$tmp/plane.vdb" "$tmp/same.drape" -o "$tmp/same.vdb"
check "20000 identical drags are one constraint" \
	sh -c "[ $rc -eq 0 ] && grep -q ' 1 constraints' '$tmp/out'"
awk 'BEGIN { print "drape { texture"; for (i = 0; i < 65537; i++) printf "  drag <0.5, 0.5, 0>, <0.%d, 0.5, 0>\n", 50001 + i; print "}" }' >"$tmp/many.drape"
run "$DRAPE" solve "$tmp/plane.vdb" "$tmp/many.drape" -o "$tmp/many.vdb"
check "more than 65536 drags in one block are refused at the line of the next" \
	sh -c "[ $rc -eq 2 ] && grep -qF 'many.drape:65538:3: more than 65536 drags and pins in one block' '$tmp/err'"
awk 'BEGIN { for (i = 0; i < 257; i++) print "drape { texture drag <0.5, 0.5, 0>, <0.55, 0.5, 0> }" }' >"$tmp/blocks.drape"
run "$DRAPE" solve "$tmp/plane.vdb" "$tmp/blocks.drape" -o "$tmp/blocks.vdb"
check "more than 256 blocks in one file are refused at the next" \
	sh -c "[ $rc -eq 2 ] && grep -qF 'blocks.drape:257:1: more than 256 drape blocks in one file' '$tmp/err'"

run "$DRAPE" solve "$tmp/plane.vdb" "$tmp/none.drape" -o "$tmp/x.vdb"
check "a missing edits file exits 2 naming it" \
	sh -c "[ $rc -eq 2 ] && grep -q \"drape: $tmp/none.drape: cannot open\" '$tmp/err'"
run "$DRAPE" info "$tmp/sol.vdb"
check "info on a solution says it is not a bake" \
	sh -c "[ $rc -eq 2 ] && grep -q 'this is a solution (from drape solve), not a bake' '$tmp/err'"
run "$DRAPE" solve "$tmp/ok.drape" "$tmp/ok.drape" -o "$tmp/x.vdb"
check "an edits file given as the bake exits 2" sh -c "[ $rc -eq 2 ]"

done_testing
