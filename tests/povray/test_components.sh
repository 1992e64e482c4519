# SPDX-License-Identifier: GPL-3.0-or-later
# The examples of reflections, refractions, caustics and indirect light
# (paper Figs. 1, 6, 7), rendered at 160x120 with one render thread, as in
# test_examples.sh: golden images, then semantic checks on each edited
# component's own contribution (renders with the component on and off),
# and every other component pixel-identical.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

out=$tmp/out
examples="reflection refraction caustic-ring indirect all-components"

# ---- each example rendered, against its golden images ------------------
render_checks $examples
golden_checks $examples
stock_golden_checks $examples

# levels NAME IMAGE: sets s and t, the brightness of IMAGE at the pixels
# of the example's Source and Target
levels() {
	# shellcheck disable=SC2046
	s=$(luminance "$out/$1/$2.png" $(pixel_of "$1" $(declared_of "$1" Source)))
	# shellcheck disable=SC2046
	t=$(luminance "$out/$1/$2.png" $(pixel_of "$1" $(declared_of "$1" Target)))
}

# colour NAME IMAGE POINT: "R G B", the mean of a 5x5 patch at the pixel
# of the example's declared POINT
colour() {
	# shellcheck disable=SC2046
	"$IMGTOOL" probe "$out/$1/$2.png" $(pixel_of "$1" $(declared_of "$1" "$3")) 2 --rgb
}

# shows_source_at_target NAME: after the edit the target pixel shows the
# colour the source pixel showed before (nearer it by half of what told
# the two apart)
shows_source_at_target() {
	bs=$(colour "$1" before Source)
	bt=$(colour "$1" before Target)
	at=$(colour "$1" after Target)
	echo "before: source pixel $bs, target pixel $bt; after: target pixel $at"
	echo "$bs $bt $at" | awk '{
		d = sqrt(($4 - $1) ^ 2 + ($5 - $2) ^ 2 + ($6 - $3) ^ 2)
		e = sqrt(($7 - $1) ^ 2 + ($8 - $2) ^ 2 + ($9 - $3) ^ 2)
		print "colour distance to the source before: " d ", after: " e
		exit !(d > 40 && e < d / 2) }'
}

# ---- reflection ------------------------------------------------------------
check "reflection: the ball's reflection is seen at the drag target" shows_source_at_target reflection
check "reflection: on a matte floor the edit changes no pixel" \
	same_pixels "$out/reflection/matte-before.png" "$out/reflection/matte-after.png"

# ---- refraction ------------------------------------------------------------
check "refraction: the ball seen through the glass is seen at the drag target" shows_source_at_target refraction
check "refraction: through an opaque slab the edit changes no pixel" \
	same_pixels "$out/refraction/opaque-before.png" "$out/refraction/opaque-after.png"

# ---- caustic-ring: the caustic follows the sketch ----------------------------
cr=$out/caustic-ring
caustic_follows() {
	# the caustic: where photons brighten the floor by far (a sum of 200
	# over the three channels), against the render without photons
	set -- $("$IMGTOOL" gain "$cr/before.png" "$cr/nophotons-before.png" 200)
	bn=$1 bc=$2
	set -- $("$IMGTOOL" gain "$cr/after.png" "$cr/nophotons-before.png" 200)
	an=$1 ac=$2
	# shellcheck disable=SC2046
	set -- $(pixel_of caustic-ring $(declared_of caustic-ring Target))
	tc=$1
	levels caustic-ring before
	bt=$t
	levels caustic-ring after
	echo "caustic: $bn pixels around column $bc before, $an around $ac after; sketch target at column $tc; target pixel: before $bt, after $t"
	awk -v bc="$bc" -v ac="$ac" -v tc="$tc" -v bt="$bt" -v at="$t" 'BEGIN {
		db = bc - tc; if (db < 0) db = -db
		da = ac - tc; if (da < 0) da = -da
		exit !(da < db - 5 && at > 1.25 * bt) }'
}
check "caustic-ring: the caustic moved along the sketch to its target curve" caustic_follows
# measured: the photons' own contribution (the render minus the one without
# photons) at the sketch's target after the edit is the cusp's before
check "caustic-ring: what the photons give the cusp before, they give the sketch's target after" \
	signal_carried caustic-ring before after nophotons-before nophotons-after \
	$(declared_of caustic-ring Source) $(declared_of caustic-ring Target)
check "caustic-ring: without photons the edit changes no pixel (shadows, direct light)" \
	same_pixels "$cr/nophotons-before.png" "$cr/nophotons-after.png"

# ---- indirect: the indirect shadow is pulled out in front of the table ------
indirect_moved() { # [EDITED-IMAGE]
	levels indirect before
	bs=$s bt=$t
	levels indirect "${1:-after}"
	echo "source pixel (under the table): before $bs, after $s; target pixel: before $bt, after $t"
	awk -v bs="$bs" -v bt="$bt" -v as="$s" -v at="$t" 'BEGIN {
		exit !(at < 0.85 * bt && as > 1.1 * bs) }'
}
check "indirect: the indirect shadow left the table's foot for the drag target" indirect_moved
# measured: the indirect light (the render minus the direct-only one, in
# linear light) at the drag target after the edit is what the floor under
# the table gets before
check "indirect: what radiosity gives the floor under the table before, it gives the drag target after" \
	signal_carried indirect before after direct-before direct-after \
	$(declared_of indirect Source) $(declared_of indirect Target)
# radiosity's cache is shared by the render threads; POV-Ray's own
# multi-threaded radiosity differs from run to run, so this is checked
# by its measure, not by its pixels
two_threads_indirect() {
	render_image indirect after-2threads +WT2 Declare=Drape=1 && indirect_moved after-2threads
}
check "indirect: on two render threads (one radiosity cache) the indirect shadow moves too" two_threads_indirect
check "indirect: with direct light only the edit changes no pixel" \
	same_pixels "$out/indirect/direct-before.png" "$out/indirect/direct-after.png"

# ---- all-components ----------------------------------------------------------
ac=$out/all-components
check "all-components: the four edits change the render" \
	"$IMGTOOL" differs "$ac/before.png" "$ac/after.png"
check "all-components: without shadows, mirror and photons, the four edits give exactly the texture edit's image" \
	same_pixels "$ac/plain-all.png" "$ac/plain-texture.png"
# each of the four edits measured where its drag went, against renders
# with that component off (and every edit on)
ac_drag() { # COMPONENT: "FX FY FZ TX TY TZ" of its block's drag
	sed -n "/drape { bake \"all-components.vdb\" $1/,+1p" "$srcdir/examples/all-components/scene.pov" |
		sed -n 's/.*drag[ \t]*<\([^>]*\)>[ \t]*,[ \t]*<\([^>]*\)>.*/\1 \2/p' | tr ',' ' '
}
check "all-components: the red ball's shadow left its source for the shadow drag's target" \
	signal_arrived all-components before after noshadow-before noshadow-after $(ac_drag shadow)
check "all-components: what the mirror shows at the reflection drag's source, it shows at its target after" \
	signal_carried all-components before after matte-before matte-after $(ac_drag reflection)
# the caustic's: where photons add 100 at least (the sum of the channels)
check "all-components: the glass ball's caustic left its source for the caustic drag's target" \
	signal_arrived all-components before after nophotons-before nophotons-after $(ac_drag caustic) 100
# the texture drag starts on a checker edge, where a voxel's disc holds two
# cells: measured a cell's width to the left of its source and target
# (the map is a translation there)
ac_texture() {
	set -- $(ac_drag texture)
	signal_carried all-components plain-before plain-all - - \
		"$(awk -v x="$1" 'BEGIN { print x - 0.12 }')" "$2" "$3" \
		"$(awk -v x="$4" 'BEGIN { print x - 0.12 }')" "$5" "$6"
}
check "all-components: the checker beside the texture drag's target after is the checker beside its source before" ac_texture

# ---- where each signal went: measured, not only "changed" ----------------
# The component's own contribution (with it minus without it) at the drag
# target after the edit is what it was at the source before.
carried() { # NAME OFF-IMAGE-PREFIX: with the example's Source and Target
	signal_carried "$1" before after "$2-before" "$2-after" \
		$(declared_of "$1" Source) $(declared_of "$1" Target)
}
check "reflection: the reflection seen at the source is seen at the target after the edit" carried reflection matte
check "refraction: what the glass shows at the source it shows at the target after the edit" carried refraction opaque

# ---- a curved mirror: the reflection slides over a sphere ---------------
# Every other receiver above is flat, so the normal the map turns (R^-1 n)
# never changed direction there.  A mirror sphere (mkmesh sphere, baked)
# under a camera on -z: a red ball is seen reflected at A; the edit drags
# A's signal to B.  After it, B shows the red ball, A no longer does.
# (Without a region the whole cloth turns like the sphere: near the far
# silhouette the signal then comes from the sphere's back, which the eye
# never saw, and its reflection for the eye is dark.  With a region, the
# ball's image is squeezed at B today: the fidelity issue's subject.)
curved=$tmp/curved
mkdir -p "$curved"
"$MKMESH" sphere 48 "$curved/sphere.obj"
"$DRAPE" mesh2pov "$curved/sphere.obj" >"$curved/sphere.inc"
"$DRAPE" bake -q -r 96 --points 6000 "$curved/sphere.obj" -o "$curved/sphere.vdb"
cat >"$curved/scene.pov" <<'E'
#include "sphere.inc"
#ifndef (Drape) #declare Drape = 0; #end
#declare A = <0.279448, 0.232873, -0.931493>;  // where the ball is seen
#declare B = <-0.282216, -0.188144, -0.940721>;
camera { location <0, 0, -4> look_at <0, 0, 0> angle 40 }
light_source { <0, 5, -5> color rgb 1 shadowless }
background { color rgb <0, 0, 0.3> }
object { sphere_mesh pigment { color rgb 0 } finish { reflection 1 ambient 0 diffuse 0 } }
// along the ray the eye's ray at A reflects into; seen only in the mirror
sphere { <1.738174, 1.448478, -2.557661>, 0.35 pigment { color rgb <1, 0, 0> }
         finish { ambient 1 diffuse 0 } no_image }
#if (Drape)
drape { bake "sphere.vdb" reflection drag A, B }
#end
E
curved_render() { # NAME DRAPE
	(cd "$curved" && "$POVRAY_DRAPE" +Iscene.pov +W160 +H120 -D -P +FN +WT1 +O$1.png Declare=Drape=$2) \
		>"$curved/$1.log" 2>&1 || { tail -n 5 "$curved/$1.log"; return 1; }
}
red_at() { # IMAGE X Y Z: the red minus the other channels at the point's pixel
	set -- "$1" $("$IMGTOOL" project 0 0 -4 0 0 0 40 160 120 "$2" "$3" "$4")
	"$IMGTOOL" probe "$1" "$2" "$3" 1 --rgb | awk '{ print $1 - ($2 + $3) / 2 }'
}
reflection_slides_on_a_sphere() {
	curved_render before 0 && curved_render after 1 || return 1
	ba=$(red_at "$curved/before.png" 0.279448 0.232873 -0.931493) bb=$(red_at "$curved/before.png" -0.282216 -0.188144 -0.940721)
	aa=$(red_at "$curved/after.png" 0.279448 0.232873 -0.931493) ab=$(red_at "$curved/after.png" -0.282216 -0.188144 -0.940721)
	echo "red at A: before $ba, after $aa; at B: before $bb, after $ab"
	awk -v ba="$ba" -v bb="$bb" -v aa="$aa" -v ab="$ab" 'BEGIN {
		exit !(ba > 100 && bb < 30 && ab > 100 && aa < 30) }'
}
check "reflection on a curved mirror: the ball's reflection slides from A to B" reflection_slides_on_a_sphere

# ---- curved glass: what a glass sphere shows slides over it -------------
# A glass sphere (the same mesh) under the same camera: a small red ball
# behind it, on the ray by which the eye's ray at A leaves the glass (the
# path through the sphere computed by Snell's law at ior 1.5, entering at
# A and leaving at the back), is seen through A and not through B. The
# edit drags what the glass shows at A to B; its region (1.5 round A)
# leaves the back of the sphere, where the rays leave, unmoved.
"$DRAPE" bake -q -r 96 --points 20000 "$curved/sphere.obj" -o "$curved/glass.vdb"
cat >"$curved/glass.pov" <<'E'
#include "sphere.inc"
#ifndef (Drape) #declare Drape = 0; #end
#declare A = <0.238095, 0.190476, -0.952381>;  // where the ball is seen
#declare B = <-0.118771, -0.079181, -0.989759>;
camera { location <0, 0, -4> look_at <0, 0, 0> angle 40 }
light_source { <0, 5, -5> color rgb 1 shadowless }
background { color rgb <0, 0, 0.3> }
object { sphere_mesh pigment { color rgbf <1, 1, 1, 1> } finish { ambient 0 diffuse 0 }
         interior { ior 1.5 } }
sphere { <0.06307, 0.050456, 1.761008>, 0.06 pigment { color rgb <1, 0, 0> }
         finish { ambient 1 diffuse 0 } }
#if (Drape)
drape { bake "glass.vdb" refraction drag A, B region { A, 1.5 } }
#end
E
glass_render() { # NAME DRAPE
	(cd "$curved" && "$POVRAY_DRAPE" +Iglass.pov +W160 +H120 -D -P +FN +WT1 +O$1.png Declare=Drape=$2) \
		>"$curved/$1.log" 2>&1 || { tail -n 5 "$curved/$1.log"; return 1; }
}
refraction_slides_on_a_sphere() {
	glass_render glass-before 0 && glass_render glass-after 1 || return 1
	a=0.238095,0.190476,-0.952381 b=-0.118771,-0.079181,-0.989759
	ba=$(red_at "$curved/glass-before.png" $(echo $a | tr , ' ')) bb=$(red_at "$curved/glass-before.png" $(echo $b | tr , ' '))
	aa=$(red_at "$curved/glass-after.png" $(echo $a | tr , ' ')) ab=$(red_at "$curved/glass-after.png" $(echo $b | tr , ' '))
	echo "red through the glass at A: before $ba, after $aa; at B: before $bb, after $ab"
	awk -v ba="$ba" -v bb="$bb" -v aa="$aa" -v ab="$ab" 'BEGIN {
		exit !(ba > 100 && bb < 30 && ab > 100 && aa < 30) }'
}
check "refraction through a curved glass: what the sphere shows at A, it shows at B" refraction_slides_on_a_sphere

check "the renders wrote nothing beside the examples in the source tree" source_untouched

done_testing
