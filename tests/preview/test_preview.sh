# SPDX-License-Identifier: GPL-3.0-or-later
# drape-preview under Xvfb with Mesa's llvmpipe, driven by --script: a
# drag of the shadow-wall box's shadow from the floor onto the wall, saved,
# and undone; the other tools (pin, region, sketch, grabbing and deleting
# handles), the texture component, the overlays, the camera, the HUD and
# the key map; saving, the backup, and a kill in the middle of saving.
set -eu
. "${srcdir:-.}/tests/tap.sh"
preview=${DRAPE_PREVIEW:-}
if [ ! -x "$preview" ] || ! command -v xvfb-run >/dev/null 2>&1; then
	echo "1..0 # SKIP drape-preview is not built, or no xvfb-run"
	exit 0
fi
sh "$srcdir/examples/lib/cove/generate" "$tmp"
"$DRAPE" bake -q --points 20000 "$tmp/room.obj" -o "$tmp/shadow-wall.vdb"
# the example's own camera and light, so that the preview shows what
# povray-drape renders, and points project to pixels as in imgtool
camera="2.6 4.6 -3.4 0 0.6 1.8 52"
preview() { # OPTIONS...: a 640x480 run without the HUD (whose timings
	# change from run to run), quitting after its script
	(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" "$preview" shadow-wall.vdb \
		room.obj box.obj --size 640x480 --camera "$(echo $camera | tr ' ' ,)" \
		--light -1.5,5,-4 --exit --no-hud "$@")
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
		awk '{ n++; ok = $3 > 2.99 && $2 > 1.0 } END { exit !(n == 1 && ok) }'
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
	sh -c "[ $rc -eq 0 ] && [ -f '$tmp/edits.drape' ] && cmp -s '$tmp/first.drape' '$tmp/edits.drape.bak' && ! cmp -s '$tmp/first.drape' '$tmp/edits.drape'"
# the map per fragment on the GPU (llvmpipe runs it here, slowly) against
# the library's map queried at every pixel on the CPU: two separate
# implementations of the same blend and projection
run preview --edits edits.drape --map gpu --screenshot "$tmp/map-gpu.png" --stats
cp "$tmp/out" "$tmp/map-gpu.out"
run preview --edits edits.drape --map cpu --map-every-pixel --screenshot "$tmp/map-cpu.png"
maps_agree() {
	grep -q 'map on the GPU' "$tmp/map-gpu.out" || { cat "$tmp/map-gpu.out"; return 1; }
	echo "GPU map against the CPU map at every pixel:"
	"$IMGTOOL" diff "$tmp/map-cpu.png" "$tmp/map-gpu.png" --max 255 --mean 0.1 --over 48 --count 200
}
check "the GPU's map and the CPU's agree (mean difference under 0.1 of 255; 200 pixels off by more than 48 at most, 40 measured)" maps_agree
# at 1280x720 pixels are small beside sigma, and the CPU map shares a
# query between the pixels of a block
run preview --edits edits.drape --size 1280x720 --map cpu --screenshot "$tmp/map-shared.png" --stats
cp "$tmp/out" "$tmp/map-shared.out"
run preview --edits edits.drape --size 1280x720 --map cpu --map-every-pixel --screenshot "$tmp/map-each.png"
blocks_agree() {
	block=$(sed -n 's/.*; block \([0-9]*\);.*/\1/p' "$tmp/map-shared.out" | tail -1)
	echo "block $block pixels across"
	[ "${block:-1}" -gt 1 ] && "$IMGTOOL" diff "$tmp/map-each.png" "$tmp/map-shared.png" --max 255 --mean 0.1 --over 48 --count 100
}
check "the CPU map's queries shared over blocks agree with a query per pixel" blocks_agree

# ---- the other tools --------------------------------------------------------
# shadow-wall's floor is y = 0 for z < 2.4 or so, its wall z = 3
floor_a=$(pixel 1.6 0 0.8) floor_b=$(pixel 1.2 0 1.0) floor_c=$(pixel 0.6 0 0.6)
count_of() { # WORD FILE: lines of the saved file starting with WORD
	grep -c "^ *$1" "$2" || true
}
tools() { # EVENTS NAME: runs the events from an empty file into NAME.drape
	rm -f "$tmp/$2.drape" "$tmp/$2.drape.bak"
	printf '%s\nkey ctrl+s\n' "$1" >"$tmp/$2.events"
	run preview --edits "$2.drape" --script "$tmp/$2.events"
}
tools "key p
press $floor_a
release $floor_a" pin
check "the pin tool adds a pin where it clicks" \
	sh -c "[ $rc -eq 0 ] && [ \$(grep -c '^ *pin' '$tmp/pin.drape') -eq 1 ]"
set -- $floor_a
tools "key p
press $floor_a
release $floor_a
move $1 $2
key delete" deleted
check "Delete removes the handle under the cursor" \
	sh -c "[ $rc -eq 0 ] && ! grep -q '^ *pin' '$tmp/deleted.drape' && grep -q 'shadow' '$tmp/deleted.drape'"
set -- $(pixel 1.2 0 1.0) $(pixel 1.8 0 1.0)
tools "key r
press $1 $2
move $3 $4
release $3 $4" region
region_radius() {
	cat "$tmp/region.drape"
	# region { <centre>, radius }: the radius is the drag's length, 0.6
	sed -n 's/^ *region { <[^>]*>, \([0-9.]*\) }.*/\1/p' "$tmp/region.drape" |
		awk '{ n++; r = $1 } END { exit !(n == 1 && r > 0.55 && r < 0.65) }'
}
check "the region tool sets the centre and drags out the radius" region_radius
set -- $(pixel 1.8 0 1.2) $(pixel 1.8 0 1.5) $(pixel 1.8 0 1.8) \
	$(pixel 1.0 0 1.2) $(pixel 1.0 0 1.5) $(pixel 1.0 0 1.8)
tools "key s
press $1 $2
move $3 $4
move $5 $6
release $5 $6
press $7 $8
move $9 ${10}
move ${11} ${12}
release ${11} ${12}" sketch
sketch_saved() {
	cat "$tmp/sketch.drape"
	# the source curve at x = 1.8, the target at x = 1.0, three points each
	from=$(sed -n 's/.*sketch { from <\([^,]*\),.*/\1/p' "$tmp/sketch.drape")
	to=$(sed -n 's/.* to <\([^,]*\),.*/\1/p' "$tmp/sketch.drape")
	echo "from x $from, to x $to"
	[ "$rc" -eq 0 ] && awk -v f="$from" -v t="$to" \
		'BEGIN { exit !(f > 1.75 && f < 1.85 && t > 0.95 && t < 1.05) }'
}
check "sketch mode turns two strokes into the two curves" sketch_saved
set -- $floor_b $floor_c $(pixel 0.4 0 1.4)
tools "press $1 $2
move $3 $4
release $3 $4
press $3 $4
move $5 $6
release $5 $6" grab
grabbed() {
	cat "$tmp/grab.drape"
	# one drag, from where the first press was to where the second let go
	[ "$(count_of drag "$tmp/grab.drape")" -eq 1 ] &&
		sed -n 's/^ *drag <\([^>]*\)>, <\([^>]*\)>.*/\1 \2/p' "$tmp/grab.drape" | tr -d ',' |
		awk '{ n++; ok = ($1 - 1.2)^2 + ($3 - 1.0)^2 < 0.003 && ($4 - 0.4)^2 + ($6 - 1.4)^2 < 0.003 }
			END { exit !(n == 1 && ok) }'
}
check "a press on a drag's target takes hold of it, and drags it on" grabbed
set -- $floor_b $floor_c
tools "press $1 $2
move $3 $4
release $3 $4
press $3 $4
release $3 $4
key ctrl+z" clicked
check "a click on a handle that moves nothing is no undo step: one undo removes the drag" \
	sh -c "[ $rc -eq 0 ] && ! grep -q '^ *drag' '$tmp/clicked.drape'"
tools "key tab
press $floor_b
move $floor_c
release $floor_c" texture
texture_block() {
	cat "$tmp/texture.drape"
	[ "$rc" -eq 0 ] && grep -q '^ *texture' "$tmp/texture.drape" &&
		! grep -q '^ *shadow' "$tmp/texture.drape"
}
check "Tab switches to the texture component: the drag goes to a texture block" texture_block
check "the saved texture edit solves" \
	"$DRAPE" solve -q "$tmp/shadow-wall.vdb" "$tmp/texture.drape" -o "$tmp/texture.vdb"
run preview --edits texture.drape --texture --screenshot "$tmp/texture-edited.png"
cp "$tmp/texture-edited.png" "$tmp/texture-on.png"
run preview --edits none.drape --texture --screenshot "$tmp/texture-plain.png"
run preview --edits none.drape --screenshot "$tmp/texture-off.png"
texture_moved() {
	# the solid texture shows (most of the frame changes), and the
	# texture edit moves it (a good part of it changes again)
	"$IMGTOOL" differs "$tmp/texture-off.png" "$tmp/texture-plain.png" 50000 &&
		"$IMGTOOL" differs "$tmp/texture-plain.png" "$tmp/texture-edited.png" 10000
}
check "the solid texture is drawn (key T), and the texture edit moves it" texture_moved

# ---- overlays, camera, HUD, key map -------------------------------------------
printf 'key l\nscreenshot %s\n' "$tmp/lines.png" >"$tmp/lines.events"
run preview --edits edits.drape --script "$tmp/lines.events"
lines_drawn() {
	exit_is 0 && "$IMGTOOL" differs "$tmp/after.png" "$tmp/lines.png"
}
check "L draws the deformation lines" lines_drawn
cat >"$tmp/camera.events" <<E
press 320 240 alt
move 380 250
release 380 250
screenshot $tmp/orbit-alt.png
key a
screenshot $tmp/framed.png
wheel 3
screenshot $tmp/zoomed.png
E
cat >"$tmp/middle.events" <<E
press 320 240 middle
move 380 250
release 380 250
screenshot $tmp/orbit-middle.png
E
run preview --edits none.drape --script "$tmp/camera.events" --screenshot "$tmp/camera-start.png"
run preview --edits none.drape --script "$tmp/middle.events"
camera_moves() {
	"$IMGTOOL" diff "$tmp/orbit-alt.png" "$tmp/orbit-middle.png" --max 0 --mean 0 || return 1
	for f in orbit-alt framed zoomed; do
		"$IMGTOOL" differs "$tmp/camera-start.png" "$tmp/$f.png" ||
			{ echo "$f.png is the first frame, or missing"; return 1; }
	done
	"$IMGTOOL" differs "$tmp/framed.png" "$tmp/zoomed.png" || return 1
	echo "alt+left and middle orbit alike; the orbit, frame-all and the wheel each change the view"
}
check "Alt+left and middle drags orbit; A frames all; the wheel zooms" camera_moves
hud_rc=0
(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" "$preview" shadow-wall.vdb room.obj \
	box.obj --size 640x480 --camera "$(echo $camera | tr ' ' ,)" --light -1.5,5,-4 --exit \
	--edits none.drape --screenshot "$tmp/hud.png") >/dev/null 2>&1 || hud_rc=$?
run preview --edits none.drape --screenshot "$tmp/nohud.png"
hud_drawn() {
	# the HUD's box at the top left darkens the light wall, and it is all
	# that differs
	[ "$hud_rc" = 0 ] || { echo "the run with the HUD exited $hud_rc"; return 1; }
	set -- $("$IMGTOOL" probe "$tmp/hud.png" 200 30 10) $("$IMGTOOL" probe "$tmp/nohud.png" 200 30 10)
	echo "brightness at the HUD's box $1, without the HUD $2"
	awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b - 60) }' &&
		"$IMGTOOL" outside "$tmp/nohud.png" "$tmp/hud.png" 0 0 520 110
}
check "the HUD is drawn at the top left, and nothing else changes" hud_drawn
printf 'key ?\nscreenshot %s\nkey ?\nscreenshot %s\n' "$tmp/help.png" "$tmp/help-off.png" >"$tmp/help.events"
run preview --edits none.drape --script "$tmp/help.events"
key_map_shown() {
	set -- $("$IMGTOOL" probe "$tmp/help.png" 320 240 20) $("$IMGTOOL" probe "$tmp/nohud.png" 320 240 20)
	echo "brightness at the middle with the key map $1, without $2"
	awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b - 60) }' &&
		"$IMGTOOL" diff "$tmp/nohud.png" "$tmp/help-off.png" --max 0 --mean 0
}
check "? shows the key map, and ? again hides it" key_map_shown

# ---- saving -------------------------------------------------------------------
# a kill -9 at any moment leaves edits.drape (and its backup) whole: saves
# go through a temporary file and a rename
{
	echo "key p"
	for k in 1 2 3 4 5 6 7 8; do
		set -- $(pixel "1.$k" 0 0.$k)
		echo "press $1 $2"
		echo "release $1 $2"
		for s in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20; do echo "key ctrl+s"; done
	done
} >"$tmp/saves.events"
killed_saves() {
	found=0
	for delay in 1.5 2 2.5 3 3.5 4 5 6 8 10; do
		rm -f "$tmp/killed.drape" "$tmp/killed.drape.bak"
		(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" timeout -s KILL "$delay" \
			"$preview" shadow-wall.vdb room.obj box.obj --size 640x480 --exit --no-hud \
			--camera "$(echo $camera | tr ' ' ,)" --edits killed.drape \
			--script saves.events) >/dev/null 2>&1 || true
		for f in killed.drape killed.drape.bak; do
			[ -e "$tmp/$f" ] || continue
			pins=$(grep -c '^ *pin' "$tmp/$f" || true)
			"$DRAPE" solve -q "$tmp/shadow-wall.vdb" "$tmp/$f" -o "$tmp/killed.vdb" ||
				{ echo "killed after ${delay}s: $f does not parse"; cat "$tmp/$f"; return 1; }
			echo "killed after ${delay}s: $f whole, $pins pins"
			found=$((found + 1))
		done
	done
	# the kills must have come while it was saving, not all before
	[ "$found" -ge 4 ] || { echo "only $found files to look at"; return 1; }
}
check "killed in the middle of saving: the file and its backup stay whole" killed_saves

# closing with unsaved edits asks; closing again quits, keeping them
set -- $floor_b $floor_c
printf 'press %s %s\nmove %s %s\nrelease %s %s\nclose\nscreenshot %s\nclose\nscreenshot %s\n' \
	"$1" "$2" "$3" "$4" "$3" "$4" "$tmp/asked.png" "$tmp/never.png" >"$tmp/close.events"
rm -f "$tmp/closed.drape"
(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" "$preview" shadow-wall.vdb room.obj \
	box.obj --size 640x480 --camera "$(echo $camera | tr ' ' ,)" --light -1.5,5,-4 \
	--edits closed.drape --script close.events) >"$tmp/close.out" 2>&1 && rc=0 || rc=$?
closing_asks() {
	cat "$tmp/close.out"
	[ "$rc" -eq 0 ] && [ -e "$tmp/asked.png" ] && [ ! -e "$tmp/never.png" ] &&
		[ ! -e "$tmp/closed.drape" ] && grep -q '^ *drag' "$tmp/closed.drape.unsaved" &&
		grep -q 'kept in closed.drape.unsaved' "$tmp/close.out" &&
		"$DRAPE" solve -q "$tmp/shadow-wall.vdb" "$tmp/closed.drape.unsaved" -o "$tmp/closed.vdb"
}
check "closing with unsaved edits asks; closing again quits and keeps them in FILE.unsaved" closing_asks
printf 'press 1 2\nwiggle 3 4\n' >"$tmp/bad.events"
run preview --edits edits.drape --script "$tmp/bad.events"
check "a script with an unknown event fails naming its line" \
	sh -c "[ $rc -ne 0 ] && grep -q 'bad.events:2: cannot read this event' '$tmp/err'"
# without meshes (a scene bake has none) the bake's own surfaces are drawn:
# as the room's mesh is, but for its edges
bare() { # MESH... : a screenshot of the room with no edits into $tmp/bare-N.png
	n=$1
	shift
	(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" "$preview" shadow-wall.vdb "$@" \
		--size 640x480 --camera "$(echo $camera | tr ' ' ,)" --light -1.5,5,-4 --exit --no-hud \
		--edits none.drape --screenshot "$tmp/bare-$n.png") >/dev/null 2>&1
}
drawn_from_the_bake() {
	bare mesh room.obj && bare none &&
		"$IMGTOOL" diff "$tmp/bare-mesh.png" "$tmp/bare-none.png" --max 255 --mean 3 --over 48 --count 3000 &&
		"$IMGTOOL" differs "$tmp/bare-none.png" "$tmp/before.png"
}
check "without meshes it draws the bake's own surfaces, as their mesh looks" drawn_from_the_bake
# a POV-Ray scene: baked by drape bake (povray-drape), then shown
if [ -x "${POVRAY_DRAPE:-}" ]; then
	cp "$srcdir/examples/primitives/scene.pov" "$srcdir/examples/primitives/edits.drape" "$tmp/"
	mkdir -p "$tmp/pov"
	mv "$tmp/scene.pov" "$tmp/edits.drape" "$tmp/pov/"
	pov_scene() {
		(cd "$tmp/pov" && DRAPE_POVRAY=$POVRAY_DRAPE xvfb-run -a -s "-screen 0 1280x720x24" \
			"$preview" scene.pov --edits edits.drape --size 640x480 --camera 0,3,-6,0.2,0.5,0.4,45 \
			--light -6,6,-2 --exit --no-hud --screenshot "$tmp/pov.png") >"$tmp/pov.log" 2>&1 &&
			[ -f "$tmp/pov/drape-cache/scene-preview.vdb" ] &&
			"$IMGTOOL" differs "$tmp/pov.png" "$tmp/bare-none.png"
	}
	check "a POV-Ray scene is baked into drape-cache/ and shown with its edit" pov_scene
else
	skip "a POV-Ray scene is baked into drape-cache/ and shown with its edit" "no povray-drape"
fi
# a per-object shadow edit: a stool (the box again, 1.3 to the right)
# beside the box; `shadow object Box` drags the box's shadow up the wall
# and the stool's stays, within one level (where the box's moved shadow is
# too faint to show alone it still scales the stool's by a rounding; the
# room's bounds hold both, so the light's depth map is the same with or
# without the stool)
awk '/^v / { printf "v %.12f %s %s\n", $2 + 1.3, $3, $4; next } { print }' "$tmp/box.obj" >"$tmp/stool.obj"
objects_preview() { # SHOT EDITS MESHES...: one frame
	shot=$1 edits=$2
	shift 2
	(cd "$tmp" && xvfb-run -a -s "-screen 0 1280x720x24" "$preview" shadow-wall.vdb "$@" \
		--size 640x480 --camera "$(echo $camera | tr ' ' ,)" --light -1.5,5,-4 --exit --no-hud \
		--edits "$edits" --screenshot "$tmp/$shot.png") >"$tmp/$shot.log" 2>&1 ||
		{ cat "$tmp/$shot.log"; return 1; }
}
set -- $(pixel 0.75 0 1.5) $(pixel 0.6 1.3 3)
for e in object whole; do
	what=$([ $e = object ] && echo "shadow object Box" || echo shadow)
	printf 'drape {\n  bake "shadow-wall.vdb"\n  %s\n  drag <0.75, 0, 1.5>, <0.6, 1.3, 3>\n}\n' "$what" >"$tmp/$e.drape"
done
per_object_shadow() {
	objects_preview o-before none.drape room.obj box.obj stool.obj &&
		objects_preview o-after object.drape room.obj box.obj stool.obj &&
		objects_preview o-whole whole.drape room.obj box.obj stool.obj &&
		objects_preview o-nostool none.drape room.obj box.obj &&
		objects_preview o-bare none.drape room.obj &&
		objects_preview o-box-after object.drape room.obj box.obj || return 1
	# the stool and its shadow, leaving out the box's shadow before and after
	"$IMGTOOL" kept "$tmp/o-before.png" "$tmp/o-after.png" 500 \
		"$tmp/o-before.png" "$tmp/o-nostool.png" \
		"$tmp/o-nostool.png" "$tmp/o-bare.png" "$tmp/o-box-after.png" "$tmp/o-bare.png" --max 1 || return 1
	# which the whole-shadow edit does move
	! "$IMGTOOL" kept "$tmp/o-before.png" "$tmp/o-whole.png" 500 \
		"$tmp/o-before.png" "$tmp/o-nostool.png" \
		"$tmp/o-nostool.png" "$tmp/o-bare.png" "$tmp/o-box-after.png" "$tmp/o-bare.png" --max 1 || return 1
	# and the box's shadow went up the wall as with the stool absent
	set -- $("$IMGTOOL" gain "$tmp/o-before.png" "$tmp/o-after.png" 90)
	echo "the edit darkened $1 pixels around row $3"
	[ "$1" -gt 1000 ] && "$IMGTOOL" differs "$tmp/o-nostool.png" "$tmp/o-box-after.png" 1000
}
check "shadow object Box moves the box's shadow and leaves the stool's (within one level)" per_object_shadow
# an edit of it in the preview saves the object list with it
cp "$tmp/object.drape" "$tmp/object-saved.drape"
set -- $(pixel -1.5 0 -0.5)
printf 'key p\npress %s %s\nrelease %s %s\nkey ctrl+s\n' "$1" "$2" "$1" "$2" >"$tmp/object.events"
object_list_saved() {
	objects_preview o-saved object-saved.drape room.obj box.obj stool.obj --script "$tmp/object.events" || return 1
	cat "$tmp/object-saved.drape"
	grep -q '^ *shadow object Box$' "$tmp/object-saved.drape" && grep -q '^ *pin' "$tmp/object-saved.drape"
}
check "a pin added to a per-object shadow block is saved with its object list" object_list_saved
printf 'drape {\n  bake "shadow-wall.vdb"\n  shadow\n  drag <0.8, 0, 1.35>, <0.8, 50, 1.35>\n}\n' >"$tmp/far.drape"
run preview --edits far.drape
check "a file whose edit does not solve is refused at its line, as drape solve does" \
	sh -c "[ $rc -eq 1 ] && grep -q '^far.drape:4:3: the drag.s target .* farther than 3 voxels' '$tmp/err'"
run "$preview" --help
help_answers() {
	[ "$rc" -eq 0 ] && has_text "$tmp/out" "--edits FILE" && has_text "$tmp/out" "Ctrl+Shift+Z redo" &&
		has_text "$tmp/out" "Script events: press X Y" && has_text "$tmp/out" "FILE.unsaved"
}
check "--help names the options, the keys and the script events" help_answers
done_testing
