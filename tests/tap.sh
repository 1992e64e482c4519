# SPDX-License-Identifier: GPL-3.0-or-later
# Sourced by the shell tests: TAP output, one line per case.
#   check NAME COMMAND...      passes when COMMAND exits 0
#   expect_exit CODE CMD...    runs CMD, keeps stdout/stderr in $out/$err,
#                              passes when it exits CODE
#   contains TEXT FILE-OR-VAR   helpers for assertions inside check
tap_n=0
tap_failed=0
DRAPE=${DRAPE:-drape}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/drape-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

ok() {
	tap_n=$((tap_n + 1))
	echo "ok $tap_n - $1"
}

not_ok() {
	tap_n=$((tap_n + 1))
	tap_failed=$((tap_failed + 1))
	echo "not ok $tap_n - $1"
}

# check NAME CMD...: the case passes when CMD exits 0.
check() {
	name=$1
	shift
	if "$@" >"$tmp/check.log" 2>&1; then
		# what the case measured, for the log
		sed 's/^/# /' "$tmp/check.log"
		ok "$name"
	else
		sed 's/^/# /' "$tmp/check.log"
		not_ok "$name"
	fi
}

# run CMD...: runs it, leaving $rc, and its output in $tmp/out, $tmp/err.
run() {
	set +e
	"$@" >"$tmp/out" 2>"$tmp/err"
	rc=$?
	set -e
}

# has_text FILE TEXT: FILE contains TEXT (fixed string).
has_text() {
	if grep -qF -- "$2" "$1"; then
		return 0
	fi
	echo "expected '$2' in $1:"
	cat "$1"
	return 1
}

# exit_is CODE: the last `run` exited with CODE.
exit_is() {
	if [ "$rc" -eq "$1" ]; then
		return 0
	fi
	echo "exit status $rc, expected $1; stderr:"
	cat "$tmp/err"
	return 1
}

# check_todo NAME WHY CMD...: a case for a bar not met yet, reported with
# TAP's TODO (automake counts a failure as expected and a pass as XPASS,
# which the test command fails on, so that the marker is removed).
check_todo() {
	name=$1 why=$2
	shift 2
	tap_n=$((tap_n + 1))
	if "$@" >"$tmp/check.log" 2>&1; then
		sed 's/^/# /' "$tmp/check.log"
		echo "ok $tap_n - $name # TODO $why"
	else
		sed 's/^/# /' "$tmp/check.log"
		echo "not ok $tap_n - $name # TODO $why"
	fi
}

# skip NAME WHY: a case that cannot run here, counted as TAP SKIP.
skip() {
	tap_n=$((tap_n + 1))
	echo "ok $tap_n - $1 # SKIP $2"
}

done_testing() {
	echo "1..$tap_n"
	[ "$tap_failed" -eq 0 ]
}
