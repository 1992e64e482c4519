# SPDX-License-Identifier: GPL-3.0-or-later
# libdrape's seal and layering, checked on the built objects: the shared
# library exports exactly what drape.h declares; no two of its source
# files call each other, directly or round a loop (the graph of symbols
# each object file defines and uses, as the linker sees it); programs in
# the tree include only the public header (and the header-only vec3.h).
set -eu
. "${srcdir:-.}/tests/tap.sh"
build=${DRAPE_BUILD:?}
top=$(cd "$srcdir" && pwd)

exports() { # the dynamic symbols libdrape.so defines
	nm -D --defined-only "$build/.libs/libdrape.so" | awk '$2 ~ /^[TDBRVWiu]$/ { print $3 }' | sort
}
declared() { # the DRAPE_API functions of drape.h
	tr '\n' ' ' <"$top/src/drape.h" | sed 's/DRAPE_API/\n&/g' |
		sed -n 's/^DRAPE_API[^(]*[ *]\(drape_[a-z0-9_]*\)[[:space:]]*(.*/\1/p' | sort
}
only_public() {
	exports >"$tmp/exports"
	declared >"$tmp/declared"
	echo "$(wc -l <"$tmp/exports") exported, $(wc -l <"$tmp/declared") declared"
	[ -s "$tmp/declared" ] || { echo "no declarations found"; return 1; }
	diff "$tmp/declared" "$tmp/exports"
}
check "libdrape.so exports exactly the DRAPE_API names of drape.h" only_public

# cycles OBJ...: the files left in a cycle of calls, by peeling off every
# file that uses nothing of a file still in the graph, or that no file
# still in the graph uses
cycles() {
	for o in "$@"; do
		n=$(basename "$o" .o | sed 's/^lib[a-z]*_la-//')
		nm "$o" | awk -v n="$n" '$1 == "U" { print "U", n, $2 } NF == 3 && $2 ~ /^[TDBR]$/ { print "D", n, $3 }'
	done | awk '
	$1 == "D" { def[$3] = $2; next }
	{ use[NR] = $2 " " $3 }
	END {
		for (i in use) {
			split(use[i], a, " ")
			if ((a[2] in def) && def[a[2]] != a[1]) {
				e = a[1] " " def[a[2]]
				if (!(e in edge)) { edge[e] = a[2]; out[a[1]]++; inc[def[a[2]]]++ }
			}
		}
		for (e in edge) { split(e, a, " "); node[a[1]] = 1; node[a[2]] = 1 }
		edges = 0
		for (e in edge) edges++
		printf "# %d dependencies between files\n", edges
		do {
			removed = 0
			for (v in node) if (!out[v] || !inc[v]) {
				delete node[v]; removed = 1
				for (e in edge) {
					split(e, a, " ")
					if (a[1] == v || a[2] == v) { out[a[1]]--; inc[a[2]]--; delete edge[e] }
				}
			}
		} while (removed)
		for (e in edge) print "in a cycle: " e " (" edge[e] ")"
	}'
}
no_cycles() {
	set -- "$build"/src/.libs/libdrapecore_la-*.o "$build"/vdb/.libs/*.o
	[ -f "$1" ] || { echo "no objects under $build"; return 1; }
	cycles "$@" >"$tmp/cycles"
	cat "$tmp/cycles"
	echo "$# object files"
	grep -q "dependencies between files" "$tmp/cycles" && ! grep -q "in a cycle" "$tmp/cycles"
}
check "no cycle of calls between libdrape's source files" no_cycles

# a cycle made on purpose is found: the check can fail
finds_a_cycle() {
	printf 'int cyc_b(int);\nint cyc_a(int x) { return x ? cyc_b(x - 1) : 0; }\n' >"$tmp/libx_la-a.c"
	printf 'int cyc_a(int);\nint cyc_b(int x) { return x ? cyc_a(x - 1) : 1; }\n' >"$tmp/libx_la-b.c"
	printf 'int cyc_a(int);\nint cyc_c(int x) { return cyc_a(x); }\n' >"$tmp/libx_la-c.c"
	for f in a b c; do ${CC:-cc} -c -o "$tmp/libx_la-$f.o" "$tmp/libx_la-$f.c" || return 1; done
	cycles "$tmp/libx_la-a.o" "$tmp/libx_la-b.o" "$tmp/libx_la-c.o" >"$tmp/found"
	cat "$tmp/found"
	grep -q "in a cycle: a b" "$tmp/found" && grep -q "in a cycle: b a" "$tmp/found" &&
		! grep -q "in a cycle: c" "$tmp/found"
}
check "the cycle check finds a cycle made on purpose" finds_a_cycle

# the programs in the tree that use libdrape as any user would
public_includes() {
	bad=0
	for f in "$top"/src/cli/*.[ch] "$top"/src/preview/*.[ch] "$top"/plugin/*.[ch] \
		"$top"/bench/*.c; do
		sed -n 's/^#include "\(.*\)"/\1/p' "$f" | while read -r h; do
			case $h in
			drape.h | vec3.h) ;;
			*/*) echo "$f includes $h"; exit 1 ;;
			*) [ -f "$(dirname "$f")/$h" ] || { echo "$f includes $h"; exit 1; } ;;
			esac
		done || bad=1
	done
	return $bad
}
check "the CLI, the preview, the plug-in and the benchmarks include only drape.h (and vec3.h)" public_includes

done_testing
