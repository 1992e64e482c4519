# SPDX-License-Identifier: GPL-3.0-or-later
# drape remap and drape viz end to end.
set -eu
. "${srcdir:-.}/tests/tap.sh"

"$MKMESH" plane 4 "$tmp/plane.obj"
"$DRAPE" bake -q -r 64 --points 3000 "$tmp/plane.obj" -o "$tmp/plane.vdb"
cat >"$tmp/e.drape" <<'E'
drape { texture drag <0.5, 0.5, 0>, <0.55, 0.5, 0> region { <0.5, 0.5, 0>, 0.3 } }
E
"$DRAPE" solve -q "$tmp/plane.vdb" "$tmp/e.drape" -o "$tmp/sol.vdb"

printf '0.55 0.5 0\n\n# far from the edit:\n0.05 0.05 0\n' >"$tmp/in"
run sh -c "'$DRAPE' remap '$tmp/plane.vdb' '$tmp/sol.vdb' < '$tmp/in'"
check "remap maps the drag target back near its source" \
	sh -c "[ $rc -eq 0 ] && awk 'NR == 1 { d = (\$1 - 0.5)^2 + (\$2 - 0.5)^2 + \$3^2; print \"distance to the source\", sqrt(d); ok = NF == 3 && d < 0.01^2 } END { exit !ok }' '$tmp/out'"
check "remap copies blank and comment lines and keeps far points as they are" \
	sh -c "[ \$(wc -l < '$tmp/out') -eq 4 ] && sed -n 2p '$tmp/out' | grep -qx '' && sed -n 3p '$tmp/out' | grep -q '^# far' && sed -n 4p '$tmp/out' | grep -qx '0.0500000007 0.0500000007 0'"

run sh -c "echo '0.55 0.5 0' | '$DRAPE' remap --rotation '$tmp/plane.vdb' '$tmp/sol.vdb'"
check "--rotation adds a unit quaternion" \
	sh -c "[ $rc -eq 0 ] && awk '{ if (NF != 7) exit 1; n = \$4*\$4 + \$5*\$5 + \$6*\$6 + \$7*\$7; exit !(n > 0.999 && n < 1.001) }' '$tmp/out'"

printf '0.5 0.5 0\n0.5 0.5\n' >"$tmp/bad"
run sh -c "'$DRAPE' remap '$tmp/plane.vdb' '$tmp/sol.vdb' < '$tmp/bad'"
check "a malformed line exits 2 naming its line, after the good ones" \
	sh -c "[ $rc -eq 2 ] && grep -qF \"drape: <stdin>:2: expected three numbers 'x y z', got '0.5 0.5'\" '$tmp/err' && [ \$(wc -l < '$tmp/out') -eq 1 ]"

run "$DRAPE" remap "$tmp/plane.vdb" "$tmp/plane.vdb"
check "a bake given as the solution exits 2" sh -c "[ $rc -eq 2 ]"

"$MKMESH" sphere 16 "$tmp/sphere.obj"
"$DRAPE" bake -q -r 64 --points 2000 "$tmp/sphere.obj" -o "$tmp/sphere.vdb"
run sh -c "echo '1 0 0' | '$DRAPE' remap '$tmp/sphere.vdb' '$tmp/sol.vdb'"
check "a solution of another bake is refused" \
	sh -c "[ $rc -eq 2 ] && grep -q 'another bake' '$tmp/err'"

# "PNG WIDTHxHEIGHT" from a file's signature and IHDR chunk
png_info() {
	od -An -tu1 -N24 "$1" 2>/dev/null | tr -s ' \n' ' ' | awk '{
		if ($2 != 80 || $3 != 78 || $4 != 71) { print "not-png"; exit }
		printf "PNG %dx%d\n", $19 * 256 + $20, $23 * 256 + $24 }'
}

run "$DRAPE" viz "$tmp/plane.vdb" "$tmp/sol.vdb" --size 320x240 -o "$tmp/f.png"
info=$(png_info "$tmp/f.png")
check "viz writes a PNG of the asked size and counts its field lines" \
	sh -c "[ $rc -eq 0 ] && [ '$info' = 'PNG 320x240' ] && grep -q '^wrote .*f.png (320 x 240, [1-9][0-9]* field lines)' '$tmp/out'"

run "$DRAPE" viz "$tmp/plane.vdb" -o "$tmp/plain.png"
info=$(png_info "$tmp/plain.png")
check "viz without a solution draws the surfaces only, 960x720" \
	sh -c "[ $rc -eq 0 ] && grep -q '(960 x 720, 0 field lines)' '$tmp/out' && [ '$info' = 'PNG 960x720' ]"

run "$DRAPE" viz "$tmp/plane.vdb" "$tmp/sol.vdb" --camera 0.5,0.5,2,0.5,0.5,0 --up 0,1,0 -q -o "$tmp/top.png"
check "a chosen camera works, and -q prints nothing" \
	sh -c "[ $rc -eq 0 ] && [ ! -s '$tmp/out' ] && [ -s '$tmp/top.png' ]"

run "$DRAPE" viz "$tmp/plane.vdb" --camera 1,2,3 -o "$tmp/x.png"
check "a short --camera is a usage error" \
	sh -c "[ $rc -eq 1 ] && grep -q -- '--camera wants six numbers' '$tmp/err' && [ ! -e '$tmp/x.png' ]"
run "$DRAPE" viz "$tmp/plane.vdb" --camera 1,1,1,1,1,1 -o "$tmp/x.png"
check "a camera looking at itself exits 1 with a reason" \
	sh -c "[ $rc -ne 0 ] && grep -q 'same point' '$tmp/err' && [ ! -e '$tmp/x.png' ]"
run "$DRAPE" viz "$tmp/plane.vdb" -o "$tmp/nodir/x.png"
check "an unwritable output exits non-zero naming it" \
	sh -c "[ $rc -ne 0 ] && grep -q 'nodir' '$tmp/err'"

done_testing
