# SPDX-License-Identifier: GPL-3.0-or-later
# Per-object edits (`shadow light 1 object Chair`, `reflection object
# Ball`, `caustic object Ring`), rendered by povray-drape at 160x120 with one render thread: the
# named object's signal goes to the drag's target, and where only another
# object's signal shows, the edited render is the unedited one, pixel for
# pixel.  The masks come from renders of each object alone (Only=N) with
# and without its signal.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

out=$tmp/out
examples="object-shadow object-reflection object-caustic"
render_checks $examples
golden_checks $examples
stock_golden_checks $examples

# ---- object-shadow: the chair's shadow up the wall, the stool's stays ----
os=$out/object-shadow
check "object-shadow: where only the stool's shadow darkens the floor, the edited render is the unedited one" \
	"$IMGTOOL" kept "$os/before.png" "$os/after.png" 40 \
	"$os/stool.png" "$os/stool-noshadow.png" \
	"$os/chair.png" "$os/chair-noshadow.png" "$os/chair-after.png" "$os/chair-noshadow.png"
# the same edit moving the light's whole shadow moves the stool's too: the
# check above could tell
whole_moves_the_stool() {
	sed 's/ object Chair//' "$srcdir/examples/object-shadow/edits.drape" >"$os/whole.drape"
	render_image object-shadow whole-after +WT1 Declare=Drape=0 "+HI$os/whole.drape" || return 1
	! "$IMGTOOL" kept "$os/before.png" "$os/whole-after.png" 40 \
		"$os/stool.png" "$os/stool-noshadow.png" \
		"$os/chair.png" "$os/chair-noshadow.png" "$os/chair-after.png" "$os/chair-noshadow.png"
}
check "object-shadow: a whole-shadow edit changes those pixels (the check can fail)" whole_moves_the_stool
# the chair's shadow fills the drag target's disc after the edit and did
# not before (its source lies behind the chair, out of sight)
chair_arrived() {
	# shellcheck disable=SC2046
	target_arrived object-shadow chair chair-after chair-noshadow chair-noshadow \
		$(drags_of "$srcdir/examples/object-shadow/edits.drape")
}
check "object-shadow: the chair's shadow fills the drag target's disc on the wall after the edit" chair_arrived
# a second block moves the stool's shadow of the same light elsewhere: both
# hold (the chair's still fills its target on the wall)
two_blocks() {
	printf 'drape { bake "object-shadow.vdb" shadow light 1 object Stool drag <1.05, 0, 1.65>, <1.6, 0, 0.5> region { <1.2, 0, 1.1>, 1.3 } }\n' \
		>"$os/stool.drape"
	render_image object-shadow two-blocks +WT1 Declare=Drape=1 "+HI$os/stool.drape" || return 1
	"$IMGTOOL" differs "$os/after.png" "$os/two-blocks.png" 100 || return 1
	set -- $(drags_of "$srcdir/examples/object-shadow/edits.drape")
	r=$(voxel_px object-shadow "$4" "$5" "$6" | awk '{ r = $1 + 1; print r < 2 ? 2 : r }')
	set -- $(pixel_of object-shadow "$4" "$5" "$6")
	f=$("$IMGTOOL" near "$os/two-blocks.png" "$os/noshadow.png" "$1" "$2" "$r" 30) || return 1
	echo "the chair's drag target ($1,$2): ${f%% *} of its disc shadowed"
	awk -v f="${f%% *}" 'BEGIN { exit !(f >= 0.8) }'
}
check "object-shadow: a second block moves the stool's shadow of the same light; the chair's stays on the wall" two_blocks
full_arrived() {
	# shellcheck disable=SC2046
	target_arrived object-shadow before after noshadow noshadow \
		$(drags_of "$srcdir/examples/object-shadow/edits.drape")
}
check "object-shadow: with the stool beside it too" full_arrived

# the parts' filters are per render thread: two threads give one thread's
# pixels (the scene has no jitter)
two_threads() {
	render_image object-shadow after-2threads +WT2 Declare=Drape=1 &&
		same_pixels "$os/after.png" "$os/after-2threads.png"
}
check "object-shadow: the edited render is the same on two render threads" two_threads

# ---- object-reflection: the ball's reflection slides, the block's stays --
orf=$out/object-reflection
check "object-reflection: where only the block's reflection shows, the edited render is the unedited one" \
	"$IMGTOOL" kept "$orf/before.png" "$orf/after.png" 200 \
	"$orf/block.png" "$orf/empty.png" \
	"$orf/ball.png" "$orf/empty.png" "$orf/ball-after.png" "$orf/empty.png"
ball_arrived() {
	# shellcheck disable=SC2046
	signal_arrived object-reflection ball ball-after empty empty \
		$(declared_of object-reflection Source) $(declared_of object-reflection Target)
}
check "object-reflection: the ball's reflection is seen at the drag target after the edit" ball_arrived
whole_moves_the_block() {
	# shellcheck disable=SC2046
	set -- $(declared_of object-reflection Source) $(declared_of object-reflection Target)
	printf 'drape { bake "object-reflection.vdb" reflection drag <%s, %s, %s>, <%s, %s, %s> region { <%s, %s, %s>, 2 } }\n' \
		"$1" "$2" "$3" "$4" "$5" "$6" "$1" "$2" "$3" >"$orf/whole.drape"
	render_image object-reflection whole-after +WT1 Declare=Drape=0 "+HI$orf/whole.drape" || return 1
	! "$IMGTOOL" kept "$orf/before.png" "$orf/whole-after.png" 200 \
		"$orf/block.png" "$orf/empty.png" \
		"$orf/ball.png" "$orf/empty.png" "$orf/ball-after.png" "$orf/empty.png"
}
check "object-reflection: a whole-reflection edit changes those pixels (the check can fail)" whole_moves_the_block
check "object-reflection: on a matte floor the edit changes no pixel" \
	same_pixels "$orf/matte-before.png" "$orf/matte-after.png"

# ---- object-caustic: the ring's caustic moves, the ball's stays ----------
oc=$out/object-caustic
# a photon gather sums the photons nearest the point, of every object: where
# the ring's photons are too few to show in the ring's own render they
# still take part in the ball's gather there, and move it by a level or
# two; nowhere more
check "object-caustic: where only the ball's caustic lights the floor, the edited render is the unedited one within 2 levels" \
	"$IMGTOOL" kept "$oc/before.png" "$oc/after.png" 200 \
	"$oc/ball.png" "$oc/ball-nophotons.png" \
	"$oc/ring.png" "$oc/ring-nophotons.png" "$oc/ring-after.png" "$oc/ring-nophotons.png" --max 2
whole_moves_the_ball() {
	# shellcheck disable=SC2046
	set -- $(declared_of object-caustic Source) $(declared_of object-caustic Target)
	printf 'drape { bake "object-caustic.vdb" caustic drag <%s, %s, %s>, <%s, %s, %s> region { <0, 0, 0>, 2 } }\n' \
		"$1" "$2" "$3" "$4" "$5" "$6" >"$oc/whole.drape"
	render_image object-caustic whole-after +WT1 Declare=Drape=0 "+HI$oc/whole.drape" || return 1
	! "$IMGTOOL" kept "$oc/before.png" "$oc/whole-after.png" 200 \
		"$oc/ball.png" "$oc/ball-nophotons.png" \
		"$oc/ring.png" "$oc/ring-nophotons.png" "$oc/ring-after.png" "$oc/ring-nophotons.png" --max 2
}
check "object-caustic: a whole-caustic edit changes those pixels by more (the check can fail)" whole_moves_the_ball
# with the ring alone, moving its caustic is moving the whole caustic: the
# same pixels as the whole-caustic edit
ring_alone_is_whole() {
	render_image object-caustic ring-whole-after +WT1 Declare=Drape=0 Declare=Only=1 "+HI$oc/whole.drape" &&
		same_pixels "$oc/ring-after.png" "$oc/ring-whole-after.png" &&
		"$IMGTOOL" differs "$oc/ring.png" "$oc/ring-after.png" 200
}
check "object-caustic: with the ring alone, 'caustic object Ring' renders what 'caustic' renders, and moves it" ring_alone_is_whole
# the ring's caustic itself: its cusp at the drag's source before is at
# the target after (the ring alone, photons against none)
ring_cusp_arrived() {
	# shellcheck disable=SC2046
	signal_arrived object-caustic ring ring-after ring-nophotons ring-nophotons \
		$(declared_of object-caustic Source) $(declared_of object-caustic Target) 100
}
check "object-caustic: the ring's caustic cusp at the drag's source before is at its target after" ring_cusp_arrived
check "object-caustic: without photons the edit changes no pixel" \
	same_pixels "$oc/nophotons.png" "$oc/nophotons-after.png"

check "the renders wrote nothing beside the examples in the source tree" source_untouched

done_testing
