# SPDX-License-Identifier: GPL-3.0-or-later
# The fuzzers' corpora replayed through their targets (tests/fuzz/replay.c):
# every input a fuzzer kept, crashes it found and their fixes among them,
# runs again on every `make check`, and under the sanitizers.
set -eu
. "${srcdir:-.}/tests/tap.sh"
build=${DRAPE_BUILD:?}
for name in edits mesh bake; do
	corpus=$srcdir/tests/fuzz/corpus/$name
	replayed() {
		"$build/tests/fuzz/replay_$1" "$2" >"$tmp/replay.out" || return 1
		cat "$tmp/replay.out"
		n=$(sed -n 's/^replayed \([0-9]*\) inputs$/\1/p' "$tmp/replay.out")
		[ "${n:-0}" -eq "$(ls "$2" | wc -l)" ]
	}
	check "the $name fuzzer's corpus replays without a crash or a broken property" replayed "$name" "$corpus"
done
done_testing
