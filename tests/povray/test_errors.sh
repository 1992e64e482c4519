# SPDX-License-Identifier: GPL-3.0-or-later
# drape { } in a scene: what POV-Ray's parser accepts (expressions,
# identifiers, macros, clock, words of the block used as identifiers) and
# the errors it gives, in POV-Ray's style with file and line, never a
# crash.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

"$MKMESH" plane 4 "$tmp/plane.obj"
"$DRAPE" bake -q -r 64 --points 3000 "$tmp/plane.obj" -o "$tmp/plane.vdb"

pov() { # SCENE-NAME: renders $tmp/NAME.pov tiny, output in $tmp/out, $tmp/err
	run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +I$1.pov +W16 +H12 -D -P +FN +O$1.png +WT1 -GS -GR -GD -GW +GF"
}
scene() { # NAME: writes $tmp/NAME.pov from stdin after a camera and a light
	{ echo 'camera { location <0.5, 2, -2> look_at <0.5, 0.5, 0> }'
	  echo 'light_source { <0, 5, -3> color rgb 1 }'
	  cat; } >"$tmp/$1.pov"
}
# fails_at NAME LINE TEXT: the render failed cleanly (no signal) with a
# parse error at LINE of NAME.pov (or of NAME, when it has an extension)
# whose message contains TEXT
fails_at() {
	[ "$rc" -ne 0 ] && [ "$rc" -lt 128 ] || { echo "exit status $rc"; cat "$tmp/err"; return 1; }
	tr '\n' ' ' <"$tmp/err" | sed 's/  */ /g' >"$tmp/err1"
	case $1 in *.*) file=$1 ;; *) file=$1.pov ;; esac
	has_text "$tmp/err1" "File '$file' line $2: Parse Error: $3"
}

# expressions, macros, clock and #declare'd words give the block the same
# values as literals would: at clock 1 the two scenes render the same
# pixels, and the edit changes the render.  The receiver is the baked
# plane z = 0 (as mesh2 from the same file), a sphere above it casts the
# shadow that moves.
"$DRAPE" mesh2pov "$tmp/plane.obj" >"$tmp/plane.inc"
expression_scene() { # NAME BLOCK
	cat >"$tmp/$1.pov" <<E
#include "plane.inc"
#declare pin = 0.5;                     // words of the block stay free
#declare region = <0, 0, 1>;
#macro Target(T) <0.5 + 0.1 * T, 0.5, 0> #end
camera { location <0.5, 0.5, 1.5> look_at <0.5, 0.5, 0> angle 60 }
light_source { <0.5, 0.5, 3> color rgb 1 }
object { plane_mesh pigment { color rgb 1 } }
sphere { <0.5, 0.5, 0.3>, 0.1 pigment { color rgb <1, 0, 0> } }
$2
E
}
expression_scene good 'drape {
  bake concat("plane", ".vdb")
  shadow light 1
  texture
  drag <0.5, 0.5, 0>, Target(clock)
  pin <pin + 0.3, 0.5, 0>
  region { <0.5, 0.5, 0>, 2 * pin }
  weights { distance 0.3 surface 1 }
  vcycles 5
}'
expression_scene literal 'drape {
  bake "plane.vdb"
  shadow light 1
  texture
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
  pin <0.8, 0.5, 0>
  region { <0.5, 0.5, 0>, 1 }
  weights { distance 0.3 surface 1 }
  vcycles 5
}'
expression_scene plain ''
render_at_clock_1() { # NAME
	run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +I$1.pov +W160 +H120 -D -P +FN +O$1.png +WT1 +K1"
	[ "$rc" -eq 0 ] || { cat "$tmp/err"; return 1; }
}
expressions_evaluate() {
	render_at_clock_1 good && render_at_clock_1 literal && render_at_clock_1 plain &&
		"$IMGTOOL" diff "$tmp/good.png" "$tmp/literal.png" --max 0 --mean 0 &&
		"$IMGTOOL" differs "$tmp/good.png" "$tmp/plain.png" 50
}
check "expressions, macros, clock and #declare'd words read as their literal values" expressions_evaluate

# a spot light's shadow moves like any other: the plane z = 0 under a
# spot light, a sphere's shadow at its centre dragged to the right
for drape in 0 1; do
	cat >"$tmp/spot$drape.pov" <<E
#include "plane.inc"
camera { location <0.5, 0.5, 1.5> look_at <0.5, 0.5, 0> angle 60 }
light_source { <0.5, 0.5, 2> color rgb 1 spotlight point_at <0.5, 0.5, 0> radius 30 falloff 40 }
object { plane_mesh pigment { color rgb 1 } }
sphere { <0.5, 0.5, 0.3>, 0.1 pigment { color rgb <1, 0, 0> } }
#if ($drape)
drape { bake "plane.vdb" shadow light 1 drag <0.5, 0.5, 0>, <0.75, 0.5, 0> region { <0.6, 0.5, 0>, 0.45 } }
#end
E
	run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +Ispot$drape.pov +W80 +H60 -D -P +FN +Ospot$drape.png +WT1"
done
# levels_at_target UNEDITED EDITED RADIUS: sets b and a, the brightness
# at the drag target <0.75, 0.5, 0> in the two 80x60 renders seen from
# straight above
levels_at_target() {
	set -- "$@" $("$IMGTOOL" project 0.5 0.5 1.5 0.5 0.5 0 60 80 60 0.75 0.5 0)
	b=$("$IMGTOOL" probe "$1" "$4" "$5" "$3")
	a=$("$IMGTOOL" probe "$2" "$4" "$5" "$3")
	echo "drag target: unedited $b, edited $a (mean of r, g, b)"
}
spot_moved() {
	exit_is 0 || return 1
	levels_at_target "$tmp/spot0.png" "$tmp/spot1.png" 1
	awk -v a="$a" -v b="$b" 'BEGIN { exit !(a < 0.5 * b) }'
}
check "a spot light's shadow reaches its drag target" spot_moved

# reflections and refractions: the plane z = 0 as a mirror, then as clear
# glass, under a camera looking straight down; a red sphere above it (in
# the mirror) or below it (through the glass) is seen at the drag target
# only after the edit, which takes the reflected or refracted ray from the
# point under the sphere
ray_scene() { # NAME COMPONENT DRAPE [OBJECTS]
	case $2 in
	reflection) surface='pigment { color rgb 0 } finish { reflection 1 ambient 0 diffuse 0 }'
		z=0.3 ;;
	refraction) surface='pigment { color rgbt 1 } finish { ambient 0 diffuse 0 } interior { ior 1 }'
		z=-0.3 ;;
	esac
	cat >"$tmp/$1.pov" <<E
#include "plane.inc"
camera { location <0.5, 0.5, 1.5> look_at <0.5, 0.5, 0> angle 60 }
light_source { <0.5, 0.5, 3> color rgb 1 shadowless }
background { color rgb <0, 0, 0.3> }
object { plane_mesh $surface }
#declare Ball = sphere { <0.5, 0.5, $z>, 0.1 }
#declare Other = sphere { <9, 9, $z>, 0.1 } // seen nowhere
object { Ball pigment { color rgb <1, 0, 0> } finish { ambient 1 diffuse 0 } }
object { Other pigment { color rgb <0, 1, 0> } finish { ambient 1 diffuse 0 } }
#if ($3)
drape { bake "plane.vdb" $2 ${4:-} drag <0.5, 0.5, 0>, <0.75, 0.5, 0> }
#end
E
}
for c in reflection refraction; do
	ray_scene "$c-0" "$c" 0
	ray_scene "$c-1" "$c" 1
	seen_at_target() {
		for d in 0 1; do
			run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +I$c-$d.pov +W80 +H60 -D -P +FN +O$c-$d.png +WT1"
			exit_is 0 || return 1
		done
		levels_at_target "$tmp/$c-0.png" "$tmp/$c-1.png" 0
		# red (255, 0, 0) reads 85; the dark blue background 25
		awk -v a="$a" -v b="$b" 'BEGIN { exit !(b < 40 && a > 70) }'
	}
	check "the $c of a sphere is seen at the drag target after the edit" seen_at_target
	# per object: the sphere's own edit is the whole edit (nothing else is
	# seen), another object's leaves the sphere's where it was
	ray_scene "$c-ball" "$c" 1 "object Ball"
	ray_scene "$c-other" "$c" 1 "object Other"
	per_object() {
		for d in ball other; do
			run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +I$c-$d.pov +W80 +H60 -D -P +FN +O$c-$d.png +WT1"
			exit_is 0 || return 1
		done
		same_pixels "$tmp/$c-1.png" "$tmp/$c-ball.png" && same_pixels "$tmp/$c-0.png" "$tmp/$c-other.png"
	}
	check "$c object Ball renders the whole $c edit; $c object Other leaves the sphere's unmoved" per_object
done

scene missing <<'E'
drape {
  shadow
  bake "no-such.vdb"
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
pov missing
check "a missing bake file is an error at the bake line" \
	fails_at missing 5 'drape: cannot read the bake "no-such.vdb"'

scene uncovered <<'E'
drape {
  bake "plane.vdb"
  shadow
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
  drag <9, 9, 9>, <9, 9, 9.1>
}
E
pov uncovered
check "a drag the bake does not cover is an error at its line" \
	fails_at uncovered 7 "drape: the drag's source <9, 9, 9> is farther than 3 voxels from any surface of the bake"

scene unknown <<'E'
drape {
  bake "plane.vdb"
  shadows
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
pov unknown
check "an unknown component is an error at its line" \
	fails_at unknown 5 "drape: unknown element 'shadows'"

scene malformed <<'E'
drape {
  bake "plane.vdb"
  shadow
  drag <0.5, 0, "0.5">, <0.6, 0.5, 0>
}
E
pov malformed
check "a malformed vector is POV-Ray's own parse error at its line" \
	fails_at malformed 6 "Expected '>', string literal found instead"

scene nolight <<'E'
drape {
  bake "plane.vdb"
  shadow light 3
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
pov nolight
check "a shadow of a light the scene lacks is an error at its line" \
	fails_at nolight 5 "drape: shadow light 3: the scene has 1 light source"

scene twice <<'E'
drape { bake "plane.vdb" shadow drag <0.5, 0.5, 0>, <0.6, 0.5, 0> }
drape {
  bake "plane.vdb"
  shadow light 1
  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>
}
E
pov twice
check "two blocks moving one light's shadow is an error at the second" \
	fails_at twice 6 "drape: the shadow of light 1 is already moved by an earlier drape block"

# per-object edits: the names are the scene's top-level objects
scene noobject <<'E'
#declare Chair = sphere { <0.5, 0.5, 0.3>, 0.1 }
object { Chair pigment { color rgb 1 } }
drape {
  bake "plane.vdb"
  shadow object Chair, Chiar
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
pov noobject
check "an object name the scene has no object of is an error at the name" \
	fails_at noobject 7 "drape: 'Chiar' names no object of the scene"
scene objecttwice <<'E'
#declare Chair = sphere { <0.5, 0.5, 0.3>, 0.1 }
object { Chair pigment { color rgb 1 } }
drape { bake "plane.vdb" shadow object Chair drag <0.5, 0.5, 0>, <0.6, 0.5, 0> }
drape {
  bake "plane.vdb"
  shadow light 1 object Chair
  drag <0.5, 0.5, 0>, <0.5, 0.6, 0>
}
E
pov objecttwice
check "two blocks moving one object's shadow is an error at the second's name" \
	fails_at objecttwice 8 "drape: the shadow of light 1 of object Chair is already moved by an earlier drape block"
scene objecttexture <<'E'
#declare Chair = sphere { <0.5, 0.5, 0.3>, 0.1 }
object { Chair pigment { color rgb 1 } }
drape { bake "plane.vdb" texture object Chair drag <0.5, 0.5, 0>, <0.6, 0.5, 0> }
E
pov objecttexture
check "'object' after a texture is an error at its word" \
	fails_at objecttexture 5 "drape: 'object' limits a shadow, reflection, refraction or caustic to named objects"
scene objectnoshadow <<'E'
light_source { <2, 5, -3> color rgb 0.5 }
#declare Chair = sphere { <0.5, 0.5, 0.3>, 0.1 }
object { Chair no_shadow pigment { color rgb 1 } }
drape {
  bake "plane.vdb"
  shadow object Chair
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +Iobjectnoshadow.pov +W16 +H12 -D -P +FN +Oobjectnoshadow.png +WT1"
check "a shadow edit of a no_shadow object renders with one warning at its name, whatever the lights" \
	sh -c "[ $rc -eq 0 ] && tr '\n' ' ' < '$tmp/err' | sed 's/  */ /g' | grep -qF \"File 'objectnoshadow.pov' line 8: Parse Warning: drape: object Chair is no_shadow: the edit moves nothing of it\" && [ \$(tr '\n' ' ' < '$tmp/err' | sed 's/  */ /g' | grep -o 'object Chair is no_shadow' | wc -l) -eq 1 ]"

scene nocomponent <<'E'
drape {
  bake "plane.vdb"
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
pov nocomponent
check "a block without a component is an error at the block" \
	fails_at nocomponent 3 "drape: the block names no component"

# an edit of light the scene does not compute changes nothing: a warning
# naming the block's line says so
scene nophotons <<'E'
drape { bake "plane.vdb" caustic drag <0.5, 0.5, 0>, <0.6, 0.5, 0> }
E
run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +Inophotons.pov +W16 +H12 -D -P +FN +Onophotons.png +WT1"
check "a caustic edit in a scene without photons renders with a warning at its line" \
	sh -c "[ $rc -eq 0 ] && tr '\n' ' ' < '$tmp/err' | sed 's/  */ /g' | grep -qF \"File 'nophotons.pov' line 3: Parse Warning: drape: a caustic edit, but the scene has no photons\""
scene noradiosity <<'E'
drape { bake "plane.vdb" indirect drag <0.5, 0.5, 0>, <0.6, 0.5, 0> }
E
run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +Inoradiosity.pov +W16 +H12 -D -P +FN +Onoradiosity.png +WT1"
check "an indirect edit in a scene without radiosity renders with a warning at its line" \
	sh -c "[ $rc -eq 0 ] && tr '\n' ' ' < '$tmp/err' | sed 's/  */ /g' | grep -qF \"File 'noradiosity.pov' line 3: Parse Warning: drape: an indirect edit, but the scene has no radiosity\""

# both warnings survive, each at its element, when the block also moves
# a shadow (which binds as usual)
scene bothwarnings <<'E'
drape {
  bake "plane.vdb"
  shadow
  caustic
  indirect
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
}
E
run sh -c "cd '$tmp' && '$POVRAY_DRAPE' +Ibothwarnings.pov +W16 +H12 -D -P +FN +Obothwarnings.png +WT1"
both_warned() {
	[ "$rc" -eq 0 ] || { cat "$tmp/err"; return 1; }
	tr '\n' ' ' <"$tmp/err" | sed 's/  */ /g' >"$tmp/err1"
	has_text "$tmp/err1" "File 'bothwarnings.pov' line 6: Parse Warning: drape: a caustic edit, but the scene has no photons" &&
		has_text "$tmp/err1" "File 'bothwarnings.pov' line 7: Parse Warning: drape: an indirect edit, but the scene has no radiosity"
}
check "a caustic and an indirect edit beside a shadow: two warnings, each at its line" both_warned

# an error in an #include'd file is reported in that file, at its line
cat >"$tmp/edits.drape" <<'E'
drape {
  bake "plane.vdb"
  shadow
  drag <0.5, 0.5, 0>, <0.6, 0.5, 0>
  drag <9, 9, 9>, <9, 9, 9.1>
}
E
scene included <<'E'
#include "edits.drape"
E
pov included
check "an error inside an #include'd .drape file names that file and line" \
	fails_at edits.drape 5 "drape: the drag's source <9, 9, 9> is farther than 3 voxels"

scene badplugin <<'E'
drape { bake "plane.vdb" shadow drag <0.5, 0.5, 0>, <0.6, 0.5, 0> }
E
run sh -c "cd '$tmp' && DRAPE_POVRAY_PLUGIN='$tmp/none.so' '$POVRAY_DRAPE' +Ibadplugin.pov +W16 +H12 -D -P +FN +Obadplugin.png"
check "a plug-in that cannot be loaded is an error naming the variable" \
	fails_at badplugin 3 "drape: cannot load the Drape plug-in drape-povray.so (set DRAPE_POVRAY_PLUGIN to its path)"

done_testing
