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

golden=$srcdir/tests/povray/golden
diffs=${DIFF_DIR:-$PWD/tests/povray/diff}
mkdir -p "$diffs"
out=$tmp/out

for name in shadow-wall two-lights decoupled texture-rock keyframed; do
	check "$name renders before and after its edit" render_example "$name"
done

# ---- golden images -------------------------------------------------------
for g in "$golden"/*.png; do
	base=$(basename "$g" .png)
	name=${base%%.*}
	image=${base#*.}
	if [ "${UPDATE_GOLDEN:-}" = 1 ]; then
		cp "$out/$name/$image.png" "$g"
	fi
	check "$name/$image matches its golden image (max 48, mean 0.1)" \
		"$IMGTOOL" diff "$g" "$out/$name/$image.png" --max 48 --mean 0.1 \
		--out "$diffs/$base.diff.png"
done

# ---- shadow-wall: the shadow is where the drags say ----------------------
sw=$out/shadow-wall
dark_at_targets() {
	drags_of "$srcdir/examples/shadow-wall/edits.drape" >"$tmp/drags"
	[ -s "$tmp/drags" ] || { echo "no drags read"; return 1; }
	while read -r fx fy fz tx ty tz; do
		set -- $(pixel_of shadow-wall "$tx" "$ty" "$tz")
		b=$(luminance "$sw/before.png" "$1" "$2")
		a=$(luminance "$sw/after.png" "$1" "$2")
		set -- $(pixel_of shadow-wall "$fx" "$fy" "$fz")
		s=$(luminance "$sw/before.png" "$1" "$2")
		echo "target <$tx,$ty,$tz>: before $b after $a; source in shadow before: $s"
		# lit wall before, shadowed after: darker by a third at least
		awk -v b="$b" -v a="$a" -v s="$s" 'BEGIN { exit !(a < 0.67 * b && s < 0.67 * b) }' || return 1
	done <"$tmp/drags"
}
check "shadow-wall: each drag target on the wall is lit before and in shadow after" dark_at_targets

# pixels outside the region of influence (its sphere, widened by the map's
# reach 3 sigma <= 3 r_M < 0.1) are bitwise unchanged
unchanged_outside_region() {
	set -- $(sed -n 's/^[ \t]*region[ \t]*{[ \t]*<\([^>]*\)>[ \t]*,[ \t]*\([0-9.]*\).*/\1 \2/p' \
		"$srcdir/examples/shadow-wall/edits.drape" | tr ',' ' ')
	cx=$1 cy=$2 cz=$3 r=$(awk -v r="$4" 'BEGIN { print r + 0.1 }')
	c0=160 r0=120 c1=-1 r1=-1
	for sx in -1 1; do for sy in -1 1; do for sz in -1 1; do
		set -- $(pixel_of shadow-wall $(awk -v cx="$cx" -v cy="$cy" -v cz="$cz" -v r="$r" \
			-v sx=$sx -v sy=$sy -v sz=$sz 'BEGIN { print cx + sx * r, cy + sy * r, cz + sz * r }'))
		[ "$1" -lt "$c0" ] && c0=$1; [ "$1" -gt "$c1" ] && c1=$1
		[ "$2" -lt "$r0" ] && r0=$2; [ "$2" -gt "$r1" ] && r1=$2
	done; done; done
	echo "region box: columns $c0..$c1, rows $r0..$r1"
	"$IMGTOOL" outside "$sw/before.png" "$sw/after.png" "$c0" "$r0" "$c1" "$r1"
}
check "shadow-wall: pixels outside the region's reach are unchanged" unchanged_outside_region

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

# ---- decoupled: each block moves its own component -----------------------
dc=$out/decoupled
check "decoupled: without shadows, both blocks give the texture block's image" \
	same_pixels "$dc/noshadow-after.png" "$dc/noshadow-texture-only.png"
check "decoupled: on a plain floor, both blocks give the shadow block's image" \
	same_pixels "$dc/plain-after.png" "$dc/plain-shadow-only.png"
differs() { ! "$IMGTOOL" diff "$1" "$2" --max 0 --mean 0; }
check "decoupled: each block alone changes the image" \
	sh -c "! '$IMGTOOL' diff '$dc/before.png' '$dc/shadow-only.png' --max 0 --mean 0 &&
	       ! '$IMGTOOL' diff '$dc/before.png' '$dc/texture-only.png' --max 0 --mean 0"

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
check "texture-rock: Drape and the space deformation give different images" \
	differs "$tr/after.png" "$tr/space.png"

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

done_testing
