# SPDX-License-Identifier: GPL-3.0-or-later
# Sourced by the povray-drape tests (after tests/tap.sh): rendering the
# examples small and single-threaded, and reading their cameras and drags
# so the semantic checks follow the example files.

# skip_without_povray: ends the test as skipped when povray-drape is not
# built (make povray) or the suite runs in the sanitizer tree.
skip_without_povray() {
	if [ ! -x "${POVRAY_DRAPE:-}" ]; then
		echo "1..0 # SKIP povray-drape is not built (make -C build povray)"
		exit 0
	fi
}

# when the test began: nothing it renders may write into the source tree
: >"$tmp/.began"
# source_untouched: a check that the examples' folders hold no file made
# since (a cache beside a scene there: bakes, kept solutions)
source_untouched() {
	made=$(find "$srcdir/examples" -newer "$tmp/.began" -print)
	[ -z "$made" ] || { echo "written into the source tree: $made"; return 1; }
	echo "nothing written under $srcdir/examples"
}

# render_example NAME: scripts/example at 160x120, one render thread.
render_example() {
	DRAPE_OUT=$tmp/out DRAPE_BUILD=$DRAPE_BUILD \
		sh "$srcdir/scripts/example" "$1" --size 160x120 -- +WT1
}

# render_image NAME IMAGE POV-RAY-OPTIONS...: one more render of the
# example at 160x120 into $tmp/out/NAME/IMAGE.png, beside its others
render_image() {
	ex=$(cd "$srcdir/examples/$1" && pwd)
	dir=$tmp/out/$1
	img=$2
	shift 2
	# the cache (bakes, kept solutions) in the output, not beside the scene
	(cd "$dir" && DRAPE_CACHE=${DRAPE_CACHE:-$dir/drape-cache} "$POVRAY_DRAPE" "+I$ex/scene.pov" "+L$ex" +W160 +H120 -D -P +FN \
		"+O$dir/$img.png" "$@") >"$dir/$img.log" 2>&1 ||
		{ tail -n 5 "$dir/$img.log"; return 1; }
}

# camera_of NAME: "LX LY LZ AX AY AZ ANGLE" from the example's scene.pov.
camera_of() {
	awk '
	function vec(s) { sub(/^[^<]*</, "", s); sub(/>.*/, "", s); gsub(/,/, " ", s); return s }
	/^[ \t]*location[ \t]*</ { loc = vec($0) }
	/^[ \t]*look_at[ \t]*</ { at = vec($0) }
	/^[ \t]*angle[ \t]/ { ang = $2 }
	END { print loc, at, ang }' "$srcdir/examples/$1/scene.pov"
}

# drags_of FILE: one "FX FY FZ TX TY TZ" line per literal drag.
drags_of() {
	sed -n 's/^[ \t]*drag[ \t]*<\([^>]*\)>[ \t]*,[ \t]*<\([^>]*\)>.*/\1 \2/p' "$1" | tr ',' ' '
}

# pixel_of NAME X Y Z: "COL ROW" of a scene point in the 160x120 render.
pixel_of() {
	n=$1
	shift
	# shellcheck disable=SC2046
	"$IMGTOOL" project $(camera_of "$n") 160 120 "$@"
}

# luminance IMAGE COL ROW: the mean of a 5x5 patch, 0..255.
luminance() {
	"$IMGTOOL" probe "$1" "$2" "$3" 2
}

# same_pixels A B: the two PNGs have identical pixels.
same_pixels() {
	"$IMGTOOL" diff "$1" "$2" --max 0 --mean 0
}

# declared_of NAME IDENT: "X Y Z" of `#declare IDENT = <X, Y, Z>;` in the
# example's scene.pov.
declared_of() {
	sed -n "s/^#declare $2 = <\([^>]*\)>;.*/\1/p" "$srcdir/examples/$1/scene.pov" | tr ',' ' '
}

# render_checks NAME...: one case per example, rendered into $out by
# render_example.
render_checks() {
	for example in "$@"; do
		check "$example renders before and after its edit" render_example "$example"
	done
}

# voxel_px NAME X Y Z: the example's bake voxel at that point, in pixels of
# the 160x120 render
voxel_px() {
	n=$1
	shift
	v=$("$DRAPE" info --json "$tmp/out/$n/$n.vdb" | sed 's/.*"voxel_size":\([^,]*\),.*/\1/')
	# shellcheck disable=SC2046
	set -- $(pixel_of "$n" "$@") $(pixel_of "$n" $(awk -v x="$1" -v y="$2" -v z="$3" -v v="$v" 'BEGIN { print x + v, y, z }'))
	awk -v a="$1" -v b="$2" -v c="$3" -v d="$4" 'BEGIN { print sqrt((c - a) ^ 2 + (d - b) ^ 2) }'
}

# signal_arrived NAME BEFORE AFTER OFF-BEFORE OFF-AFTER SX SY SZ TX TY TZ
# [MIN]: where the edited component went.  Its signal is what a render
# with the component has and the render without it (OFF-*) has not (MIN
# in the sum of the channels, 30 by default).  It must fill most of a
# small disc around the drag's source before the edit and around its
# target after it; the disc's radius is the bake's voxel projected at the
# target plus a pixel, at least two pixels.
signal_arrived() {
	n=$1 b=$2 a=$3 ob=$4 oa=$5
	shift 5
	min=${7:-30}
	dir=$tmp/out/$n
	r=$(voxel_px "$n" "$4" "$5" "$6" | awk '{ r = $1 + 1; print r < 2 ? 2 : r }')
	set -- $(pixel_of "$n" "$1" "$2" "$3") $(pixel_of "$n" "$4" "$5" "$6")
	sb=$("$IMGTOOL" near "$dir/$b.png" "$dir/$ob.png" "$1" "$2" "$r" "$min") || return 1
	ta=$("$IMGTOOL" near "$dir/$a.png" "$dir/$oa.png" "$3" "$4" "$r" "$min") || return 1
	tb=$("$IMGTOOL" near "$dir/$b.png" "$dir/$ob.png" "$3" "$4" "$r" "$min") || return 1
	echo "disc of $r px: the signal fills ${sb%% *} of it at the source ($1,$2) before, ${tb%% *} at the target ($3,$4) before and ${ta%% *} there after"
	awk -v sb="${sb%% *}" -v ta="${ta%% *}" 'BEGIN { exit !(sb >= 0.5 && ta >= 0.5) }'
}

# target_arrived NAME BEFORE AFTER OFF-BEFORE OFF-AFTER SX SY SZ TX TY TZ:
# signal_arrived for a drag whose source the camera may not see (an empty
# disc there is no failure): the signal fills under a fifth of the
# target's disc before the edit and four fifths of it at least after.
target_arrived() {
	ta='' tb=''
	signal_arrived "$@" || [ -n "${ta:-}" ] || return 1
	awk -v tb="${tb%% *}" -v ta="${ta%% *}" 'BEGIN { exit !(tb < 0.2 && ta >= 0.8) }'
}

# signal_carried NAME BEFORE AFTER OFF-BEFORE OFF-AFTER SX SY SZ TX TY TZ:
# the component's own contribution (a render with it minus the render
# without it, in linear light) at the drag's target after the edit is what it was at the
# source before: within 35 % of how far the target's own contribution was
# from the source's (which must differ by 20 at least, or the check could
# not tell).  Discs as in signal_arrived.
signal_carried() {
	n=$1 b=$2 a=$3 ob=$4 oa=$5
	shift 5
	dir=$tmp/out/$n
	r=$(voxel_px "$n" "$4" "$5" "$6" | awk '{ r = $1 + 1; print r < 2 ? 2 : r }')
	set -- $(pixel_of "$n" "$1" "$2" "$3") $(pixel_of "$n" "$4" "$5" "$6")
	# OFF "-": the component is the colour itself (a texture)
	offb=$dir/$ob.png offa=$dir/$oa.png
	[ "$ob" != - ] || offb=-
	[ "$oa" != - ] || offa=-
	sb=$("$IMGTOOL" contrib "$dir/$b.png" "$offb" "$1" "$2" "$r") || return 1
	tb=$("$IMGTOOL" contrib "$dir/$b.png" "$offb" "$3" "$4" "$r") || return 1
	ta=$("$IMGTOOL" contrib "$dir/$a.png" "$offa" "$3" "$4" "$r") || return 1
	echo "disc of $r px; the component's contribution: at the source ($1,$2) before: $sb; at the target ($3,$4) before: $tb, after: $ta"
	echo "$sb $tb $ta" | awk '{
		ref = sqrt(($4 - $1) ^ 2 + ($5 - $2) ^ 2 + ($6 - $3) ^ 2)
		moved = sqrt(($7 - $1) ^ 2 + ($8 - $2) ^ 2 + ($9 - $3) ^ 2)
		printf "target after vs source before: %.1f; target before vs source before: %.1f\n", moved, ref
		exit !(ref >= 20 && moved <= 0.35 * ref) }'
}

# The golden comparison: renders are deterministic (one render thread), so
# the bound is tight: no channel off by more than 16, and at most 96
# pixels (0.5 % of 160x120) off by more than 2.  A one-pixel shift of a
# shadow's edge fails it.
GOLDEN_TOLERANCE="--max 16 --mean 0.05 --over 2 --count 96"

# golden_checks NAME...: each example's renders in $out against its
# golden images tests/povray/golden/NAME.IMAGE.png; a failure leaves a
# diff image in $DIFF_DIR.  UPDATE_GOLDEN=1 rewrites the golden images
# from the renders, and reports those cases as skipped, not passed.
golden_checks() {
	golden=$srcdir/tests/povray/golden
	diffs=${DIFF_DIR:-$PWD/tests/povray/diff}
	mkdir -p "$diffs"
	for example in "$@"; do
		for g in "$golden/$example".*.png; do
			[ -f "$g" ] || continue
			base=$(basename "$g" .png)
			image=${base#*.}
			name="$example/$image matches its golden image ($GOLDEN_TOLERANCE)"
			if [ "${UPDATE_GOLDEN:-}" = 1 ]; then
				cp "$out/$example/$image.png" "$g"
				skip "$name" "UPDATE_GOLDEN=1 rewrote $g"
				continue
			fi
			# shellcheck disable=SC2086
			check "$name" "$IMGTOOL" diff "$g" "$out/$example/$image.png" $GOLDEN_TOLERANCE \
				--out "$diffs/$base.diff.png"
		done
	done
}

# stock_golden_checks NAME...: each example's unedited golden ("before")
# against the same scene rendered by Debian's own povray, which shares no
# code with Drape: the goldens are not only snapshots of our own output.
stock_golden_checks() {
	stock=$(command -v povray || true)
	for example in "$@"; do
		g=$srcdir/tests/povray/golden/$example.before.png
		[ -f "$g" ] || continue
		name="$example/before: its golden image is what Debian's povray renders"
		if [ -z "$stock" ]; then
			skip "$name" "Debian's povray is not installed (scripts/setup)"
			continue
		fi
		check "$name" stock_matches "$example" "$g"
	done
}

# stock_matches NAME GOLDEN: renders the example's "before" line with
# Debian's povray and compares it with GOLDEN.
stock_matches() {
	ex=$(cd "$srcdir/examples/$1" && pwd)
	dir=$tmp/out/$1
	decl=""
	for a in $(sed -n 's/^before[[:space:]]*//p' "$ex/renders"); do
		case $a in *=*) decl="$decl Declare=$a" ;; *) decl="$decl $a" ;; esac
	done
	# shellcheck disable=SC2086
	(cd "$dir" && povray "+I$ex/scene.pov" "+L$ex" +W160 +H120 -D -P -V +FN +WT1 \
		"+O$dir/stock-before.png" $decl) >"$dir/stock-before.log" 2>&1 ||
		{ tail -n 5 "$dir/stock-before.log"; return 1; }
	# shellcheck disable=SC2086
	"$IMGTOOL" diff "$2" "$dir/stock-before.png" $GOLDEN_TOLERANCE
}
