# SPDX-License-Identifier: GPL-3.0-or-later
# Edits on moving objects: examples/moving-receiver's three frames at
# 160x120 with one render thread, against their golden images; per frame,
# the dragged spot is where the crate's own motion carries the drag's
# target (measured on the image); a frame rendered alone is the same file
# as that frame of the whole animation; and a scene whose objects change
# other than by their transforms, or appear later, warns and keeps their
# signal.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

out=$tmp/out
mr=$out/moving-receiver
# the render date in the PNGs: a fixed one, so frames compare as files
SOURCE_DATE_EPOCH=1700000000
export SOURCE_DATE_EPOCH

render_checks moving-receiver
golden_checks moving-receiver

# carried X Y Z FRAME: the crate's motion at that frame (clock FRAME / 2)
# applied to a point where the crate stood at the first frame: POV-Ray's
# rotate y * Turn * clock, then translate Slide * clock.
turn=$(sed -n 's/^#declare Turn = \([0-9.]*\);.*/\1/p' "$srcdir/examples/moving-receiver/scene.pov")
slide=$(declared_of moving-receiver Slide)
carried() {
	echo "$1 $2 $3 $4 $turn $slide" | awk '{
		c = $4 / 2; a = $5 * c * atan2(0, -1) / 180
		printf "%.9g %.9g %.9g\n", $1 * cos(a) + $3 * sin(a) + $6 * c, $2 + $7 * c, -$1 * sin(a) + $3 * cos(a) + $8 * c }'
}

# render_in DIR IMAGE BAKE-OPTIONS WxH POV-RAY-OPTIONS...: DIR/scene.pov's
# three frames (clock 0, 0.5, 1) into DIR/IMAGE0..2.png with one render
# thread, its bakes cached in DIR/cache
render_in() {
	dir=$1 img=$2 opts=$3 size=$4
	shift 4
	(cd "$dir" && DRAPE_CACHE=$dir/cache DRAPE_BAKE_OPTIONS=$opts "$POVRAY_DRAPE" +Iscene.pov \
		"+W${size%x*}" "+H${size#*x}" -D -P +FN +KFI0 +KFF2 +KI0 +KF1 +WT1 "+O$dir/$img.png" "$@") \
		>"$dir/$img.log" 2>&1 || { tail -n 5 "$dir/$img.log"; return 1; }
}

# spot IMAGE: "COUNT COL ROW" of the red spot's pixels (IMAGE against the
# crate without it, plain, of the same frame)
spot() {
	"$IMGTOOL" shadow "$mr/$1.png" "$mr/plain${1#"${1%?}"}.png"
}
# at FRAME POINT: "COL ROW" of the example's POINT carried to that frame
at() {
	# shellcheck disable=SC2046
	pixel_of moving-receiver $(carried $(declared_of moving-receiver "$2") "$1")
}
# spot_carried FRAME: unedited, the spot's centroid is where the crate's
# motion carries its centre (so the motion the test computes is the scene's)
spot_carried() {
	set -- "$1" $(spot "before$1") $(at "$1" Source)
	echo "before$1: the spot's $2 pixels centre on $3 $4; its centre carried to frame $1 lands at $5 $6"
	awk -v n="$2" -v c="$3" -v r="$4" -v pc="$5" -v pr="$6" 'BEGIN {
		d = sqrt((c - pc) ^ 2 + (r - pr) ^ 2); print "distance: " d " px"; exit !(n >= 20 && d <= 1.5) }'
}
# spot_rides FRAME: the dragged spot moved from the first frame's place as
# the crate carries the drag's target (within a pixel: the crate's turn
# foreshortens the spot a little), and the target's pixel shows the spot's
# red, which the unedited frame does not
spot_rides() {
	set -- "$1" $(spot "frame$1") $(spot frame0) $(at "$1" Target) $(at 0 Target)
	echo "frame$1: the dragged spot's $2 pixels centre on $3 $4 (frame 0: $6 $7); the target carried lands at $8 $9 (frame 0: ${10} ${11})"
	awk -v c="$3" -v r="$4" -v c0="$6" -v r0="$7" -v tc="$8" -v tr="$9" -v tc0="${10}" -v tr0="${11}" -v n="$2" 'BEGIN {
		d = sqrt((c - c0 - (tc - tc0)) ^ 2 + (r - r0 - (tr - tr0)) ^ 2)
		print "the spot'"'"'s move against the target'"'"'s: " d " px apart"; exit !(n >= 20 && d <= 1) }' || return 1
	red() { "$IMGTOOL" probe "$mr/$1.png" "$2" "$3" 1 --rgb | awk '{ print (($1 > 2 * $2) ? "red" : "not red") }'; }
	a=$(red "frame$1" "$8" "$9") b=$(red "before$1" "$8" "$9")
	echo "the target's pixel: $a after the edit, $b before"
	[ "$a" = red ] && [ "$b" = "not red" ]
}
for f in 0 1 2; do
	check "moving-receiver frame $f, unedited: the spot is where the crate's motion carries its centre (the check can tell)" \
		spot_carried "$f"
	[ "$f" = 0 ] && what="the dragged spot sits on the drag's target" ||
		what="the dragged spot rides on the crate: it moved as the crate carries the drag's target"
	check "moving-receiver frame $f: $what" spot_rides "$f"
done

# a frame rendered alone parses the reference frame itself: the same file
# (the example's cache and bake options, as scripts/example passes them)
options=$(grep -v '^#' "$srcdir/examples/moving-receiver/bake.opts" | sed 's/^cache *//; s/--\([a-z0-9]*\) \([^ ]*\)/\1=\2/g')
alone() {
	DRAPE_CACHE=$mr/drape-cache DRAPE_BAKE_OPTIONS=$options render_image moving-receiver alone Declare=Drape=1 +KFI0 +KFF2 +KI0 +KF1 +SF2 +EF2 +WT1 &&
		cmp "$mr/alone2.png" "$mr/frame2.png"
}
check "moving-receiver: frame 2 rendered alone is the same file as frame 2 of the animation" alone
one_bake() {
	n=$(ls "$mr/drape-cache"/*.vdb | grep -cv -- '-solve-')
	echo "$n bake(s) in the cache"
	[ "$n" -eq 1 ]
}
check "moving-receiver: the three frames share one bake, the first frame's" one_bake
# the block does not depend on the clock: the shot solves it once, and
# every later frame, and a frame rendered again, reads that solution
one_solve() {
	n=$(ls "$mr/drape-cache"/*-solve-*.vdb | wc -l)
	echo "$n solution(s) in the cache"
	[ "$n" -eq 1 ] || return 1
	grep "solution" "$mr/alone.log"
	grep -q "drape: block 1's solution, unchanged: $mr/drape-cache/" "$mr/alone.log" &&
		! grep -q "drape: solved block" "$mr/alone.log"
}
check "moving-receiver: the shot solves its block once; frame 2 alone reads that solution" one_solve
# ... and what it reads is what a solve gives: frame 2 alone with the bake
# but no solution in its cache solves, and makes the same file
solved_afresh() {
	mkdir -p "$mr/cold-cache"
	for f in "$mr/drape-cache"/*.vdb; do
		case $f in *-solve-*) ;; *) cp "$f" "$mr/cold-cache/" ;; esac
	done
	DRAPE_CACHE=$mr/cold-cache DRAPE_BAKE_OPTIONS=$options render_image moving-receiver cold Declare=Drape=1 +KFI0 +KFF2 +KI0 +KF1 +SF2 +EF2 +WT1 || return 1
	grep "solved block" "$mr/cold.log" || return 1
	cmp "$mr/cold2.png" "$mr/frame2.png"
}
check "moving-receiver: frame 2 solved afresh is the same file as with the kept solution" solved_afresh

# ---- a shadow edited on the moving crate rides on it too --------------------
# (the caster, a ball on a post, is part of the crate; the light shines
# straight down, so the ball's own shadow on the crate stays where it is on
# it as the crate slides and turns)
s=$tmp/shadow
mkdir -p "$s"
cat >"$s/scene.pov" <<'EOF'
#version 3.7;
#ifndef (Drape) #declare Drape = 1; #end
global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }
camera { location <0.6, 2.8, -3.4> look_at <0.6, 0.45, 0.1> angle 55 }
light_source { <0, 10, 0> color rgb 1.1 parallel point_at <0, 0, 0> }
light_source { <-3, 6, -4> color rgb 0.4 shadowless }
plane { y, 0 pigment { color rgb 0.85 } }
#declare Crate = union {
  box { <-0.5, 0, -0.5>, <0.5, 1, 0.5> }
  sphere { <0.2, 1.5, 0.2>, 0.12 }
  cylinder { <0.2, 1, 0.2>, <0.2, 1.4, 0.2>, 0.02 }
  pigment { color rgb 0.9 }
}
object { Crate rotate y * 30 * clock translate <1.2, 0, 0> * clock }
#if (Drape)
drape { shadow light 1 drag <0.2, 1, 0.2>, <-0.2, 1, -0.2> region { <0, 1, -0.05>, 0.5 } }
#end
EOF
render_shadow() {
	render_in "$s" "$1" "resolution=128 levels=4" 160x120 "$2"
}
check "a crate carrying a ball on a post, its shadow edited, renders" render_shadow edited Declare=Drape=1
check "... and unedited" render_shadow before Declare=Drape=0
# shadow_rides FRAME: where the edit darkened the crate's top (the edited
# frame against the unedited one: the shadow at its new place) is where
# the crate carries the point of its top that frame 0 showed there (within
# a pixel and a half, the projection's rounding)
cam="0.6 2.8 -3.4 0.6 0.45 0.1 55 160 120"
shadow_rides() {
	# shellcheck disable=SC2086
	set -- "$1" $("$IMGTOOL" shadow "$s/edited$1.png" "$s/before$1.png") $("$IMGTOOL" shadow "$s/edited0.png" "$s/before0.png")
	# shellcheck disable=SC2086
	w=$("$IMGTOOL" unproject $cam "$6" "$7" y 1) && p=$("$IMGTOOL" project $cam $(carried $w "$1")) || return 1
	echo "frame $1: the darkened $2 pixels centre on $3 $4; frame 0's ($6 $7: the crate's top at $w) carried lands at $p"
	echo "$2 $3 $4 $p" | awk '{ d = sqrt(($2 - $4 - 0.5) ^ 2 + ($3 - $5 - 0.5) ^ 2)
		print "distance: " d " px"; exit !($1 >= 10 && d <= 1.5) }'
}
for f in 0 1 2; do
	check "frame $f: the crate's edited shadow rides on it, as the crate carries the drag's target" shadow_rides "$f"
done

# ---- a block that follows a moving object: its handles move with it --------
# A block slides across the floor; its shadow, dragged over the floor at
# the first frame, is dragged the same way in every frame: `follow Block`
# carries the handles and the region by the block's motion.  (The light is
# parallel: the block's own shadow slides with it.)
fw=$tmp/follow
mkdir -p "$fw"
cat >"$fw/scene.pov" <<'EOF'
#version 3.7;
#ifndef (Drape) #declare Drape = 1; #end
#ifndef (Follow) #declare Follow = 1; #end
global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }
camera { location <0.6, 3.2, -2.2> look_at <0.6, 0, 0.6> angle 60 }
light_source { <-1, 3, 2> color rgb 1.1 parallel point_at <0, 0, 0> }
light_source { <3, 5, -5> color rgb 0.3 shadowless }
#declare Floor = plane { y, 0 }
object { Floor pigment { color rgb 0.85 } }
#declare Block = box { <-0.25, 0, 0.3>, <0.25, 0.6, 0.7> }
object { Block translate <clock, 0, 0> pigment { color rgb <0.7, 0.3, 0.2> } }
#if (Drape)
drape {
  shadow light 1
  #if (Follow) follow Block #end
  drag <0.25, 0, 0.05>, <0.6, 0, -0.3>
  region { <0.4, 0, -0.1>, 0.55 }
}
#end
EOF
follow_options="resolution=128 levels=4 only=Floor box=-1,-0.2,-1.2,2.6,1,1.2"
render_follow() {
	img=$1
	shift
	render_in "$fw" "$img" "$follow_options" 160x120 "$@"
}
check "a block's shadow edit that follows it renders" render_follow edited Declare=Drape=1
check "... without 'follow'" render_follow still Declare=Drape=1 Declare=Follow=0
check "... and unedited" render_follow before Declare=Drape=0
# dragged_along IMAGE FRAME: where the edit darkened the floor at that
# frame is where the block's motion (clock FRAME / 2 along x) carries what
# frame 0 darkened; prints the distance in pixels
fcam="0.6 3.2 -2.2 0.6 0 0.6 60 160 120"
dragged_along() {
	# shellcheck disable=SC2046
	set -- "$1" "$2" $("$IMGTOOL" shadow "$fw/$1$2.png" "$fw/before$2.png") $("$IMGTOOL" shadow "$fw/${1}0.png" "$fw/before0.png")
	# shellcheck disable=SC2086
	w=$("$IMGTOOL" unproject $fcam "$7" "$8" y 0) || return 1
	# shellcheck disable=SC2086
	p=$("$IMGTOOL" project $fcam $(echo "$w $2" | awk '{ print $1 + $4 / 2, $2, $3 }')) || return 1
	echo "$1 frame $2: the darkened $3 pixels centre on $4 $5; frame 0's ($7 $8: the floor at $w) carried by the block lands at $p"
	echo "$4 $5 $p" | awk '{ printf "distance: %.2f px\n", sqrt(($1 - $3 - 0.5) ^ 2 + ($2 - $4 - 0.5) ^ 2) }'
}
follows() {
	d=$(dragged_along edited "$1" | tee /dev/stderr | sed -n 's/^distance: //p' | cut -d' ' -f1)
	awk -v d="$d" 'BEGIN { exit !(d <= 1.5) }'
}
stays() {
	d=$(dragged_along still "$1" | tee /dev/stderr | sed -n 's/^distance: //p' | cut -d' ' -f1)
	awk -v d="$d" 'BEGIN { exit !(d > 5) }'
}
for f in 1 2; do
	check "frame $f: the shadow edit following the block is dragged along with it" follows "$f"
done
check "frame 2 without 'follow': the edit stays where the first frame had it (the check can tell)" stays 2
sed 's/follow Block/follow Blocks/' "$fw/scene.pov" >"$fw/unknown.pov"
unknown_object() {
	! (cd "$fw" && DRAPE_CACHE=$fw/cache DRAPE_BAKE_OPTIONS=$follow_options "$POVRAY_DRAPE" +Iunknown.pov \
		+W16 +H12 -D -P +FN "+O$fw/unknown.png") >"$fw/unknown.log" 2>&1 &&
		grep -q "line 16: Parse Error: drape: 'Blocks' names no object" "$fw/unknown.log"
}
check "follow with a name no object has is an error at its line" unknown_object

# ---- every component rides: the whole world moves ---------------------------
# Camera, light and objects all turn and slide with the clock, so every
# frame shows the same picture, edited or not, if an edit of a reflection,
# a refraction, a caustic or indirect light rides on its moving receiver.
# The same edit with a bake of its own (not carried: it stays in the world
# as the world moves on) shows that the check can tell.
wm=$tmp/world
mkdir -p "$wm"
cat >"$wm/scene.pov" <<'EOF'
#version 3.7;
#ifndef (Drape) #declare Drape = 1; #end
#ifndef (Edit) #declare Edit = 1; #end // 1 reflection, 2 refraction, 3 caustic, 4 indirect
#ifndef (Own) #declare Own = 0; #end   // 1: a bake of its own, ref.vdb, which is not carried
#declare World = transform { rotate y * 25 * clock translate <0.6, 0, 0.4> * clock }
global_settings {
  assumed_gamma 1.0
  #if (Edit = 3) photons { spacing 0.02 autostop 0 } #end
  #if (Edit = 4) radiosity { count 60 error_bound 0.5 recursion_limit 1 pretrace_start 0.08 pretrace_end 0.04 } #end
}
camera { location <0, 2.4, -2.6> look_at <0, 0.3, 0.4> angle 50 transform World }
light_source { <-2, 5, -1> color rgb 1.2 transform World }
box { <-2, -1, -1>, <2, 0, 2.5>
  pigment { checker color rgb 0.8 color rgb 0.3 scale 0.4 translate 0.01 }
  finish { diffuse 0.7 #if (Edit = 1) reflection 0.35 #end }
  transform World }
sphere { <-0.5, 0.35, 0.6>, 0.35 pigment { color rgb <0.9, 0.15, 0.1> }
  #if (Edit = 4) finish { emission 3 diffuse 0 } #end
  transform World }
#if (Edit = 2)
box { <0.1, 0, -0.2>, <0.9, 0.5, -0.15> pigment { color rgbf <1, 1, 1, 0.9> } interior { ior 1.3 } transform World }
#end
#if (Edit = 3)
sphere { <0.6, 0.3, 0.7>, 0.3 pigment { color rgbf <1, 1, 1, 0.95> } finish { diffuse 0 }
  interior { ior 1.5 } photons { target refraction on reflection off } transform World }
#end
#if (Drape)
drape {
  #if (Own) bake "ref.vdb" #end
  #switch (Edit)
  #case (1) reflection drag <-0.5, 0, 0.1>, <0.1, 0, 0.0> region { <-0.3, 0, 0.2>, 1.2 } #break
  #case (2) refraction drag <0.4, 0.25, -0.2>, <0.6, 0.3, -0.2> region { <0.5, 0.25, -0.2>, 0.5 } #break
  #case (3) caustic drag <0.75, 0, 1.0>, <0.95, 0, 0.5> region { <0.8, 0, 0.8>, 1.0 } #break
  #case (4) indirect drag <-0.5, 0, 0.2>, <0.2, 0, 0.1> region { <-0.3, 0, 0.2>, 1.2 } #break
  #end
}
#end
EOF
# world IMAGE EDIT OPTIONS...: frames 0 and 1 (clock 0 and 1), 120x90
world() {
	img=$1 e=$2
	shift 2
	(cd "$wm" && DRAPE_CACHE=$wm/cache DRAPE_BAKE_OPTIONS=resolution=64 "$POVRAY_DRAPE" +Iscene.pov +W120 +H90 \
		-D -P +FN +KFI0 +KFF1 +KI0 +KF1 +WT1 "+O$wm/$img.png" Declare=Edit="$e" "$@") >"$wm/$img.log" 2>&1 ||
		{ tail -n 5 "$wm/$img.log"; return 1; }
}
# mean_diff A B: the mean difference of two frames, in levels per channel
mean_diff() {
	"$IMGTOOL" diff "$wm/$1.png" "$wm/$2.png" | sed 's/.* mean \([0-9.]*\) .*/\1/'
}
# rides EDIT: frame 1 is frame 0 again, within what the unedited frames
# differ by (photons and radiosity differ a little as the world turns),
# and three times nearer it than the same edit that stays in the world
rides() {
	e=$1
	world "c$e" "$e" Declare=Drape=1 && world "p$e" "$e" Declare=Drape=0 || return 1
	bake=$(sed -n "s/^drape: the scene's bake, unchanged: //p; s/^drape: baked the scene.* into //p" "$wm/c$e.log" | head -n 1)
	cp "$bake" "$wm/ref.vdb" && world "w$e" "$e" Declare=Drape=1 Declare=Own=1 || return 1
	edit=$(mean_diff "c${e}0" "p${e}0") carried=$(mean_diff "c${e}0" "c${e}1")
	plain=$(mean_diff "p${e}0" "p${e}1") stays=$(mean_diff "w${e}0" "w${e}1")
	echo "mean differences: the edit at frame 0 $edit; frame 1 against frame 0: carried $carried, unedited $plain, the edit left in the world $stays"
	awk -v e="$edit" -v c="$carried" -v p="$plain" -v s="$stays" 'BEGIN {
		exit !(e >= 0.09 && c <= 1.5 * p + 0.01 && s >= 3 * c && s >= 0.1) }'
}
check "a reflection edited on a moving floor rides on it" rides 1
check "a refraction edited on a moving glass rides on it" rides 2
check "a caustic edited on a moving floor rides on it" rides 3
check "indirect light edited on a moving floor rides on it" rides 4

# ---- a deforming mesh: each triangle carries its part of the edit -----------
# A sheet (a mesh2 whose vertices move, its triangles the same, as
# exporters write animated meshes) bends up towards +x.  The shadow of a
# ball above it, dragged across it at the first frame, stays on the same
# part of the sheet: where the sheet's bend carries the target.  The light
# is parallel and straight down, so the ball's own shadow stays put.
dm=$tmp/deform
mkdir -p "$dm"
cat >"$dm/scene.pov" <<'EOF'
#version 3.7;
#ifndef (Drape) #declare Drape = 1; #end
#ifndef (Own) #declare Own = 0; #end // 1: a bake of its own, ref.vdb, which is not carried
global_settings { assumed_gamma 1.0 }
background { color rgb <0.6, 0.7, 0.9> }
camera { location <0, 2.6, -2.6> look_at <0.2, 0, 0.1> angle 50 }
light_source { <0, 10, 0> color rgb 1.1 parallel point_at <0, 0, 0> }
light_source { <-3, 6, -4> color rgb 0.4 shadowless }
#declare N = 16;
#macro Lift(X) (0.3 * clock * (X + 1) * (X + 1) / 4) #end
mesh2 {
  vertex_vectors { (N + 1) * (N + 1)
    #for (J, 0, N) #for (I, 0, N)
      #declare X = -1 + 2 * I / N;
      , <X, Lift(X), -1 + 2 * J / N>
    #end #end
  }
  face_indices { 2 * N * N
    #for (J, 0, N - 1) #for (I, 0, N - 1)
      #declare A = J * (N + 1) + I;
      , <A, A + 1, A + N + 2>, <A, A + N + 2, A + N + 1>
    #end #end
  }
  pigment { color rgb 0.85 }
}
sphere { <-0.2, 0.8, 0>, 0.12 pigment { color rgb <0.8, 0.3, 0.2> } }
#if (Drape)
drape {
  #if (Own) bake "ref.vdb" #end
  shadow light 1
  drag <-0.2, 0, 0>, <0.5, 0, 0.1>
  region { <0.15, 0, 0.05>, 0.6 }
}
#end
EOF
render_deform() {
	img=$1
	shift
	render_in "$dm" "$img" resolution=96 160x120 "$@"
}
check "a bending sheet with a shadow dragged across it renders" render_deform edited Declare=Drape=1
check "... and unedited" render_deform before Declare=Drape=0
no_deform_warning() {
	n=$(grep -c "Parse Warning: drape" "$dm/edited.log" || true)
	echo "$n drape warnings"
	[ "$n" -eq 0 ]
}
check "the sheet deforms without a warning: its triangles are the reference frame's" no_deform_warning
dcam="0 2.6 -2.6 0.2 0 0.1 50 160 120"
# bent X Y Z FRAME: where the bend carries a point of the flat sheet
bent() {
	echo "$1 $2 $3 $4" | awk '{ c = $4 / 2; printf "%.9g %.9g %.9g\n", $1, 0.3 * c * ($1 + 1) ^ 2 / 4, $3 }'
}
# sheet_rides FRAME IMAGE: the darkened part of IMAGE (against the unedited
# frame: the dragged shadow) centres where the bend carries frame 0's
# (within a pixel and a half)
sheet_rides() {
	# shellcheck disable=SC2046
	set -- "$1" $("$IMGTOOL" shadow "$dm/$2$1.png" "$dm/before$1.png") $("$IMGTOOL" shadow "$dm/edited0.png" "$dm/before0.png")
	# shellcheck disable=SC2046,SC2086
	w=$("$IMGTOOL" unproject $dcam "$6" "$7" y 0) && p=$("$IMGTOOL" project $dcam $(bent $w "$1")) || return 1
	echo "frame $1: the darkened $2 pixels centre on $3 $4; frame 0's ($6 $7: the sheet at $w) carried by the bend lands at $p"
	echo "$2 $3 $4 $p" | awk '{ d = sqrt(($2 - $4 - 0.5) ^ 2 + ($3 - $5 - 0.5) ^ 2)
		print "distance: " d " px"; exit !($1 >= 10 && d <= 1.5) }'
}
for f in 0 1 2; do
	check "frame $f: the shadow dragged across the bending sheet rides on it" sheet_rides "$f" edited
done
# the same edit with a bake of its own is not carried: it stays in the
# world, which the bent sheet has left at frame 2 (so the check can tell)
not_carried() {
	bake=$(sed -n "s/^drape: the scene's bake, unchanged: //p; s/^drape: baked the scene.* into //p" "$dm/edited.log" | head -n 1)
	cp "$bake" "$dm/ref.vdb" && render_deform own Declare=Drape=1 Declare=Own=1 || return 1
	if sheet_rides 2 own; then return 1; fi
}
check "frame 2: the same edit not carried (a bake of its own) does not ride" not_carried

# ---- what cannot ride: warnings at the block, and the signal kept ----------
w=$tmp/warn
mkdir -p "$w"
cat >"$w/scene.pov" <<'EOF'
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 3, -4> look_at <0, 0.5, 0> angle 50 }
light_source { <-3, 6, -4> color rgb 1 }
plane { y, 0 pigment { checker color rgb 0.9 color rgb 0.5 scale 0.1 } }
sphere { <0, 0.5, 0>, 0.5 + 0.002 * clock pigment { checker color rgb <1, 0, 0> color rgb 1 scale 0.1 } }
#if (clock > 0.4)
  box { <0.25, 0, -0.55>, <0.45, 0.2, -0.35> pigment { checker color rgb <0, 0, 1> color rgb 1 scale 0.05 } }
#end
#ifndef (Drape) #declare Drape = 1; #end
#if (Drape)
drape {
  texture
  drag <0, 0.5, -0.5>, <0.1, 0.6, -0.48>
  drag <-0.35, 0, -0.45>, <-0.2, 0, -0.55>
  region { <0, 0.3, -0.6>, 0.6 }
}
#end
EOF
render_warn() {
	render_in "$w" "$1" resolution=64 80x60 "$2"
}
check "a scene whose sphere grows and whose box appears renders" render_warn edited Declare=Drape=1
check "... and without its block" render_warn plain Declare=Drape=0
warned() {
	n=$(grep -c "line 12: Parse Warning: drape: $1" "$w/edited.log" || true)
	echo "$n warnings at the block's line (12) beginning '$1'"
	[ "$n" -eq "$2" ]
}
check "the sphere changed other than by its transforms: a warning at the block in frames 1 and 2" \
	warned "sphere (scene.pov:6) changed" 2
check "the box is not in the reference frame: a warning in frames 1 and 2" \
	warned "box (scene.pov:8) is not in" 2
no_more_warnings() {
	n=$(grep -c "Parse Warning: drape" "$w/edited.log" || true)
	echo "$n drape warnings in all"
	[ "$n" -eq 4 ]
}
check "... and no other warning (none at the reference frame itself)" no_more_warnings
# same_at IMAGE-A IMAGE-B X Y Z: the pixel of that scene point is the same
same_at() {
	# shellcheck disable=SC2046
	set -- "$1" "$2" $("$IMGTOOL" project 0 3 -4 0 0.5 0 50 80 60 "$3" "$4" "$5")
	a=$("$IMGTOOL" probe "$w/$1.png" "$3" "$4" 1 --rgb) b=$("$IMGTOOL" probe "$w/$2.png" "$3" "$4" 1 --rgb)
	echo "pixel $3,$4: $1 $a, $2 $b"
	[ "$a" = "$b" ]
}
changed_at() {
	if same_at "$@"; then return 1; fi
}
check "frame 0: the edit moves the sphere's texture (the checks below can tell)" \
	changed_at edited0 plain0 0.05 0.55 -0.49
check "frame 2: the grown sphere keeps its own texture" same_at edited2 plain2 0.05 0.55 -0.49
check "frame 2: the new box keeps its own texture" same_at edited2 plain2 0.35 0.1 -0.55
check "frame 2: the floor's edit still shows" "$IMGTOOL" differs "$w/edited2.png" "$w/plain2.png" 10

# A union slides; its sphere also grows, so that part cannot ride, but
# the box it sits on still carries the edit on its top.
u=$tmp/union
mkdir -p "$u"
cat >"$u/scene.pov" <<'EOF'
#version 3.7;
global_settings { assumed_gamma 1.0 }
camera { location <0, 2.2, -2> look_at <0, 0.3, 0> angle 40 }
light_source { <-3, 6, -4> color rgb 1 }
plane { y, 0 pigment { color rgb 0.7 } }
union {
  box { <-0.4, 0, -0.3>, <0.4, 0.3, 0.3> }
  sphere { <-0.12, 0.42, 0>, 0.12 + 0.01 * clock }
  pigment { gradient x color_map { [0 color rgb <0, 0.5, 0>] [1 color rgb 1] } scale 0.3 }
  translate <0.3 * clock, 0, 0>
}
#ifndef (Drape) #declare Drape = 1; #end
#if (Drape)
drape {
  texture
  drag <0.12, 0.3, -0.1>, <0.22, 0.3, -0.1>
  region { <0.05, 0.32, -0.05>, 0.3 }
}
#end
EOF
render_union() {
	render_in "$u" "$1" "resolution=96 box=-1,-0.1,-1,1.4,1,1" 120x90 "$2"
}
check "a sliding union whose sphere grows, its box's top edited, renders" render_union edited Declare=Drape=1
check "... and without its block" render_union plain Declare=Drape=0
part_warned() {
	n=$(grep -c "line 14: Parse Warning: drape: union (scene.pov:6): part 2 of" "$u/edited.log" || true)
	echo "$n warnings naming the union's part 2 at the block's line (14)"
	[ "$n" -eq 2 ] && [ "$(grep -c "Parse Warning: drape" "$u/edited.log")" -eq 2 ] && grep -q "^ its 2 changed since the reference frame" "$u/edited.log"
}
check "the union's grown sphere is named as its changed part, in frames 1 and 2, and nothing else" part_warned
# on_union IMAGE-A IMAGE-B X Y Z FRAME: whether the pixel of the union's
# point (where it is at frame 0) carried to FRAME is the same in both
on_union() {
	x=$(awk -v x="$3" -v f="$6" 'BEGIN { print x + 0.3 * f / 2 }')
	# shellcheck disable=SC2046
	set -- "$1" "$2" $("$IMGTOOL" project 0 2.2 -2 0 0.3 0 40 120 90 "$x" "$4" "$5")
	a=$("$IMGTOOL" probe "$u/$1.png" "$3" "$4" 1 --rgb) b=$("$IMGTOOL" probe "$u/$2.png" "$3" "$4" 1 --rgb)
	echo "pixel $3,$4: $1 $a, $2 $b"
	[ "$a" = "$b" ]
}
off_union() {
	if on_union "$@"; then return 1; fi
}
# the sphere's side facing the drag, and the target on the box's top
check "frame 0: the edit moves the sphere's texture too (the check below can tell)" \
	off_union edited0 plain0 -0.02 0.44 -0.06 0
check "frame 2: the grown sphere keeps its own texture" on_union edited2 plain2 -0.02 0.44 -0.06 2
for f in 0 1 2; do
	check "frame $f: the box's top, a part that rides, keeps its edit where the union carries it" \
		off_union "edited$f" "plain$f" 0.22 0.3 -0.1 "$f"
done

# the reference frame must parse: its errors stop the frame that needs it
sed 's/^#version 3.7;/#version 3.7;\n#if (clock = 0) #error "no reference" #end/' "$w/scene.pov" >"$w/bad.pov"
bad_reference() {
	! (cd "$w" && DRAPE_CACHE=$w/cache "$POVRAY_DRAPE" +Ibad.pov +W16 +H12 -D -P +FN +KFI0 +KFF2 +KI0 +KF1 \
		+SF1 +EF1 "+O$w/bad.png") >"$w/bad.log" 2>&1 &&
		grep -q "drape: the scene does not parse at its" "$w/bad.log"
}
check "a scene that does not parse at its reference frame stops that frame, saying so" bad_reference

done_testing
