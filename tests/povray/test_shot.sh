# SPDX-License-Identifier: GPL-3.0-or-later
# A shot with a moving caster: examples/sliding-shadow's three frames at
# 160x120 with one render thread, against their golden images.  Per frame,
# the shadow the edit dragged up the still wall moved as the box's motion
# carries the drag's target (measured on the image); without `follow` it
# does not (the check can tell); the frames share one bake and solve their
# block each (its handles move); a frame rendered alone is the same file.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

out=$tmp/out
ss=$out/sliding-shadow
# the render date in the PNGs: a fixed one, so frames compare as files
SOURCE_DATE_EPOCH=1700000000
export SOURCE_DATE_EPOCH

render_checks sliding-shadow
golden_checks sliding-shadow
check "sliding-shadow: nothing written beside the example's scene" source_untouched

# carried X Y Z FRAME: the box's motion at that frame (clock FRAME / 2)
# applied to a point where it stood at the first frame: POV-Ray's
# translate -Centre, rotate y * Turn * clock, translate Centre + Slide * clock
turn=$(sed -n 's/^#declare Turn = \([0-9.]*\);.*/\1/p' "$srcdir/examples/sliding-shadow/scene.pov")
centre=$(declared_of sliding-shadow Centre)
slide=$(declared_of sliding-shadow Slide)
carried() {
	echo "$1 $2 $3 $4 $turn $centre $slide" | awk '{
		c = $4 / 2; a = $5 * c * atan2(0, -1) / 180
		x = $1 - $6; y = $2 - $7; z = $3 - $8
		printf "%.9g %.9g %.9g\n", x * cos(a) + z * sin(a) + $6 + $9 * c, y + $7 + $10 * c,
			-x * sin(a) + z * cos(a) + $8 + $11 * c }'
}
# target_at FRAME: "COL ROW" of the drag's target carried to that frame,
# in a centroid's units
target_at() {
	# shellcheck disable=SC2046
	pixel_of sliding-shadow $(carried $(declared_of sliding-shadow Target) "$1") --centroid
}
# dragged IMAGE FRAME: "COUNT COL ROW" of the pixels the edit darkened
# (IMAGE's frame against the unedited one): the shadow where it went
dragged() {
	"$IMGTOOL" shadow "$ss/$1$2.png" "$ss/before$2.png"
}
# moved_by IMAGE FRAME: the distance in pixels between the dragged
# shadow's move since frame 0 and the carried target's
moved_by() {
	# shellcheck disable=SC2046
	set -- "$1" "$2" $(dragged "$1" "$2") $(dragged "$1" 0) $(target_at "$2") $(target_at 0)
	echo "$1$2: the darkened $3 pixels centre on $4 $5 (frame 0: $7 $8); the target carried lands at $9 ${10} (frame 0: ${11} ${12})" >&2
	awk -v c="$4" -v r="$5" -v c0="$7" -v r0="$8" -v tc="$9" -v tr="${10}" -v tc0="${11}" -v tr0="${12}" -v n="$3" 'BEGIN {
		if (n < 200) { print "no dragged shadow"; exit }
		printf "%.2f\n", sqrt((c - c0 - (tc - tc0)) ^ 2 + (r - r0 - (tr - tr0)) ^ 2) }'
}
# rides FRAME: the dragged shadow moved as the box carries the target
# (within a pixel and a half: the turn changes the shadow's shape a little),
# and the carried target's pixel is in its shadow, which the unedited
# frame does not have there
rides() {
	k=$1
	d=$(moved_by frame "$k") || return 1
	echo "the dragged shadow's move against the carried target's: $d px"
	awk -v d="$d" 'BEGIN { exit !(d <= 1.5) }' || return 1
	# shellcheck disable=SC2046
	set -- $(pixel_of sliding-shadow $(carried $(declared_of sliding-shadow Target) "$k"))
	a=$(luminance "$ss/frame$k.png" "$1" "$2") b=$(luminance "$ss/before$k.png" "$1" "$2")
	echo "the target's pixel $1 $2: $a after the edit, $b before"
	awk -v a="$a" -v b="$b" 'BEGIN { exit !(a < 0.67 * b) }'
}
for f in 0 1 2; do
	[ "$f" = 0 ] && what="the shadow is dragged up the wall, onto the drag's target" ||
		what="the shadow dragged up the wall kept its place relative to the box: it moved as the box carries the target"
	check "sliding-shadow frame $f: $what" rides "$f"
done
# without `follow` the edit stays where frame 0 had it: the shadow on the
# wall does not keep up with the box
stays() {
	d=$(moved_by still 2) || return 1
	echo "without follow, the dragged shadow's move against the carried target's: $d px"
	awk -v d="$d" 'BEGIN { exit !(d > 5) }'
}
check "sliding-shadow frame 2 without follow: the shadow lags the box (the check above can tell)" stays
check "sliding-shadow frame 0: follow changes nothing at the reference frame" \
	same_pixels "$ss/frame0.png" "$ss/still0.png"

# one bake for the shot; a solution per frame, as follow moves the handles
bakes_and_solutions() {
	b=$(ls "$ss/drape-cache"/*.vdb | grep -cv -- '-solve-')
	s=$(grep -c "drape: solved block 1" "$ss/frame.log")
	echo "$b bake(s) in the cache; the shot solved its block $s times"
	[ "$b" -eq 1 ] && [ "$s" -eq 3 ]
}
check "sliding-shadow: the frames share one bake and solve their block each" bakes_and_solutions
# a frame rendered alone parses the reference frame itself and reads its
# kept solution: the same file as that frame of the whole animation
options=$(grep -v '^#' "$srcdir/examples/sliding-shadow/bake.opts" | sed 's/^cache *//; s/--\([a-z0-9]*\) \([^ ]*\)/\1=\2/g')
alone() {
	DRAPE_BAKE_OPTIONS=$options render_image sliding-shadow alone Declare=Drape=1 +KFI0 +KFF2 +KI0 +KF1 +SF1 +EF1 +WT1 &&
		grep -q "drape: block 1's solution, unchanged" "$ss/alone.log" &&
		cmp "$ss/alone1.png" "$ss/frame1.png"
}
check "sliding-shadow: frame 1 rendered alone is the same file as frame 1 of the animation" alone

done_testing
