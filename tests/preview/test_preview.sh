# SPDX-License-Identifier: GPL-3.0-or-later
# drape-preview under Xvfb with Mesa's llvmpipe, scripted: the shadow-wall
# edit moves the box's shadow from the floor up onto the wall in the
# screenshot, as it does in povray-drape.
set -eu
. "${srcdir:-.}/tests/tap.sh"
preview=${DRAPE_PREVIEW:-}
if [ ! -x "$preview" ] || ! command -v xvfb-run >/dev/null 2>&1; then
	echo "1..0 # SKIP drape-preview is not built, or no xvfb-run"
	exit 0
fi
sh "$srcdir/examples/shadow-wall/generate" "$tmp"
"$DRAPE" bake -q --points 20000 "$tmp/room.obj" -o "$tmp/shadow-wall.vdb"
shot() { # PNG [OPTIONS]: a 640x480 screenshot of the room and the box
	png=$1
	shift
	xvfb-run -a -s "-screen 0 1280x720x24" "$preview" "$tmp/shadow-wall.vdb" \
		"$tmp/room.obj" "$tmp/box.obj" --size 640x480 --screenshot "$png" --exit "$@"
}
check "an unedited screenshot is written" shot "$tmp/before.png"
check "the shadow-wall edit renders" shot "$tmp/after.png" --edits "$srcdir/examples/shadow-wall/edits.drape"
shadow_went_up() {
	# where the edit darkened the image (the moved shadow) and where it
	# lit it (the floor the shadow left)
	set -- $("$IMGTOOL" gain "$tmp/before.png" "$tmp/after.png" 90)
	nn=$1 nr=$3
	set -- $("$IMGTOOL" gain "$tmp/after.png" "$tmp/before.png" 90)
	on=$1 or=$3
	echo "darkened: $nn pixels around row $nr; lit: $on pixels around row $or"
	awk -v nr="$nr" -v or="$or" -v nn="$nn" 'BEGIN { exit !(nn > 500 && nr < or - 20) }'
}
check "the shadow moved up, from the floor onto the wall" shadow_went_up
run "$preview" "$tmp/shadow-wall.vdb"
check "no mesh is a usage error" exit_is 1
done_testing
