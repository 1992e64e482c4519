# SPDX-License-Identifier: GPL-3.0-or-later
# Scene bakes: `drape bake SCENE.pov` samples POV-Ray's own shapes (planes,
# primitives, CSG) through povray-drape, as accurately as the analytic
# surfaces; a drape { } block without a bake bakes the scene itself into a
# cache keyed by what the bake depends on; the errors name the file and
# line.  POV-Ray's own sample scenes bake too.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

export DRAPE_POVRAY="$POVRAY_DRAPE"
head() { # NAME: a scene's camera and light, then stdin
	{ echo '#version 3.7;'
	  echo 'global_settings { assumed_gamma 1.0 }'
	  echo 'camera { location <0, 4, -6> look_at <0, 0.5, 0.5> angle 50 }'
	  echo 'light_source { <-2, 6, -2> color rgb 1 }'
	  cat; } >"$tmp/$1.pov"
}

# ---- accuracy on POV-Ray's shapes, against the exact closest points ----
head sphere <<'EOF'
sphere { <0.3, 0.2, 0.1>, 1 pigment { rgb 1 } }
EOF
head box <<'EOF'
box { <-1, -0.5, -0.25>, <1, 0.5, 0.25> pigment { rgb 1 } }
EOF
# accurate SHAPE-ARGS...: 99 % of active voxels within 0.1 voxel of the
# exact closest point, all within half a voxel
accurate() {
	set -- $("$GRID_CHECK" "$@")
	echo "$1 active voxels, $2 within 0.1 voxel, worst $3 voxel"
	awk -v n="$1" -v f="$2" -v w="$3" 'BEGIN { exit !(n > 1000 && f >= 0.99 && w <= 0.5) }'
}
run "$DRAPE" bake -q -r 64 "$tmp/sphere.pov" -o "$tmp/sphere.vdb"
check "a POV-Ray sphere bakes to its exact closest points" \
	accurate "$tmp/sphere.vdb" sphere 0.3 0.2 0.1 1
run "$DRAPE" bake -q -r 64 "$tmp/box.pov" -o "$tmp/box.vdb"
check "a POV-Ray box bakes to its exact closest points, edges and corners too" \
	accurate "$tmp/box.vdb" box -1 -0.5 -0.25 1 0.5 0.25

# a union of eight balls: POV-Ray splits it into eight parts, which the
# bake's rays meet through POV-Ray's bounding box tree of them
balls="-1.8 0.3 0 0.4  -1.3 -0.4 0.5 0.3  -0.6 0.2 -0.3 0.35  0 -0.3 0.4 0.3
	0.6 0.4 0 0.4  1.2 -0.2 -0.4 0.3  1.8 0.3 0.4 0.35  0.3 0.9 0.5 0.25"
echo "$balls" | awk '{ for (i = 1; i <= NF; i += 4) printf "sphere { <%s, %s, %s>, %s }\n", $i, $(i+1), $(i+2), $(i+3) }' |
	{ echo 'union {'; cat; echo 'pigment { rgb 1 } }'; } | head balls
sed 's/^union {/merge {/' "$tmp/balls.pov" >"$tmp/merged.pov"
run "$DRAPE" bake -q -r 96 "$tmp/balls.pov" -o "$tmp/balls.vdb"
run "$DRAPE" bake -q -r 96 "$tmp/merged.pov" -o "$tmp/merged.vdb"
# shellcheck disable=SC2086
check "a union of eight balls (eight parts, met through a bounding tree) bakes to their exact closest points" \
	accurate "$tmp/balls.vdb" sphere $balls
# ... every ball of it: as many active voxels as the same balls merged
# (one part, no tree)
every_ball() {
	# shellcheck disable=SC2086
	set -- $("$GRID_CHECK" "$tmp/balls.vdb" sphere $balls) $("$GRID_CHECK" "$tmp/merged.vdb" sphere $balls)
	echo "the union: $1 active voxels; merged: $4"
	[ "$1" -eq "$4" ]
}
check "... every one of them: as many active voxels as the balls merged into one part" every_ball
run "$DRAPE" bake -q -r 48 -j 1 "$tmp/box.pov" -o "$tmp/box1.vdb"
run "$DRAPE" bake -q -r 48 -j 2 "$tmp/box.pov" -o "$tmp/box2.vdb"
check "one and two threads bake the same bytes" cmp "$tmp/box1.vdb" "$tmp/box2.vdb"

# ---- surfaces hidden inside other objects are left out ----------------
# samples BAKE OBJECT: the bake's surface samples of that object
samples() {
	"$DRAPE" info "$1" | sed -n "s/.* $2 (.*  \([0-9]*\) surface samples.*/\1/p"
}
head sunk <<'EOF'
#declare Floor = plane { y, 0 pigment { rgb 1 } }
#declare Ball = sphere { <0, -0.35, 0>, 0.6 pigment { rgb <0.4, 0.6, 1> } }
object { Floor }
object { Ball }
EOF
head ball <<'EOF'
#declare Ball = sphere { <0, -0.35, 0>, 0.6 pigment { rgb <0.4, 0.6, 1> } }
object { Ball }
EOF
run "$DRAPE" bake -q -r 96 --box -1,-1,-1,1,1,1 --only Ball "$tmp/sunk.pov" -o "$tmp/sunk.vdb"
run "$DRAPE" bake -q -r 96 --box -1,-1,-1,1,1,1 "$tmp/ball.pov" -o "$tmp/ball.vdb"
under_the_floor_hidden() {
	cut=$(samples "$tmp/sunk.vdb" Ball) whole=$(samples "$tmp/ball.vdb" Ball)
	# the cap above the floor: 2 pi r h of the sphere's 4 pi r^2, 21 %
	echo "the ball sunk into the floor: $cut surface samples, alone: $whole"
	awk -v c="$cut" -v w="$whole" 'BEGIN { exit !(w > 1000 && c > 0.18 * w && c < 0.24 * w) }'
}
check "a ball sunk into a floor bakes only above it: the part under the floor is hidden" \
	under_the_floor_hidden

# ---- a floor thinner than two voxels: a warning that says what to do ----
head thin <<'EOF'
#declare Floor = box { <-2, -0.03, -2>, <2, 0, 2> pigment { rgb 1 } }
#declare Ball = sphere { <0, 0.5, 0>, 0.5 pigment { rgb 1 } }
object { Floor }
object { Ball }
EOF
sed 's/-0.03, -2/-0.3, -2/' "$tmp/thin.pov" >"$tmp/thick.pov"
# the box of the bake is 4.8 across: at resolution 128 a voxel of 0.0375,
# two of them 0.075, more than the floor's 0.03
run "$DRAPE" bake -r 128 "$tmp/thin.pov" -o "$tmp/thin.vdb"
thin_warns() {
	[ "$rc" = 0 ] && [ -f "$tmp/thin.vdb" ] || { cat "$tmp/err"; return 1; }
	grep "warning" "$tmp/out" "$tmp/err" || return 1
	grep -q "drape: warning: Floor (box, thin.pov:7) has sides closer than two voxels (0.03 apart, typically; the voxel 0.0375) over 99 % of its surface: a thin wall or a narrow gap, whose two sides an edit there mixes; bake it at resolution 352 or more" "$tmp/out" "$tmp/err" &&
		! grep -q "Ball.*closer than two voxels" "$tmp/out" "$tmp/err"
}
check "a floor box thinner than two voxels bakes with a warning naming it, its thickness and the resolution it needs" thin_warns
run "$DRAPE" bake -r 352 "$tmp/thin.pov" -o "$tmp/thin352.vdb"
check "... at that resolution, no warning" sh -c "[ $rc = 0 ] && ! grep -q 'closer than two voxels' '$tmp/out' '$tmp/err'"
run "$DRAPE" bake -r 128 "$tmp/thick.pov" -o "$tmp/thick.vdb"
check "a floor ten times thicker, no warning" sh -c "[ $rc = 0 ] && ! grep -q 'closer than two voxels' '$tmp/out' '$tmp/err'"
head room <<'EOF'
box { <-8, -1, -8>, <8, 8, 8> pigment { rgb 1 } }
sphere { <0, 0.6, 2>, 1.2 pigment { rgbf <1, 1, 1, 0.9> } interior { ior 1.5 } }
#declare Ball = sphere { <-1, 0.5, 0>, 0.5 pigment { rgb 1 } }
#declare Cube = box { <-0.2, 0.4, 1.8>, <0.2, 0.8, 2.2> pigment { rgb 1 } }
object { Ball }
object { Cube }
EOF
head open <<'EOF'
#declare Ball = sphere { <-1, 0.5, 0>, 0.5 pigment { rgb 1 } }
#declare Cube = box { <-0.2, 0.4, 1.8>, <0.2, 0.8, 2.2> pigment { rgb 1 } }
object { Ball }
object { Cube }
EOF
run "$DRAPE" bake -q -r 96 --box -2,-0.5,-1,1.5,1.5,3 --only Ball,Cube "$tmp/room.pov" -o "$tmp/room.vdb"
run "$DRAPE" bake -q -r 96 --box -2,-0.5,-1,1.5,1.5,3 "$tmp/open.pov" -o "$tmp/open.vdb"
nothing_hidden() {
	for o in Ball Cube; do
		a=$(samples "$tmp/room.vdb" $o) b=$(samples "$tmp/open.vdb" $o)
		echo "$o: $a surface samples inside the room (the cube in glass), $b without them"
		awk -v a="$a" -v b="$b" 'BEGIN { exit !(b > 100 && a > 0.98 * b && a < 1.02 * b) }' || return 1
	done
}
check "a room's box round the camera and a glass ball hide nothing inside them" nothing_hidden

# ---- a drag from one object onto another: the floor up onto a dome ----
# The floor plane goes on inside the sphere, hidden: left out, so the two
# objects meet at a crease (as a floor and a wall of one mesh do); the
# region's flow carries the cloth across, the handle holds, nothing folds.
run "$DRAPE" bake -q -r 128 --box -1.5,-0.1,-1.5,1.5,1,1.5 "$tmp/sunk.pov" -o "$tmp/dome.vdb"
echo 'drape { shadow drag <0.9, 0, 0>, <0.3, 0.1696, 0> region { <0.6, 0.1, 0>, 0.7 } }' >"$tmp/dome.drape"
onto_the_dome() {
	"$DRAPE" solve --json "$tmp/dome.vdb" "$tmp/dome.drape" -o "$tmp/dome-solution.vdb" >"$tmp/dome.json" || return 1
	cat "$tmp/dome.json"
	# by the flow; the handle within a voxel (3 units over 128 voxels)
	tr ',{}' '\n\n\n' <"$tmp/dome.json" | awk -F: '
		{ v[$1] = $2 }
		END { exit !(v["\"flow_steps\""] > 0 && v["\"handle_error_max\""] <= 3 / 128 &&
		             v["\"folded_samples\""] == 0 && v["\"area_samples\""] > 1000) }'
}
check "a drag from the floor onto a dome standing in it: the flow carries it, the handle holds, nothing folds" \
	onto_the_dome

# ---- every kind of shape; each top-level object one object of the bake ----
head shapes <<'EOF'
#declare Floor = plane { y, 0 pigment { rgb 0.8 } }
object { Floor }
sphere { <-1, 0.6, 0>, 0.6 pigment { rgb 1 } }
difference { box { -0.5, 0.5 } sphere { <0, 0.5, 0>, 0.3 } translate <1, 0.5, 0> pigment { rgb 1 } }
torus { 0.5, 0.15 translate <0, 0.15, 1.5> pigment { rgb 1 } }
cylinder { <1.5, 0, 1.5>, <1.5, 1, 1.5>, 0.3 pigment { rgb 1 } }
lathe { linear_spline 3, <0, 0>, <0.4, 0.5>, <0, 1> translate <-1.5, 0, 1.5> pigment { rgb 1 } }
isosurface { function { x * x + y * y + z * z - 0.09 } contained_by { box { -0.4, 0.4 } } translate <0, 0.4, -1> pigment { rgb 1 } }
text { ttf "timrom.ttf" "D" 0.2, 0 scale 0.6 translate <-0.3, 0, -1.5> pigment { rgb 1 } }
light_source { <0, 3, 0> color rgb 0.2 looks_like { sphere { 0, 0.1 } } }
sphere { 0, 0.2 no_image translate <2, 1, -1> }
EOF
run "$DRAPE" bake -r 64 "$tmp/shapes.pov" -o "$tmp/shapes.vdb"
check "a scene of planes, primitives, CSG, lathes, isosurfaces and text bakes" \
	exit_is 0
run "$DRAPE" info "$tmp/shapes.vdb"
listed() { # TEXT...: each listed by drape info with its samples
	for t in "$@"; do
		grep -q "$t.*surface samples" "$tmp/out" || { echo "not listed: $t"; cat "$tmp/out"; return 1; }
	done
}
check "drape info lists each object with its POV-Ray type and file:line" \
	listed "0  Floor (plane, shapes.pov:6)" "1  sphere (shapes.pov:7)" \
	"2  difference (shapes.pov:8)" "3  torus (shapes.pov:9)" "4  cylinder (shapes.pov:10)" \
	"5  lathe (shapes.pov:11)" "6  isosurface (shapes.pov:12)" "7  text (shapes.pov:13)"
check "lights, their looks_like and no_image objects are left out" \
	sh -c "! grep -q '^  8 ' '$tmp/out'"

run "$DRAPE" bake -q -r 32 --only Floor "$tmp/shapes.pov" -o "$tmp/floor.vdb"
run "$DRAPE" info "$tmp/floor.vdb"
check "--only bakes the objects written object { Name }" \
	sh -c "grep -q '0  Floor (plane' '$tmp/out' && ! grep -q '^  1 ' '$tmp/out'"
run "$DRAPE" bake -q -r 32 --only Nope "$tmp/shapes.pov" -o "$tmp/nope.vdb"
check "an --only name no object has is named" \
	sh -c "[ $rc = 2 ] && grep -q 'object { Nope }' '$tmp/err' && [ ! -e '$tmp/nope.vdb' ]"
run "$DRAPE" bake -q -r 32 --exclude Floor "$tmp/shapes.pov" -o "$tmp/nofloor.vdb"
run "$DRAPE" info "$tmp/nofloor.vdb"
check "--exclude leaves the named objects out" \
	sh -c "! grep -q 'Floor' '$tmp/out' && grep -q '0  sphere' '$tmp/out'"

# ---- errors ----
printf 'camera { location -5*z look_at 0 }\nsphere { 0, 1\n' >"$tmp/bad.pov"
run "$DRAPE" bake -q "$tmp/bad.pov" -o "$tmp/bad.vdb"
check "a scene that does not parse: POV-Ray's message with file and line, exit 2, no file" \
	sh -c "[ $rc = 2 ] && grep -q \"File '.*bad.pov' line 2: Parse Error\" '$tmp/err' && [ ! -e '$tmp/bad.vdb' ]"
head planeonly <<'EOF'
plane { y, 0 pigment { rgb 1 } }
EOF
run "$DRAPE" bake -q "$tmp/planeonly.pov" -o "$tmp/planeonly.vdb"
check "no finite object: an error that names --box" \
	sh -c "[ $rc = 2 ] && grep -q -- '--box' '$tmp/err' && [ ! -e '$tmp/planeonly.vdb' ]"
run "$DRAPE" bake -q -r 32 --box -2,-1,-2,2,1,2 "$tmp/planeonly.pov" -o "$tmp/planeonly.vdb"
check "--box bakes a plane clipped to the box" exit_is 0
# the scan's samples grow as the square of the resolution: 16384 on a
# plane grew by 60 MB a second into gigabytes before anything refused it;
# a probe scan 256 across now estimates the full one up front
run "$DRAPE" bake -q -r 16384 --box -2,-1,-2,2,1,2 "$tmp/planeonly.pov" -o "$tmp/x.vdb"
check "a resolution whose scan could not fit is refused up front, with the estimate" \
	sh -c "[ $rc = 2 ] && grep -q 'resolution 16384 would take about .* surface samples' '$tmp/err' && [ ! -e '$tmp/x.vdb' ]"
run "$DRAPE" bake -q --box 1,2,3 "$tmp/planeonly.pov" -o "$tmp/x.vdb"
check "a bad --box is a usage error" exit_is 1
run "$DRAPE" bake -q "$tmp/missing.pov" -o "$tmp/x.vdb"
check "a missing scene: exit 2, named" sh -c "[ $rc = 2 ] && grep -q missing.pov '$tmp/err'"
run "$DRAPE" bake -q --clock 0.5 "$tmp/sphere.pov" "$tmp/box.pov" -o "$tmp/x.vdb"
check "one scene at a time" exit_is 1
printf 'sphere { 0, 1 translate x * clock * 2 }\n' | head clocked
run "$DRAPE" bake -q -r 32 --clock 1 "$tmp/clocked.pov" -o "$tmp/clock1.vdb"
run "$DRAPE" info --json "$tmp/clock1.vdb"
check "--clock reaches POV-Ray's clock" \
	sh -c "grep -q '\"bounds_max\":\[3' '$tmp/out' || grep -q '\"bounds_max\":\[2.9' '$tmp/out'"

# Ctrl-C: povray-drape is stopped at once, and nothing is written (a bake
# at 1024 of a sphere takes many seconds; the signal waits for it to start)
interrupted() {
	"$DRAPE" bake -q -r 1024 "$tmp/sphere.pov" -o "$tmp/int.vdb" 2>"$tmp/int.err" &
	p=$!
	n=0
	until pgrep -f "I$tmp/sphere.pov" >/dev/null || [ $n -ge 100 ]; do sleep 0.1; n=$((n + 1)); done
	kill -INT $p
	rc=0
	wait $p || rc=$?
	sleep 0.5
	echo "exit status $rc; left: $(ls "$tmp" | grep int.vdb || true)"
	[ "$rc" = 130 ] && ! ls "$tmp" | grep -q int.vdb && ! pgrep -f "I$tmp/sphere.pov" >/dev/null
}
check "Ctrl-C stops the bake: exit 130, no file, no povray-drape left running" interrupted

# ---- a block without a bake: the scene bakes itself, once ----
head drag <<'EOF'
background { rgb <0.6, 0.7, 0.9> }
#declare Floor = plane { y, 0 pigment { rgb 0.8 } }
object { Floor }
sphere { <-1, 0.6, 0>, 0.6 pigment { rgb <1, 0.3, 0.2> } }
sphere { <1.5, 0.8, 1.5>, 0.8 pigment { rgb <0.3, 0.6, 1> } }
#ifndef (Drape) #declare Drape = 1; #end
#if (Drape)
drape {
  shadow light 1
  drag <-0.889, 0, 0.222>, <0.4, 0, -0.9>
  region { <-0.3, 0, -0.3>, 2.2 }
}
#end
EOF
export DRAPE_CACHE="$tmp/cache" DRAPE_BAKE_OPTIONS="resolution=96"
render() { # SCENE IMAGE [OPTIONS]
	s=$1 i=$2
	shift 2
	(cd "$tmp" && "$POVRAY_DRAPE" "+I$s.pov" +W160 +H120 -D -P +FN "+O$i.png" +WT1 -GS -GR "$@") >"$tmp/$i.log" 2>&1
}
# bakes DIR, solutions DIR: how many of the cache's files are each
bakes() { ls "$@" | grep -cv -- '-solve-' || true; }
solutions() { ls "$@" | grep -c -- '-solve-' || true; }
render drag after || true
check "the first render bakes the scene into the cache, and keeps the block's solution beside it" \
	sh -c "grep -q 'baked the scene' '$tmp/after.log' && grep -q 'solved block 1 in' '$tmp/after.log' &&
		[ \$(ls '$tmp/cache' | grep -cv -- -solve-) = 1 ] && [ \$(ls '$tmp/cache' | grep -c -- -solve-) = 1 ]"
render drag after2 || true
check "a render of the unchanged scene reuses the bake and the solution" \
	sh -c "grep -q 'bake, unchanged' '$tmp/after2.log' && ! grep -q 'baked the scene' '$tmp/after2.log' &&
		grep -q 'solution, unchanged' '$tmp/after2.log' && ! grep -q 'solved block' '$tmp/after2.log' &&
		[ \$(ls '$tmp/cache' | wc -l) = 2 ]"
# (pixels: POV-Ray's PNGs carry the time of the render)
check "the render that baked and the one that read the cache give the same pixels" \
	"$IMGTOOL" diff "$tmp/after.png" "$tmp/after2.png" --max 0 --mean 0
render drag before Declare=Drape=0 || true
# the shadow's centre is hidden behind the sphere: a visible point of it
moved_shadow() {
	set -- $("$IMGTOOL" project 0 4 -6 0 0.5 0.5 50 160 120 0.4 0 -0.9) \
		$("$IMGTOOL" project 0 4 -6 0 0.5 0.5 50 160 120 -0.4 0 0.5)
	tb=$("$IMGTOOL" probe "$tmp/before.png" "$1" "$2" 1)
	ta=$("$IMGTOOL" probe "$tmp/after.png" "$1" "$2" 1)
	sb=$("$IMGTOOL" probe "$tmp/before.png" "$3" "$4" 1)
	sa=$("$IMGTOOL" probe "$tmp/after.png" "$3" "$4" 1)
	echo "target ($1,$2): $tb before, $ta after; source ($3,$4): $sb before, $sa after"
	awk -v tb="$tb" -v ta="$ta" -v sb="$sb" -v sa="$sa" 'BEGIN { exit !(ta < tb - 40 && sa > sb + 40) }'
}
check "the shadow is where the drag put it, on a plane: dark at the target, gone from the source" \
	moved_shadow
sed 's/<1.5, 0.8, 1.5>/<1.5, 0.8, 1.6>/' "$tmp/drag.pov" >"$tmp/moved.pov"
cp "$tmp/drag.pov" "$tmp/drag.keep"
cp "$tmp/moved.pov" "$tmp/drag.pov"
render drag after3 || true
check "a changed scene bakes again, into a file of its own, and solves again on it" \
	sh -c "grep -q 'baked the scene' '$tmp/after3.log' && grep -q 'solved block 1 in' '$tmp/after3.log' &&
		[ \$(ls '$tmp/cache' | grep -cv -- -solve-) = 2 ] && [ \$(ls '$tmp/cache' | grep -c -- -solve-) = 2 ]"
cp "$tmp/drag.keep" "$tmp/drag.pov"
export DRAPE_CACHE="$tmp/cache2"
render drag p1 & p1=$!
render drag p2 & p2=$!
rc1=0 rc2=0
wait $p1 || rc1=$?
wait $p2 || rc2=$?
shared_cache() {
	echo "exit statuses $rc1 $rc2; cache: $(ls "$tmp/cache2" | tr '\n' ' ')"
	[ "$rc1" = 0 ] && [ "$rc2" = 0 ] && [ "$(bakes "$tmp/cache2")" = 1 ] && [ "$(solutions "$tmp/cache2")" = 1 ] &&
		"$DRAPE" info "$(ls "$tmp"/cache2/*.vdb | grep -v -- -solve-)" >/dev/null &&
		"$IMGTOOL" diff "$tmp/p1.png" "$tmp/p2.png" --max 0 --mean 0
}
check "two frames rendered at once share the cache without corrupting it" shared_cache
unset DRAPE_CACHE DRAPE_BAKE_OPTIONS

# ---- POV-Ray's own sample scenes ----
samples=/usr/share/doc/povray/examples
if [ -d "$samples" ]; then
	for s in advanced/glasschess/glasschess.pov advanced/woodbox.pov lights/spotlite.pov \
		advanced/biscuit.pov advanced/chess2.pov advanced/benchmark/benchmark.pov \
		objects/blob.pov objects/lathe1a.pov objects/isosurfaces.pov objects/csg/cliptst2.pov \
		objects/ttf1.pov; do
		f=$samples/$s
		if [ ! -f "$f" ]; then
			skip "the sample scene $s bakes" "not in this povray-examples"
			continue
		fi
		run sh -c "cd '$(dirname "$f")' && '$DRAPE' bake -q -r 64 '$f' -o '$tmp/sample.vdb'"
		check "the sample scene $s bakes" exit_is 0
		rm -f "$tmp/sample.vdb"
	done
	# an intersection of infinite quadrics has no box POV-Ray knows:
	# the user gives one
	f=$samples/objects/csg/intee1.pov
	if [ -f "$f" ]; then
		run sh -c "cd '$(dirname "$f")' && '$DRAPE' bake -q -r 64 '$f' -o '$tmp/sample.vdb'"
		check "intee1.pov, infinite quadrics intersected, asks for --box" \
			sh -c "[ $rc = 2 ] && grep -q -- --box '$tmp/err'"
		run sh -c "cd '$(dirname "$f")' && '$DRAPE' bake -q -r 64 --box -12,-12,-12,12,12,12 '$f' -o '$tmp/sample.vdb'"
		check "intee1.pov bakes in the box given" exit_is 0
	fi
	# a new user's edit of POV-Ray's own lights/spotlite.pov: a block
	# appended, no bake file, and light 1's shadow of the sphere dragged
	# over the checker plane towards the viewer, past its edge
	f=$samples/lights/spotlite.pov
	if [ -f "$f" ]; then
		block='drape { shadow light 1 drag <-3.2, -2.01, -1.6>, <-3.2, -2.01, -3.2> region { <-3.2, -2.01, -2.4>, 4.5 } }'
		{ cat "$f"; echo '#ifndef (Drape) #declare Drape = 1; #end'; echo "#if (Drape) $block #end"; } >"$tmp/spotlite.pov"
		# the reference without shadows: the sphere casts none
		awk '/^sphere \{ <0, 0, 0>, 2/ && !n { print; print "   no_shadow"; n = 1; next } { print }' \
			"$tmp/spotlite.pov" >"$tmp/spotlite-noshadow.pov"
		spot() { # SCENE IMAGE DRAPE
			(cd "$tmp" && DRAPE_CACHE="$tmp/spot-cache" DRAPE_BAKE_OPTIONS="box=-6,-2.5,-5,6,2.5,5" \
				"$POVRAY_DRAPE" "+I$1.pov" "+L$samples/lights" +W320 +H240 -D -P +FN +WT1 \
				"+O$2.png" "Declare=Drape=$3") >"$tmp/$2.log" 2>&1 || { tail -n 5 "$tmp/$2.log"; return 1; }
		}
		# POV-Ray's camera there: direction 1.5, right 4/3, so 47.92 degrees
		spot_pixel() { "$IMGTOOL" project 0 5 -12 0 0 0 47.92 320 240 "$@"; }
		spotlite_shadow_moved() {
			spot spotlite spot-before 0 && spot spotlite spot-after 1 &&
				spot spotlite-noshadow spot-off-before 0 && spot spotlite-noshadow spot-off-after 1 || return 1
			grep 'drape: baked' "$tmp/spot-after.log"
			set -- $(spot_pixel -3.2 -2.01 -1.6) $(spot_pixel -3.2 -2.01 -3.2)
			sb=$("$IMGTOOL" near "$tmp/spot-before.png" "$tmp/spot-off-before.png" "$1" "$2" 3) || return 1
			tb=$("$IMGTOOL" near "$tmp/spot-before.png" "$tmp/spot-off-before.png" "$3" "$4" 3) || return 1
			ta=$("$IMGTOOL" near "$tmp/spot-after.png" "$tmp/spot-off-after.png" "$3" "$4" 3) || return 1
			echo "shadow in a 3-pixel disc: at the source ($1,$2) before ${sb%% *}; at the target ($3,$4) before ${tb%% *}, after ${ta%% *}"
			awk -v sb="${sb%% *}" -v tb="${tb%% *}" -v ta="${ta%% *}" 'BEGIN { exit !(sb >= 0.5 && tb < 0.2 && ta >= 0.8) }'
		}
		check "lights/spotlite.pov with a drape block appended: light 1's shadow reaches the drag's target" \
			spotlite_shadow_moved
	fi
else
	skip "POV-Ray's sample scenes bake" "povray-examples is not installed"
fi
done_testing
