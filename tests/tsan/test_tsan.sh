# SPDX-License-Identifier: GPL-3.0-or-later
# tests/tsan/run in the suite: the render threads' queries, the solver, the
# map and the bake under ThreadSanitizer, with no race reported.
set -eu
. "${srcdir:-.}/tests/tap.sh"
build=${DRAPE_BUILD:?}
tsan_clean() {
	sh "$srcdir/tests/tsan/run" "$build" >"$tmp/tsan.out" 2>&1 || { tail -40 "$tmp/tsan.out"; return 1; }
	grep -c '^ok' "$tmp/tsan.out" | sed 's/^/# cases passed under TSan: /'
	! grep -q '^not ok [0-9]* - [^#]*$' "$tmp/tsan.out" &&
		grep -q 'no race reported' "$tmp/tsan.out"
}
if ls /usr/lib/llvm-*/lib/libarcher.so >/dev/null 2>&1 && command -v clang >/dev/null; then
	check "the plug-in's render threads, the solver, the map and the bake race-free under ThreadSanitizer" tsan_clean
else
	skip "ThreadSanitizer run" "clang or libomp-14-dev missing (scripts/setup installs them)"
fi
done_testing
