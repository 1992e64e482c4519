# SPDX-License-Identifier: GPL-3.0-or-later
# The drape command's help, version, exit codes and messages.
set -eu
. "${srcdir:-.}/tests/tap.sh"

run "$DRAPE" --help
check "--help exits 0 and lists the commands" \
	sh -c "[ $rc -eq 0 ] && grep -q '^  bake ' '$tmp/out' && grep -q '^  info ' '$tmp/out' && grep -q 'exit status' '$tmp/out'"

run "$DRAPE" --version
check "--version prints the version" \
	sh -c "[ $rc -eq 0 ] && grep -Eq '^drape [0-9]+\.[0-9]+\.[0-9]+$' '$tmp/out'"

run "$DRAPE"
check "no command: usage on stderr, exit 1" \
	sh -c "[ $rc -eq 1 ] && grep -q '^usage: drape' '$tmp/err'"

run "$DRAPE" frobnicate
check "unknown command exits 1 and says so" \
	sh -c "[ $rc -eq 1 ] && grep -q \"'frobnicate' is not a drape command\" '$tmp/err' && grep -q 'drape --help' '$tmp/err'"

run "$DRAPE" bkae
check "a typo gets a suggestion" \
	sh -c "[ $rc -eq 1 ] && grep -q \"Did you mean 'bake'\" '$tmp/err'"

run "$DRAPE" --frob
check "unknown global option exits 1" \
	sh -c "[ $rc -eq 1 ] && grep -q \"unknown option '--frob'\" '$tmp/err'"

for cmd in bake info solve remap viz mesh2pov; do
	run "$DRAPE" $cmd --help
	check "$cmd --help exits 0 with its usage" \
		sh -c "[ $rc -eq 0 ] && grep -q '^usage: drape $cmd' '$tmp/out'"
	cp "$tmp/out" "$tmp/dashdash-help"
	run "$DRAPE" help $cmd
	check "help $cmd equals $cmd --help" \
		sh -c "[ $rc -eq 0 ] && grep -q '^usage: drape $cmd' '$tmp/out' && cmp '$tmp/out' '$tmp/dashdash-help'"
	run "$DRAPE" $cmd --no-such-option
	check "$cmd rejects an unknown option with exit 1" \
		sh -c "[ $rc -eq 1 ] && grep -q \"drape $cmd: unknown option '--no-such-option'\" '$tmp/err' && grep -q \"Try 'drape $cmd --help'\" '$tmp/err'"
done

run "$DRAPE" bake --resolution lots -o x.vdb m.obj
check "bad option value exits 1 naming the option" \
	sh -c "[ $rc -eq 1 ] && grep -q -- '--resolution wants an integer' '$tmp/err'"

run "$DRAPE" bake m.obj
check "bake without -o exits 1" \
	sh -c "[ $rc -eq 1 ] && grep -q 'no output file' '$tmp/err'"

run "$DRAPE" bake -o "$tmp/x.vdb" --resolution
check "option without its value exits 1" \
	sh -c "[ $rc -eq 1 ] && grep -q 'needs a value' '$tmp/err'"

run "$DRAPE" info
check "info without a file exits 1" \
	sh -c "[ $rc -eq 1 ] && grep -q 'exactly one .vdb' '$tmp/err'"

# output that cannot be written is a failure, not a success
if [ -w /dev/full ]; then
	run sh -c "'$DRAPE' --help >/dev/full"
	check "drape --help into a full device fails with exit 3 and says so" \
		sh -c "[ $rc -eq 3 ] && grep -q 'writing standard output failed' '$tmp/err'"
	"$MKMESH" plane 4 "$tmp/full.obj"
	"$DRAPE" bake -q -r 16 --points 100 "$tmp/full.obj" -o "$tmp/full.vdb"
	run sh -c "'$DRAPE' info '$tmp/full.vdb' >/dev/full"
	check "drape info into a full device fails with exit 3" \
		sh -c "[ $rc -eq 3 ] && grep -q 'writing standard output failed' '$tmp/err'"
else
	skip "output into a full device fails" "no writable /dev/full here"
fi
done_testing
