# SPDX-License-Identifier: GPL-3.0-or-later
# Per-object edits (`shadow light 1 object Chair`, `reflection object
# Ball`), rendered by povray-drape at 160x120 with one render thread: the
# named object's signal goes to the drag's target, and where only another
# object's signal shows, the edited render is the unedited one, pixel for
# pixel.  The masks come from renders of each object alone (Only=N) with
# and without its signal.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
skip_without_povray

out=$tmp/out
examples="object-shadow object-reflection"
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
	set -- $(drags_of "$srcdir/examples/object-shadow/edits.drape")
	ta='' tb=''
	signal_arrived object-shadow chair chair-after chair-noshadow chair-noshadow "$@" || [ -n "${ta:-}" ] || return 1
	awk -v tb="${tb%% *}" -v ta="${ta%% *}" 'BEGIN { exit !(tb < 0.2 && ta >= 0.8) }'
}
check "object-shadow: the chair's shadow fills the drag target's disc on the wall after the edit" chair_arrived
full_arrived() {
	set -- $(drags_of "$srcdir/examples/object-shadow/edits.drape")
	ta='' tb=''
	signal_arrived object-shadow before after noshadow noshadow "$@" || [ -n "${ta:-}" ] || return 1
	awk -v tb="${tb%% *}" -v ta="${ta%% *}" 'BEGIN { exit !(tb < 0.2 && ta >= 0.8) }'
}
check "object-shadow: with the stool beside it too" full_arrived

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

done_testing
