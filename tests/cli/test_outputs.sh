# SPDX-License-Identifier: GPL-3.0-or-later
# No output destroys what it must not: an input given as the output (by
# any name) is refused before any work; only regular files are replaced
# (a link to one is followed, the link kept); a replaced file keeps its
# mode; a temporary file of a writer that died is removed by the next
# writer; a signal during a run leaves no temporary file and no half
# output.
set -eu
. "${srcdir:-.}/tests/tap.sh"

"$MKMESH" plane 4 "$tmp/plane.obj"
cp "$tmp/plane.obj" "$tmp/keep.obj"
"$DRAPE" bake -q -r 32 --points 800 "$tmp/plane.obj" -o "$tmp/plane.vdb"
echo 'drape { texture drag <0.5, 0.5, 0>, <0.55, 0.5, 0> }' >"$tmp/e.drape"
"$DRAPE" solve -q "$tmp/plane.vdb" "$tmp/e.drape" -o "$tmp/sol.vdb"

# refused_unchanged FILE CMD...: CMD exits 1 naming FILE, and FILE is as it was
refused_unchanged() {
	f=$1
	shift
	cp "$f" "$tmp/before.copy"
	run "$@"
	[ "$rc" -eq 1 ] || { echo "exit status $rc"; cat "$tmp/err"; return 1; }
	has_text "$tmp/err" "is the input" && cmp "$f" "$tmp/before.copy"
}
check "bake refuses a mesh as its output" \
	refused_unchanged "$tmp/plane.obj" "$DRAPE" bake -q -r 32 "$tmp/plane.obj" -o "$tmp/plane.obj"
ln "$tmp/plane.obj" "$tmp/hardlink.obj"
check "bake refuses its mesh under another name (a hard link) as its output" \
	refused_unchanged "$tmp/plane.obj" "$DRAPE" bake -q -r 32 "$tmp/plane.obj" -o "$tmp/hardlink.obj"
check "solve refuses its bake as its output" \
	refused_unchanged "$tmp/plane.vdb" "$DRAPE" solve -q "$tmp/plane.vdb" "$tmp/e.drape" -o "$tmp/plane.vdb"
check "solve refuses its edits as its output" \
	refused_unchanged "$tmp/e.drape" "$DRAPE" solve -q "$tmp/plane.vdb" "$tmp/e.drape" -o "$tmp/e.drape"
check "viz refuses its solution as its output" \
	refused_unchanged "$tmp/sol.vdb" "$DRAPE" viz -q "$tmp/plane.vdb" "$tmp/sol.vdb" -o "$tmp/sol.vdb"

# not_regular PATH KIND: writing there fails with exit 2 naming KIND
not_regular() {
	run "$DRAPE" viz -q "$tmp/plane.vdb" -o "$1"
	[ "$rc" -eq 2 ] || { echo "exit status $rc"; return 1; }
	has_text "$tmp/err" "$2, not a regular file"
}
mkfifo "$tmp/fifo.png"
fifo_kept() { not_regular "$tmp/fifo.png" "a FIFO" && [ -p "$tmp/fifo.png" ]; }
check "a FIFO as the output is refused and stays a FIFO" fifo_kept
null_kept() { not_regular /dev/null "a character device" && [ -c /dev/null ]; }
check "/dev/null as the output is refused and stays a device" null_kept
mkdir "$tmp/folder.png"
check "a folder as the output is refused" not_regular "$tmp/folder.png" "a folder"

link_followed() {
	cp "$tmp/plane.vdb" "$tmp/real.vdb"
	ln -s real.vdb "$tmp/link.vdb"
	"$DRAPE" bake -q -r 40 --points 800 "$tmp/plane.obj" -o "$tmp/link.vdb" &&
		[ -L "$tmp/link.vdb" ] && [ -f "$tmp/real.vdb" ] && ! cmp -s "$tmp/real.vdb" "$tmp/plane.vdb" &&
		"$DRAPE" info "$tmp/real.vdb" | grep -q '^grid        40 voxels'
}
check "a link as the output is followed: the link stays, its file gets the bake" link_followed
dangling() {
	ln -s nowhere.vdb "$tmp/dangling.vdb"
	run "$DRAPE" bake -q -r 32 "$tmp/plane.obj" -o "$tmp/dangling.vdb"
	[ "$rc" -eq 2 ] && has_text "$tmp/err" "a link that leads nowhere" && [ ! -e "$tmp/nowhere.vdb" ]
}
check "a dangling link as the output is refused" dangling

mode_kept() {
	cp "$tmp/plane.vdb" "$tmp/private.vdb"
	chmod 600 "$tmp/private.vdb"
	"$DRAPE" bake -q -r 40 --points 800 "$tmp/plane.obj" -o "$tmp/private.vdb" &&
		[ "$(stat -c %a "$tmp/private.vdb")" = 600 ] &&
		(umask 077 && "$DRAPE" bake -q -r 32 --points 800 "$tmp/plane.obj" -o "$tmp/new.vdb") &&
		[ "$(stat -c %a "$tmp/new.vdb")" = 600 ]
}
check "a replaced file keeps its mode (0600); a new one gets the umask's" mode_kept

stale_removed() {
	# a writer that died: its pid no longer runs
	sh -c 'exit 0' &
	dead=$!
	wait "$dead"
	: >"$tmp/plane.vdb.tmp.$dead.123"
	: >"$tmp/plane.vdb.tmp.$$.456" # this shell is alive: kept
	"$DRAPE" bake -q -r 32 --points 800 "$tmp/plane.obj" -o "$tmp/plane.vdb" &&
		[ ! -e "$tmp/plane.vdb.tmp.$dead.123" ] && [ -e "$tmp/plane.vdb.tmp.$$.456" ]
}
check "the next writer removes a dead writer's temporary file, not a live one's" stale_removed
rm -f "$tmp"/plane.vdb.tmp.*

# a run stopped by a signal at any moment leaves no temporary file, and
# the output is absent or whole
signals_leave_nothing_half() {
	for s in TERM INT HUP; do
		for delay in 0.05 0.2 0.4 0.8; do
			rm -f "$tmp/sig.vdb"
			"$DRAPE" bake -q -r 96 --points 8000 "$tmp/plane.obj" -o "$tmp/sig.vdb" &
			pid=$!
			sleep "$delay"
			kill -s "$s" "$pid" 2>/dev/null || true
			wait "$pid" || true
			if ls "$tmp"/sig.vdb.tmp.* >/dev/null 2>&1; then
				echo "SIG$s after ${delay}s left a temporary file"
				return 1
			fi
			if [ -e "$tmp/sig.vdb" ] && ! "$DRAPE" info "$tmp/sig.vdb" >/dev/null; then
				echo "SIG$s after ${delay}s left a damaged output"
				return 1
			fi
		done
	done
	echo "12 interrupted bakes: no temporary file, every output absent or whole"
}
check "SIGTERM, SIGINT or SIGHUP at any moment leave no temporary file and no half output" signals_leave_nothing_half

# The case above lands in the write window by chance.  This one is sure to:
# a shim ($SLOW_RENAME) holds the bake's final rename for a second, with
# its temporary file complete, and says when it is there; the signal then
# arrives while the bake's worker threads are alive to take it.  SIGINT is
# given its default back (env), since a shell's background job ignores it.
signal_during_write() {
	s=$1
	rm -f "$tmp"/mid.vdb "$tmp"/mid.vdb.tmp.* "$tmp/mark"
	env --default-signal="$s" SLOW_RENAME_MARK="$tmp/mark" SLOW_RENAME_SECONDS=1 \
		LD_PRELOAD="$SLOW_RENAME" ASAN_OPTIONS="${ASAN_OPTIONS:-}:verify_asan_link_order=0" \
		"$DRAPE" bake -q -r 32 --points 800 "$tmp/plane.obj" -o "$tmp/mid.vdb" &
	pid=$!
	while [ ! -e "$tmp/mark" ] && kill -0 "$pid" 2>/dev/null; do
		sleep 0.01
	done
	[ -e "$tmp/mark" ] || { echo "the bake ended without renaming its output"; return 1; }
	ls "$tmp"/mid.vdb.tmp.* >/dev/null 2>&1 || { echo "no temporary file at the rename"; return 1; }
	kill -s "$s" "$pid"
	st=0
	wait "$pid" || st=$?
	if ls "$tmp"/mid.vdb.tmp.* >/dev/null 2>&1; then
		echo "SIG$s during the write left a temporary file (exit $st)"
		return 1
	fi
	# the signal is not lost: it ends the run as itself once the write is over
	[ "$st" -eq $((128 + $(kill -l "$s"))) ] || { echo "SIG$s during the write: exit $st"; return 1; }
	"$DRAPE" info "$tmp/mid.vdb" >/dev/null || { echo "SIG$s during the write left a damaged output"; return 1; }
	echo "SIG$s during the write: whole output, no temporary file, exit $st"
}
for s in TERM INT HUP; do
	check "SIG$s during the write waits for it, then ends the run as SIG$s" signal_during_write "$s"
done

done_testing
