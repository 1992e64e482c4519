# SPDX-License-Identifier: GPL-3.0-or-later
# The examples rendered by povray-drape at 160x120 with one render thread:
# each against its committed golden images (max and mean channel
# difference; a failing comparison leaves a diff image), and semantic
# checks computed from the renders, so a golden image cannot hide a wrong
# result.  UPDATE_GOLDEN=1 rewrites the golden images from these renders.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

out=$tmp/out

examples="shadow-wall dome-shadow primitives two-lights decoupled texture-rock keyframed"
# ---- each example rendered, against its golden images ------------------
render_checks $examples
golden_checks $examples
stock_golden_checks $examples

# ---- shadow-wall: the shadow went from the floor to the wall -------------
sw=$out/shadow-wall
shadow_moved_to_target() {
	set -- $(drags_of "$srcdir/examples/shadow-wall/edits.drape")
	[ $# -eq 6 ] || { echo "expected one drag"; return 1; }
	set -- $(pixel_of shadow-wall "$4" "$5" "$6")
	tc=$1 tr=$2
	set -- $("$IMGTOOL" shadow "$sw/before.png" "$sw/noshadow.png")
	bn=$1 bc=$2 br=$3
	set -- $("$IMGTOOL" shadow "$sw/after.png" "$sw/noshadow.png")
	an=$1 ac=$2 ar=$3
	echo "drag target at pixel $tc,$tr; shadow mask before: $bn pixels around $bc,$br; after: $an around $ac,$ar"
	# the mask rose in the image by a tenth of its height at least and
	# came nearer the target; and the target pixel itself is shaded
	b=$(luminance "$sw/before.png" "$tc" "$tr")
	a=$(luminance "$sw/after.png" "$tc" "$tr")
	echo "target pixel: before $b, after $a"
	awk -v tc="$tc" -v tr="$tr" -v bc="$bc" -v br="$br" -v ac="$ac" -v ar="$ar" -v a="$a" -v b="$b" 'BEGIN {
		db = (bc - tc) ^ 2 + (br - tr) ^ 2; da = (ac - tc) ^ 2 + (ar - tr) ^ 2
		exit !(ar < br - 12 && da < db / 4 && a < 0.67 * b) }'
}
check "shadow-wall: the shadow mask moved up from the floor to the drag target on the wall" shadow_moved_to_target
# measured at the target itself, in a disc of the bake's voxel (the source,
# under the box, is hidden from the camera)
shadow_arrived() {
	# its source is hidden: the disc there may be empty, the target's not
	# shellcheck disable=SC2046
	target_arrived shadow-wall before after noshadow noshadow \
		$(drags_of "$srcdir/examples/shadow-wall/edits.drape")
}
check "shadow-wall: the shadow fills the drag target's disc after the edit, and did not before" shadow_arrived

# the map is read by all render threads at once: two threads must give
# the single thread's pixels (the scene has no jitter)
two_threads() {
	render_image shadow-wall after-2threads +WT2 Declare=Drape=1 &&
		same_pixels "$sw/after.png" "$sw/after-2threads.png"
}
check "shadow-wall: the edited render is the same on two render threads" two_threads

# ---- dome-shadow: the shadow went from the floor onto another object -----
dome_arrived() {
	# shellcheck disable=SC2046
	target_arrived dome-shadow before after noshadow noshadow \
		$(drags_of "$srcdir/examples/dome-shadow/edits.drape")
}
check "dome-shadow: the post's shadow fills the drag target's disc on the dome after the edit, and did not before" dome_arrived

# ---- primitives: a scene of primitives whose block names no bake ---------
primitives_arrived() {
	set -- $(drags_of "$srcdir/examples/primitives/edits.drape")
	signal_arrived primitives before after noshadow noshadow "$@"
}
check "primitives: the block's shadow left its place on the floor plane for the drag's target" \
	primitives_arrived
check "primitives: the render baked the scene into the example's cache, once (beside it: the block's solution)" \
	sh -c "[ \$(ls '$out/primitives/drape-cache' | grep -cv -- -solve-) = 1 ] && grep -q 'baked the scene' '$out/primitives/after.log'"

# ---- two-lights: only light 1's shadow moves -----------------------------
tl=$out/two-lights
check "two-lights: with light 1 dark, the edit of its shadow changes no pixel" \
	same_pixels "$tl/light2-before.png" "$tl/light2-after.png"
light1_moved() {
	set -- $(drags_of "$srcdir/examples/two-lights/edits.drape")
	set -- $(pixel_of two-lights "$4" "$5" "$6")
	b=$(luminance "$tl/before.png" "$1" "$2")
	a=$(luminance "$tl/after.png" "$1" "$2")
	echo "drag target: before $b after $a"
	awk -v b="$b" -v a="$a" 'BEGIN { exit !(a < 0.85 * b) }'
}
check "two-lights: light 1's shadow reaches its drag target" light1_moved
# measured: light 1's own contribution (the render minus the one with light
# 1 dark) at the target after the edit is the source's before
light1_carried() {
	signal_carried two-lights before after light2-before light2-after \
		$(drags_of "$srcdir/examples/two-lights/edits.drape")
}
check "two-lights: what light 1 gives the source before, it gives the target after" light1_carried

# pixels outside the region of influence (its sphere, widened by the map's
# reach 3 sigma <= 3 r_M < 0.1) are bitwise unchanged
unchanged_outside_region() {
	set -- $(sed -n 's/^[ \t]*region[ \t]*{[ \t]*<\([^>]*\)>[ \t]*,[ \t]*\([0-9.]*\).*/\1 \2/p' \
		"$srcdir/examples/two-lights/edits.drape" | tr ',' ' ')
	cx=$1 cy=$2 cz=$3 r=$(awk -v r="$4" 'BEGIN { print r + 0.1 }')
	c0=160 r0=120 c1=-1 r1=-1
	for sx in -1 1; do for sy in -1 1; do for sz in -1 1; do
		p=$(pixel_of two-lights $(awk -v cx="$cx" -v cy="$cy" -v cz="$cz" -v r="$r" \
			-v sx=$sx -v sy=$sy -v sz=$sz 'BEGIN { print cx + sx * r, cy + sy * r, cz + sz * r }')) ||
			{ echo "the region reaches behind the camera"; return 1; }
		set -- $p
		[ "$1" -lt "$c0" ] && c0=$1; [ "$1" -gt "$c1" ] && c1=$1
		[ "$2" -lt "$r0" ] && r0=$2; [ "$2" -gt "$r1" ] && r1=$2
	done; done; done
	echo "region box: columns $c0..$c1, rows $r0..$r1"
	"$IMGTOOL" outside "$tl/before.png" "$tl/after.png" "$c0" "$r0" "$c1" "$r1"
}
check "two-lights: pixels outside the region's reach are unchanged" unchanged_outside_region

# ---- decoupled: each block moves its own component -----------------------
dc=$out/decoupled
check "decoupled: without shadows, both blocks give the texture block's image" \
	same_pixels "$dc/noshadow-after.png" "$dc/noshadow-texture-only.png"
check "decoupled: on a plain floor, both blocks give the shadow block's image" \
	same_pixels "$dc/plain-after.png" "$dc/plain-shadow-only.png"
differs() { "$IMGTOOL" differs "$1" "$2"; } # fails when an image is missing
each_alone() {
	differs "$dc/before.png" "$dc/shadow-only.png" && differs "$dc/before.png" "$dc/texture-only.png"
}
check "decoupled: each block alone changes the image" each_alone
# the shadow block's drag: the shadow's own contribution (the render minus
# the one without shadows) at its target after the edit is the source's
# before (95 % of the source's darkness arrives: -111 against -117)
decoupled_shadow_carried() {
	signal_carried decoupled texture-only after noshadow-texture-only noshadow-after \
		$(drags_of "$srcdir/examples/decoupled/edits.drape" | head -n 1)
}
check "decoupled: the shadow at the shadow block's target is the source's" \
	decoupled_shadow_carried

# the texture block's drag, measured without shadows: the checker at its
# target after the edit is the source's before
decoupled_texture_carried() {
	signal_carried decoupled noshadow-before noshadow-texture-only - - \
		$(drags_of "$srcdir/examples/decoupled/edits.drape" | sed -n 2p)
}
check "decoupled: the checker at the texture block's target after is the source's before" \
	decoupled_texture_carried

# ---- texture-rock: the pattern at the target is the source's -------------
tr=$out/texture-rock
texture_slid() {
	src=$(sed -n 's/^#declare Source = <\([^>]*\)>.*/\1/p' "$srcdir/examples/texture-rock/scene.pov" | tr ',' ' ')
	dst=$(sed -n 's/^#declare Target = <\([^>]*\)>.*/\1/p' "$srcdir/examples/texture-rock/scene.pov" | tr ',' ' ')
	set -- $(pixel_of texture-rock $src)
	s=$(luminance "$tr/flat-before.png" "$1" "$2")
	set -- $(pixel_of texture-rock $dst)
	t=$(luminance "$tr/flat-before.png" "$1" "$2")
	a=$(luminance "$tr/flat-after.png" "$1" "$2")
	echo "pigment: source before $s, target before $t, target after $a"
	awk -v s="$s" -v t="$t" -v a="$a" 'BEGIN { d = a - s; if (d < 0) d = -d; e = t - s; if (e < 0) e = -e; exit !(d < 12 && e > 40) }'
}
check "texture-rock: after the edit the target shows the source's pigment" texture_slid
texture_carried() {
	signal_carried texture-rock flat-before flat-after - - \
		$(declared_of texture-rock Source) $(declared_of texture-rock Target)
}
check "texture-rock: the pigment at the target after the edit is the source's, in a voxel's disc" texture_carried
# Drape against the space deformation, measured: at the rock's vertices
# near the target (on the side the camera sees), a pigment-only render
# shows the pigment that the map's own answer (drape solve and remap of
# the block) had before; the space deformation, which moves the texture
# through the rock, does so at far fewer of them
texture_vs_space() {
	d=$tmp/out/texture-rock
	src=$(declared_of texture-rock Source) dst=$(declared_of texture-rock Target)
	set -- $src $dst
	printf 'drape { bake "%s" texture drag <%s, %s, %s>, <%s, %s, %s> region { <%s, %s, %s>, 2 } }\n' \
		"$d/texture-rock.vdb" "$1" "$2" "$3" "$4" "$5" "$6" "$1" "$2" "$3" >"$d/block.drape"
	"$DRAPE" solve -q "$d/texture-rock.vdb" "$d/block.drape" -o "$d/block-solution.vdb" || return 1
	# the rock's vertices within 0.3 of the target, on the side facing the camera
	set -- $(camera_of texture-rock)
	awk -v tx="$4" -v ty="$5" -v tz="$6" -v ex="$1" -v ey="$2" -v ez="$3" -v T="$dst" 'BEGIN { split(T, t, " ") }
		$1 == "v" { dx = $2 - t[1]; dy = $3 - t[2]; dz = $4 - t[3]
			if (dx * dx + dy * dy + dz * dz < 0.09 && $2 * (ex - $2) + $3 * (ey - $3) + $4 * (ez - $4) > 0) print $2, $3, $4 }' \
		"$d/rock.obj" >"$d/near.txt"
	"$DRAPE" remap "$d/texture-rock.vdb" "$d/block-solution.vdb" <"$d/near.txt" >"$d/from.txt" || return 1
	n=0 drape_ok=0 space_ok=0
	while read -r px py pz && read -r fx fy fz <&3; do
		p=$(pixel_of texture-rock "$px" "$py" "$pz") f=$(pixel_of texture-rock "$fx" "$fy" "$fz")
		s=$("$IMGTOOL" probe "$d/flat-before.png" $f 0 --rgb)
		a=$("$IMGTOOL" probe "$d/flat-after.png" $p 0 --rgb)
		w=$("$IMGTOOL" probe "$d/flat-space.png" $p 0 --rgb)
		n=$((n + 1))
		echo "$s $a" | awk '{ exit !(($1-$4)^2 + ($2-$5)^2 + ($3-$6)^2 < 40 ^ 2) }' && drape_ok=$((drape_ok + 1))
		echo "$s $w" | awk '{ exit !(($1-$4)^2 + ($2-$5)^2 + ($3-$6)^2 < 40 ^ 2) }' && space_ok=$((space_ok + 1))
	done <"$d/near.txt" 3<"$d/from.txt"
	echo "$n surface points near the target: Drape shows the pigment of the point the map takes each from at $drape_ok, the space deformation at $space_ok"
	[ "$n" -ge 20 ] && [ $((10 * drape_ok)) -ge $((9 * n)) ] && [ $((10 * (drape_ok - space_ok))) -ge $((2 * n)) ]
}
check "texture-rock: Drape carries the pigment along the rock's surface, the space deformation does not" \
	texture_vs_space

# ---- keyframed: frame 0 is the unedited image, the others move on --------
kf=$out/keyframed
check "keyframed: frame 0 (a drag of length 0) is the unedited image" \
	same_pixels "$kf/before.png" "$kf/frame0.png"
frames_differ() {
	for k in 1 2 3 4; do
		differs "$kf/frame$((k - 1)).png" "$kf/frame$k.png" || return 1
	done
}
check "keyframed: every frame differs from the one before" frames_differ
# a frame of the animation is the scene at that clock, re-parsed and
# re-solved: a single render at clock 0.5 gives frame 2's pixels exactly
single_frame() {
	render_image keyframed single-0.5 +WT1 +K0.5 Declare=Drape=1 &&
		same_pixels "$kf/frame2.png" "$kf/single-0.5.png" &&
		"$IMGTOOL" differs "$kf/frame1.png" "$kf/single-0.5.png"
}
check "keyframed: frame 2 of the animation is bitwise the single render at clock 0.5" single_frame
# where each frame's shadow went: frame k is clock k/4, whose drag takes
# Grab to Swing(Grab, <0.5, 0, 0>, -45 * clock) (scene.pov), a target on
# lit floor that the shadow did not reach before
keyframed_target() { # K: "X Y Z" of frame K's drag target
	set -- "$1" $(declared_of keyframed Grab)
	awk -v k="$1" -v x="$2" -v y="$3" -v z="$4" 'BEGIN {
		a = 45 * k / 4 * atan2(0, -1) / 180; px = 0.5; pz = 0
		dx = x - px; dz = z - pz
		print px + dx * cos(a) + dz * sin(a), y, pz - dx * sin(a) + dz * cos(a) }'
}
keyframed_arrived() { # K
	ta='' tb=''
	signal_arrived keyframed before "frame$1" noshadow noshadow \
		$(declared_of keyframed Grab) $(keyframed_target "$1") || [ -n "${ta:-}" ] || return 1
	awk -v tb="${tb%% *}" -v ta="${ta%% *}" 'BEGIN { exit !(tb < 0.2 && ta >= 0.5) }'
}
for k in 1 2 3 4; do
	check "keyframed: frame $k's shadow reaches that frame's drag target (lit floor before)" keyframed_arrived $k
done

check "the renders wrote nothing beside the examples in the source tree" source_untouched

done_testing
