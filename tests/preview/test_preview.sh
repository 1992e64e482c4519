# SPDX-License-Identifier: GPL-3.0-or-later
# drape-preview under Xvfb with Mesa's llvmpipe, driven by --script: a
# drag of the shadow-wall box's shadow from the floor onto the wall, saved,
# and undone; the saved file, the backup and the screenshots are checked.
set -eu
. "${srcdir:-.}/tests/tap.sh"
preview=${DRAPE_PREVIEW:-}
if [ ! -x "$preview" ] || ! command -v xvfb-run >/dev/null 2>&1; then
	echo "1..0 # SKIP drape-preview is not built, or no xvfb-run"
	exit 0
fi
sh "$srcdir/examples/shadow-wall/generate" "$tmp"
"$DRAPE" bake -q --points 20000 "$tmp/room.obj" -o "$tmp/shadow-wall.vdb"
# the example's own camera and light, so that the preview shows what
# povray-drape renders, and points project to pixels as in imgtool
camera="2.6 4.6 -3.4 0 0.6 1.8 52"
preview() { # OPTIONS...: a 640x480 run, quitting after its script
	(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" "$preview" shadow-wall.vdb \
		room.obj box.obj --size 640x480 --camera "$(echo $camera | tr ' ' ,)" \
		--light -1.5,5,-4 --exit "$@")
}
pixel() { # X Y Z: its pixel in the 640x480 frame
	# shellcheck disable=SC2086
	"$IMGTOOL" project $camera 640 480 "$@"
}
# from the shadow on the floor behind the box to the wall, in three moves
set -- $(pixel 0.75 0 1.5) $(pixel 0.6 1.3 3)
cat >"$tmp/drag.events" <<E
# press on the shadow, drag it up the wall, save, look, undo, look
press $1 $2
move $((($1 * 2 + $3) / 3)) $((($2 * 2 + $4) / 3))
move $((($1 + $3 * 2) / 3)) $((($2 + $4 * 2) / 3))
move $3 $4
release $3 $4
key ctrl+s
screenshot $tmp/after.png
key ctrl+z
screenshot $tmp/undone.png
E
run preview --edits edits.drape --screenshot "$tmp/before.png" --script "$tmp/drag.events"
check "a scripted drag, save and undo run" exit_is 0
saved_on_the_wall() {
	cat "$tmp/edits.drape"
	# drag <x_c>, <y_c>: y_c on the wall (z = 3), well above the floor
	sed -n 's/^ *drag <[^>]*>, <\([^>]*\)>.*/\1/p' "$tmp/edits.drape" | tr ',' ' ' |
		awk '{ exit !(NR == 1 && $3 > 2.99 && $2 > 1.0) }'
}
check "the saved .drape has the drag, its target on the wall" saved_on_the_wall
check "the saved file parses and solves (drape solve)" \
	"$DRAPE" solve -q "$tmp/shadow-wall.vdb" "$tmp/edits.drape" -o "$tmp/solution.vdb"
shadow_went_up() {
	# where the drag darkened the frame (the moved shadow) and where it
	# lit it (the floor the shadow left)
	set -- $("$IMGTOOL" gain "$tmp/before.png" "$tmp/after.png" 90)
	nn=$1 nr=$3
	set -- $("$IMGTOOL" gain "$tmp/after.png" "$tmp/before.png" 90)
	on=$1 or=$3
	echo "darkened: $nn pixels around row $nr; lit: $on pixels around row $or"
	awk -v nr="$nr" -v or="$or" -v nn="$nn" 'BEGIN { exit !(nn > 1000 && nr < or - 40) }'
}
check "the shadow followed the drag up, from the floor onto the wall" shadow_went_up
check "undo gives back the first frame, pixel for pixel" \
	"$IMGTOOL" diff "$tmp/before.png" "$tmp/undone.png" --max 0 --mean 0

# saving again keeps the previous version as the backup
printf 'key ctrl+z\nkey ctrl+shift+z\npress 100 400\nmove 110 400\nrelease 110 400\nkey ctrl+s\n' >"$tmp/second.events"
cp "$tmp/edits.drape" "$tmp/first.drape"
run preview --edits edits.drape --script "$tmp/second.events"
check "a second save keeps the first file as edits.drape.bak" \
	sh -c "[ $rc -eq 0 ] && cmp -s '$tmp/first.drape' '$tmp/edits.drape.bak' && ! cmp -s '$tmp/first.drape' '$tmp/edits.drape'"
printf 'press 1 2\nwiggle 3 4\n' >"$tmp/bad.events"
run preview --edits edits.drape --script "$tmp/bad.events"
check "a script with an unknown event fails naming its line" \
	sh -c "[ $rc -ne 0 ] && grep -q 'bad.events:2: cannot read this event' '$tmp/err'"
run "$preview" "$tmp/shadow-wall.vdb"
check "no mesh is a usage error" exit_is 1
done_testing
