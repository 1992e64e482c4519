#!/bin/sh
# SPDX-License-Identifier: GPL-3.0-or-later
# drape farm on a real one-machine Slurm cluster (tests/farm/cluster.sh):
# the eight-frame examples/farm-shot rendered through `drape farm submit`
# is, frame by frame and byte for byte, the local render of povray-drape;
# a shot cancelled after some frames and resumed runs only the missing
# frames (counted in Slurm's own accounting) and ends the same; a cancel
# in the middle of a frame leaves no half-written file.
set -eu
. "${srcdir:-.}/tests/tap.sh"
. "$srcdir/tests/povray/lib.sh"
. "$srcdir/tests/farm/cluster.sh"
skip_without_povray
why=$(cluster_skip_reason)
if [ -n "$why" ]; then
	echo "1..0 # SKIP $why"
	exit 0
fi
trap 'cluster_stop; rm -rf "$tmp"' EXIT
cluster_start "$tmp/cluster" || { echo "1..0 # SKIP Slurm would not start here"; exit 0; }
export DRAPE_POVRAY="$POVRAY_DRAPE"
unset SOURCE_DATE_EPOCH DRAPE_CACHE DRAPE_BAKE_OPTIONS

shot_in() { # DIR: a copy of the example shot, at 160x120
	mkdir -p "$1"
	cp "$srcdir/examples/farm-shot/scene.pov" "$srcdir/examples/farm-shot/shot.ini" "$1/"
	sed -i 's/^Width=.*/Width=160/; s/^Height=.*/Height=120/' "$1/shot.ini"
}

# wait_done JOB: until the job has nothing queued or running (10 minutes)
wait_done() {
	for _ in $(seq 1 3000); do
		[ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ] && return 0
		sleep 0.2
	done
	echo "job $1 did not end"
	return 1
}

job_of() { # the frames job's id in submit's output
	sed -n 's/.*frames job \([0-9]*\) after it.*/\1/p' "$1"
}

# completed tasks of array job J in the job completion log
completed_tasks() {
	grep "ArrayJobId=$1 " "$tmp/cluster/log/jobcomp.txt" 2>/dev/null |
		grep -c "JobState=COMPLETED" || true
}

local_render() { # DIR EPOCH: the whole shot, locally, into DIR/local/
	mkdir -p "$1/local"
	(cd "$1" && SOURCE_DATE_EPOCH=$2 "$POVRAY_DRAPE" shot.ini +WT1 -D \
		+Olocal/shot >local.log 2>&1) || { tail -n 5 "$1/local.log"; return 1; }
}

same_frames() { # DIR: every frame of the farm is the local one, bitwise
	n=0
	for f in 1 2 3 4 5 6 7 8; do
		cmp "$1/frames/shot$f.png" "$1/local/shot$f.png" || return 1
		n=$((n + 1))
	done
	echo "$n frames, byte for byte"
	# and the edit is there: the last frame differs from the first
	"$IMGTOOL" diff "$1/frames/shot1.png" "$1/frames/shot8.png" | tee "$tmp/d18"
	! grep -q "differing 0 " "$tmp/d18"
}

# ---- submit: the whole shot, 2 frames a task --------------------------------
a=$tmp/a
shot_in "$a"
submit_a() {
	(cd "$a" && "$DRAPE" farm submit shot.ini --chunk 2) >"$tmp/submit_a" 2>&1 ||
		{ cat "$tmp/submit_a"; return 1; }
	cat "$tmp/submit_a"
	grep -q "8 frames in 4 tasks of 2" "$tmp/submit_a"
}
check "submit: a bake job and an array of 4 tasks after it" submit_a
job_a=$(job_of "$tmp/submit_a")
epoch_a=$(sed -n 's/.*SOURCE_DATE_EPOCH=\([0-9]*\).*/\1/p' "$tmp/submit_a")
check "the shot's jobs end" wait_done "$job_a"

status_a() {
	(cd "$a" && "$DRAPE" farm status "$job_a") >"$tmp/status_a" 2>&1
	cat "$tmp/status_a"
	grep -q "8 frames: 8 done, 0 running, 0 queued, 0 failed, 0 left" "$tmp/status_a"
}
check "status: 8 done" status_a

bake_once() { # the bake job baked; every frame read that bake
	grep -h "drape: baked the scene" "$a"/drape-farm/shot/log/*.bake.out
	n=$(cat "$a"/drape-farm/shot/log/*_*.out | grep -c "the scene's bake, unchanged")
	echo "$n frames read the bake"
	[ "$n" -eq 8 ] && ! grep -q "drape: baked" "$a"/drape-farm/shot/log/*_*.out
}
check "the bake job bakes the scene; the frame tasks only read it" bake_once
check "the farm's tasks completed in Slurm's accounting: 4" \
	sh -c "[ \"\$(grep \"ArrayJobId=$job_a \" '$tmp/cluster/log/jobcomp.txt' | grep -c JobState=COMPLETED)\" -eq 4 ]"
check "local render of the same shot" local_render "$a" "$epoch_a"
check "every farm frame is bitwise the local frame" same_frames "$a"

# ---- cancelled after some frames, then resumed ------------------------------
b=$tmp/b
shot_in "$b"
cancel_some() {
	(cd "$b" && "$DRAPE" farm submit shot.ini) >"$tmp/submit_b" 2>&1 ||
		{ cat "$tmp/submit_b"; return 1; }
	job_b=$(job_of "$tmp/submit_b")
	echo "$job_b" >"$tmp/job_b"
	for _ in $(seq 1 3000); do
		[ "$(ls "$b/frames" 2>/dev/null | grep -c '^shot.*png$')" -ge 2 ] && break
		sleep 0.1
	done
	scancel "$job_b"
	wait_done "$job_b"
	done_b=$(ls "$b/frames" | grep -c '^shot.*png$')
	echo "$done_b frames before the cancel"
	echo "$done_b" >"$tmp/done_b"
	[ "$done_b" -ge 2 ] && [ "$done_b" -lt 8 ]
}
check "a shot cancelled after some of its frames" cancel_some
job_b=$(cat "$tmp/job_b")
done_b=$(cat "$tmp/done_b")

whole_frames() { # nothing but whole frames in the folder
	for f in "$b"/frames/*; do
		[ "$(tail -c 12 "$f" | od -An -tx1 | tr -d ' \n')" = 0000000049454e44ae426082 ] ||
			{ echo "not whole: $f"; return 1; }
	done
	ls -A "$b/frames"
}
check "the cancel leaves no half-written frame" whole_frames

status_b() {
	(cd "$b" && "$DRAPE" farm status) >"$tmp/status_b" 2>&1
	cat "$tmp/status_b"
	grep -q "8 frames: $done_b done, 0 running, 0 queued" "$tmp/status_b" &&
		grep -q "again:  drape farm resume" "$tmp/status_b"
}
check "status after the cancel: the frames done, the rest to resume" status_b

resume_b() {
	(cd "$b" && "$DRAPE" farm resume "$job_b") >"$tmp/resume_b" 2>&1 ||
		{ cat "$tmp/resume_b"; return 1; }
	cat "$tmp/resume_b"
	job_r=$(job_of "$tmp/resume_b")
	wait_done "$job_r"
	ran=$(completed_tasks "$job_r")
	missing=$((8 - done_b))
	echo "resumed job $job_r: $ran tasks completed in the accounting, $missing frames were missing"
	grep -q "$missing frames in $missing tasks" "$tmp/resume_b" && [ "$ran" -eq "$missing" ]
}
check "resume runs only the missing frames" resume_b
epoch_b=$(sed -n 's/.*SOURCE_DATE_EPOCH=\([0-9]*\).*/\1/p' "$tmp/submit_b")
check "the resumed shot's render date is the shot's" \
	grep -q "SOURCE_DATE_EPOCH=$epoch_b" "$tmp/resume_b"
check "local render of the resumed shot" local_render "$b" "$epoch_b"
check "every frame of the resumed shot is bitwise the local frame" same_frames "$b"
nothing_left() {
	(cd "$b" && "$DRAPE" farm resume) >"$tmp/again" 2>&1
	cat "$tmp/again"
	grep -q "nothing to resume: 8 frames done" "$tmp/again"
}
check "resume when every frame is done submits nothing" nothing_left

# ---- a task requeued in the middle of its chunk -----------------------------
d=$tmp/d
shot_in "$d"
requeue_one() {
	(cd "$d" && SOURCE_DATE_EPOCH=$epoch_a "$DRAPE" farm submit shot.ini --chunk 4) \
		>"$tmp/submit_d" 2>&1 || { cat "$tmp/submit_d"; return 1; }
	job_d=$(job_of "$tmp/submit_d")
	# task 0 has written a frame of its four, and goes on with the next
	for _ in $(seq 1 3000); do
		[ -e "$d/frames/shot1.png" ] && break
		sleep 0.1
	done
	scontrol requeue "${job_d}_0"
	echo "requeued ${job_d}_0"
	# Slurm holds a requeued job back about two minutes; released sooner
	# (scontrol update StartTime=now) the new run failed once on a loaded
	# machine, so the test waits as a cluster would
	wait_done "$job_d"
	(cd "$d" && "$DRAPE" farm status) | tee "$tmp/status_d"
	grep -q "8 frames: 8 done" "$tmp/status_d" &&
		grep -q "frame 1 was written already" "$d/drape-farm/shot/log/${job_d}_0.out" ||
		{ cat "$d/drape-farm/shot/log/${job_d}_0.out"; false; }
}
check "a requeued task goes on where it stopped: the frames it wrote are kept" requeue_one
same_as_a() {
	for f in 1 2 3 4 5 6 7 8; do cmp "$d/frames/shot$f.png" "$a/local/shot$f.png" || return 1; done
}
check "...and its frames are bitwise the local ones" same_as_a

read_only() { # a frame task never bakes: with cache=read, a missing bake is an error
	mkdir -p "$tmp/nocache"
	set +e
	(cd "$d" && DRAPE_CACHE=$tmp/nocache DRAPE_BAKE_OPTIONS=cache=read "$POVRAY_DRAPE" \
		shot.ini +SF2 +EF2 -D -F +W8 +H8) >"$tmp/ro.log" 2>&1
	code=$?
	set -e
	grep -B2 -A2 "not in the cache" "$tmp/ro.log"
	[ "$code" -ne 0 ] && [ -z "$(ls -A "$tmp/nocache")" ]
}
check "cache=read: a bake missing from the cache stops the frame, and none is written" read_only

# ---- a bake that fails cancels its frames ----------------------------------
e=$tmp/e
shot_in "$e"
echo 'sphere { 0, 1' >>"$e/scene.pov" # parses no more
bake_fails() {
	(cd "$e" && "$DRAPE" farm submit shot.ini) >"$tmp/submit_e" 2>&1 ||
		{ cat "$tmp/submit_e"; return 1; }
	job_e=$(job_of "$tmp/submit_e")
	wait_done "$job_e"
	(cd "$e" && "$DRAPE" farm status) | tee "$tmp/status_e"
	grep -q "8 frames: 0 done, 0 running, 0 queued" "$tmp/status_e" &&
		grep -q "bake job [0-9]* (FAILED)" "$tmp/status_e" &&
		grep -q "the bake failed, and its frames with it" "$tmp/status_e" &&
		grep -q "Parse Error" "$e"/drape-farm/shot/log/*.bake.out &&
		[ ! -e "$e/frames" ]
}
check "a bake job that fails cancels the frames after it, and status says why" bake_fails

# ---- bad input, with the cluster up: exit 2, and nothing submitted -----------
c=$tmp/c
shot_in "$c"
jobs_now() { grep -c . "$tmp/cluster/log/jobcomp.txt"; squeue -h -o %i | wc -l; }
refused() { # WHAT ARGS...: exit 2, the message, no job
	what=$1
	shift
	before=$(jobs_now)
	set +e
	(cd "$c" && env ${farm_conf:+SLURM_CONF=$farm_conf} "$DRAPE" farm "$@") >"$tmp/bad" 2>&1
	code=$?
	set -e
	cat "$tmp/bad"
	[ "$code" -eq 2 ] && grep -q "$what" "$tmp/bad" && [ "$(jobs_now)" = "$before" ] &&
		[ -z "$(squeue -h -o %i)" ]
}
grep -v '_Frame=' "$c/shot.ini" >"$c/still.ini"
check "an INI that names no animation: exit 2, nothing submitted" \
	refused "still.ini: names no animation" submit still.ini
check "frames outside the INI's: exit 2, nothing submitted" \
	refused "outside the shot's frames 1-8" submit shot.ini --frames 5-12
no_slurm() {
	cp "$SLURM_CONF" "$tmp/dead.conf"
	sed -i "s/^SlurmctldPort=.*/SlurmctldPort=$(free_port)/" "$tmp/dead.conf"
	farm_conf=$tmp/dead.conf
	refused "Slurm's controller does not answer" submit shot.ini
	code=$?
	farm_conf=
	return $code
}
check "no Slurm answering: exit 2, nothing submitted" no_slurm
check "...and no record of a shot is left" test ! -e "$c/drape-farm"

# ---- the cluster is gone when the test ends ----------------------------------
cluster_dir=$tmp/cluster
cluster_stop
stopped() {
	for p in "$cluster_dir/slurmd.pid" "$cluster_dir/slurmctld.pid" "$cluster_dir/munge/pid"; do
		! kill -0 "$(cat "$p")" 2>/dev/null || { echo "still running: $p"; return 1; }
	done
}
check "the test's cluster leaves nothing running" stopped

echo "1..$tap_n"
[ "$tap_failed" -eq 0 ]
