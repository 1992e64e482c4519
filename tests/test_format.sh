# SPDX-License-Identifier: GPL-3.0-or-later
# The C and C++ sources follow .clang-format (the companion's own
# src/preview/.clang-format allows 100 columns): clang-format changes
# nothing.  POV-Ray's side (plugin/povray/) keeps POV-Ray's style.
set -eu
. "${srcdir:-.}/tests/tap.sh"
top=$(cd "$srcdir" && pwd)

sources() {
	find "$top/src" "$top/vdb" "$top/bench" "$top/tests" "$top/plugin" \
		-path "$top/plugin/povray" -prune -o -path "$top/tests/fuzz/corpus" -prune -o \
		\( -name '*.c' -o -name '*.h' -o -name '*.cpp' \) -type f -print | LC_ALL=C sort
}
formatted() {
	n=$(sources | wc -l)
	echo "$n files"
	[ "$n" -gt 50 ] || { echo "too few sources found under $top"; return 1; }
	sources | xargs clang-format --dry-run --Werror 2>"$tmp/format.log" || {
		head -n 40 "$tmp/format.log"
		echo "reformat with: clang-format -i FILE (the style is .clang-format)"
		return 1
	}
}
if command -v clang-format >/dev/null 2>&1; then
	check "every C and C++ source is as clang-format writes it" formatted
else
	skip "every C and C++ source is as clang-format writes it" "clang-format is not installed (scripts/setup installs it)"
fi

# the check can fail: a line out of place is found
catches_a_misformat() {
	printf 'int  f(void) { return 1; }\n' >"$tmp/bad.c"
	cp "$top/.clang-format" "$tmp/.clang-format"
	! clang-format --dry-run --Werror "$tmp/bad.c" 2>/dev/null
}
if command -v clang-format >/dev/null 2>&1; then
	check "the format check finds a misformatted line" catches_a_misformat
fi

done_testing
