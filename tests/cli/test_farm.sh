#!/bin/sh
# SPDX-License-Identifier: GPL-3.0-or-later
# drape farm without a cluster (and under the sanitizers): its usage, the
# INI read as POV-Ray reads it (frames, sections, switches, the frames'
# names by POV-Ray's rules, shown by --dry-run), and every bad input
# refused with exit 2 and the file and line, before anything is submitted.
# tests/farm/test_farm.sh runs the farm itself on a one-machine cluster.
set -eu
. "${srcdir:-.}/tests/tap.sh"
export DRAPE_POVRAY=/bin/true # found, never run: nothing here renders
cd "$tmp"
mkdir -p scenes
echo 'sphere { 0, 1 }' >scenes/s.pov

# shot NAME LINES...: NAME.ini with these lines
shot() {
	name=$1
	shift
	printf '%s\n' "$@" >"$name.ini"
}

# exits CODE TEXT ARGS...: drape farm ARGS exits CODE, saying TEXT
exits() {
	code=$1 text=$2
	shift 2
	run "$DRAPE" farm "$@"
	cat "$tmp/out" "$tmp/err"
	[ "$rc" -eq "$code" ] || { echo "exit status $rc, not $code"; return 1; }
	grep -qF -- "$text" "$tmp/out" "$tmp/err"
}

check "no subcommand: usage, exit 1" exits 1 "usage: drape farm submit"
check "--help: exit 0, the three subcommands" exits 0 "drape farm resume" --help
check "submit --help" exits 0 "SOURCE_DATE_EPOCH" submit --help
check "an unknown subcommand: exit 1" exits 1 "unknown farm command" launch x.ini
check "submit without an INI: exit 1" exits 1 "needs the shot's INI" submit
shot a "Input_File_Name=scenes/s.pov" "Initial_Frame=1" "Final_Frame=8"
check "--chunk 0: exit 1" exits 1 "--chunk: '0'" submit a.ini --chunk 0
check "an unknown option: exit 1" exits 1 "unknown option --frame" submit a.ini --frame 2
check "--threads without a value: exit 1" exits 1 "--threads needs a value" submit a.ini --threads

# ---- the frames and their names -------------------------------------------
names() { # EXPECTED-FRAME-LINES... -- ARGS...: the dry run lists exactly these
	want=""
	while [ "$1" != -- ]; do
		want="$want$1
"
		shift
	done
	shift
	run "$DRAPE" farm submit "$@" --dry-run
	cat "$tmp/out" "$tmp/err"
	[ "$rc" -eq 0 ] || return 1
	got=$(sed -n 's/^  frame //p' "$tmp/out")
	[ "$got
" = "$want" ]
}
shot b "Input_File_Name=scenes/s.pov" "Output_File_Name=frames/shot" \
	"Initial_Frame=1" "Final_Frame=120" "Initial_Clock=0" "Final_Clock=1"
check "Output_File_Name=frames/shot, Final_Frame=120: three digits" \
	names "1: frames/shot001.png" "2: frames/shot002.png" "120: frames/shot120.png" -- \
	b.ini --frames 1-2,120
check "no Output_File_Name: beside the scene, named after it" \
	names "3: scenes/s3.png" -- a.ini --frames 3
shot c "Input_File_Name=scenes/s.pov" "Output_File_Name=out/" "Output_File_Type=T" \
	"Initial_Frame=1" "Final_Frame=10"
check "a folder and Targa: out/s03.tga" names "3: out/s03.tga" -- c.ini --frames 3
shot d "Input_File_Name=scenes/s.pov" "Output_File_Name=out/x.png ; not the type's extension: kept" \
	"Initial_Frame=1" "Final_Frame=10" "Output_File_Type=E"
check "OpenEXR; a comment after the value" names "3: out/x.png03.exr" -- d.ini --frames 3
shot e "Input_File_Name=scenes/s.pov" "Output_File_Name=out/x.png" \
	"Initial_Frame=1" "Final_Frame=10"
check "the type's own extension is dropped: out/x03.png" names "3: out/x03.png" -- e.ini --frames 3
shot f "Input_File_Name=scenes/s.pov" "Initial_Frame=1" "Final_Frame=8" "Frame_Step=3"
check "Frame_Step=3: frames 1, 4, 7" names "1: scenes/s1.png" "4: scenes/s4.png" \
	"7: scenes/s7.png" -- f.ini
check "--frames keeps to the steps" names "4: scenes/s4.png" -- f.ini --frames 2-6
shot g "Input_File_Name=scenes/s.pov" "Initial_Frame=1" "Final_Frame=8" \
	"Subset_Start_Frame=6" "Subset_End_Frame=7"
check "the INI's subset is the default frames" names "6: scenes/s6.png" "7: scenes/s7.png" -- g.ini
shot h "; switches, as POV-Ray takes them in an INI" "scenes/s.pov" "+KFI2 +KFF4 +Oshot +FN" \
	"[Long]" "+KFF400" "[other]" "+KFF9"
check "switches and a bare scene name" names "2: shot2.png" "3: shot3.png" "4: shot4.png" -- h.ini
check "a section: the top and [Long]" names "400: shot400.png" -- "h.ini[long]" --frames 400
check "overlapping ranges name each frame once" names "1: scenes/s1.png" "2: scenes/s2.png" \
	"3: scenes/s3.png" "4: scenes/s4.png" -- a.ini --frames 3-4,1-3,2
shot hash "Input_File_Name=scenes/s.pov # the scene" "Initial_Frame=1" "Final_Frame=8 # the last" \
	"+KFF8 +STP3 ; a step of 3, as a switch" "lib/"
check "'#' comments after values, +STP, a library folder as a bare word" \
	names "1: scenes/s1.png" "4: scenes/s4.png" "7: scenes/s7.png" -- hash.ini
shot sub "Input_File_Name=scenes/s.pov" "Initial_Frame=1" "Final_Frame=10" "Frame_Step=2" \
	"Subset_Start_Frame=4"
check "Frame_Step counts from the subset's start, as POV-Ray does" \
	names "4: scenes/s04.png" "6: scenes/s06.png" "8: scenes/s08.png" "10: scenes/s10.png" -- sub.ini
check "...and --frames before the subset's start keeps to the same steps" \
	names "2: scenes/s02.png" "4: scenes/s04.png" -- sub.ini --frames 1-4
shot low "Input_File_Name=scenes/s.pov" "Initial_Frame=10" "Final_Frame=20" "Frame_Step=2" \
	"Subset_Start_Frame=5"
check "a subset starting before Initial_Frame starts there, as POV-Ray raises it" \
	names "10: scenes/s10.png" "12: scenes/s12.png" "14: scenes/s14.png" "16: scenes/s16.png" \
	"18: scenes/s18.png" "20: scenes/s20.png" -- low.ini

# ---- bad input: exit 2, with the file and line -----------------------------
shot still "Input_File_Name=scenes/s.pov" "Width=320"
check "an INI that names no animation" exits 2 "still.ini: names no animation" submit still.ini
check "a missing INI" exits 2 "nothing.ini: No such file" submit nothing.ini
shot bad "Input_File_Name=scenes/s.pov" "Initial_Frame=1" "Final_Frame=eight"
check "a frame that is not a number: its line" exits 2 \
	"bad.ini:3: Final_Frame: 'eight' is not a frame number" submit bad.ini
shot inc "Input_File_Name=scenes/s.pov" "Include_Ini=more.ini" "Final_Frame=8"
check "Include_Ini: its line" exits 2 "inc.ini:2: Include_Ini" submit inc.ini
shot cyc "Input_File_Name=scenes/s.pov" "Final_Frame=9" "Cyclic_Animation=on"
check "Cyclic_Animation: frames 1-9, named to the digits of frame 10" \
	names "1: scenes/s01.png" "9: scenes/s09.png" -- cyc.ini --frames 1,9
shot noscene "Final_Frame=8"
check "no scene" exits 2 "names no scene" submit noscene.ini
shot off "Input_File_Name=scenes/s.pov" "Final_Frame=8" "Output_To_File=off"
check "Output_To_File=off" exits 2 "Output_To_File is off" submit off.ini
shot out "Input_File_Name=scenes/s.pov" "Final_Frame=8" "Output_File_Name=-"
check "frames to stdout" exits 2 "not to -" submit out.ini
check "a section that is not there" exits 2 "no section [Short]" submit "h.ini[Short]"
shot other "Input_File_Name=scenes/s.pov" "Final_Frame=8" "common.ini"
check "a bare INI name (another INI to read): its line" exits 2 \
	"other.ini:3: common.ini: another INI file" submit other.ini
shot spaced "Input_File_Name=scenes/s.pov" "Final_Frame=8" 'Output_File_Name="out dir/s"'
check "a space in the frames' folder: POV-Ray would split it" exits 2 \
	"the frames' folder (Output_File_Name) 'out dir/' holds ' '" submit spaced.ini
check "SOURCE_DATE_EPOCH that is not a number" \
	sh -c 'SOURCE_DATE_EPOCH=yesterday "$DRAPE" farm submit a.ini 2>&1 | grep -q "SOURCE_DATE_EPOCH is not a number" '
shot gone "Input_File_Name=scenes/gone.pov" "Final_Frame=8"
check "a scene that is not there" exits 2 "the scene scenes/gone.pov is not there" submit gone.ini
check "--frames outside the shot" exits 2 "--frames 7-9: outside the shot's frames 1-8" \
	submit a.ini --frames 7-9
check "--frames not a range" exits 2 "--frames: '3-' is not a frame" submit a.ini --frames 3-
check "--frames backwards" exits 2 "--frames: '5-2' is not a frame" submit a.ini --frames 5-2
check "--frames off the steps" exits 2 "no frame of the shot (1-8, step 3)" \
	submit f.ini --frames 2-3
mkdir -p empty
no_path() { # no scontrol to run
	run env PATH="$tmp/empty" "$DRAPE" farm submit a.ini
	cat "$tmp/err"
	[ "$rc" -eq 2 ] && has_text "$tmp/err" "scontrol is not on the PATH"
}
check "no Slurm on the PATH: exit 2" no_path
nobody() { # a cluster configuration whose controller is not there
	printf 'ClusterName=none\nSlurmctldHost=localhost\nSlurmctldPort=9\n' >"$tmp/none.conf"
	command -v scontrol >/dev/null 2>&1 || { echo "no scontrol: skipped"; return 0; }
	SLURM_CONF=$tmp/none.conf exits 2 "Slurm's controller does not answer" submit a.ini
}
check "no Slurm controller answering: exit 2" nobody
check "...and no record is left of any of it" test ! -e drape-farm
check "status with nothing submitted here: exit 2" exits 2 "no shot was submitted from here" status
check "resume of a job not submitted here: exit 2" exits 2 "has the job 77" resume 77
check "status of an INI not submitted here: exit 2" exits 2 "no shot of a.ini was submitted" status a.ini

# ---- submit, status and resume against a stand-in for Slurm's commands ----
# (the real cluster is tests/farm/test_farm.sh's; here sacct answers, as a
# cluster with slurmdbd does, and the tasks' states are set by hand)
fake=$tmp/fake
mkdir -p "$fake"
cat >"$fake/scontrol" <<'EOF2'
#!/bin/sh
[ "$1" = ping ] && { echo "Slurmctld(primary) at here is UP"; exit 0; }
echo "JobCompType             = jobcomp/none"
EOF2
cat >"$fake/sbatch" <<'EOF2'
#!/bin/sh
n=$(($(cat "$FAKE/next" 2>/dev/null || echo 0) + 1))
echo "$n" >"$FAKE/next"
echo "$n: $*" >>"$FAKE/sbatch.log"
echo "$n"
EOF2
printf '#!/bin/sh
case "$*" in *"-r -j 2 "*) cat "$FAKE/queue.txt" 2>/dev/null ;; esac
' >"$fake/squeue"
printf '#!/bin/sh
cat "$FAKE/sacct.txt"
' >"$fake/sacct"
printf '#!/bin/sh
echo "$*" >>"$FAKE/scancel.log"
' >"$fake/scancel"
chmod +x "$fake"/*
farm() { env FAKE="$fake" PATH="$fake:$PATH" "$DRAPE" farm "$@"; }
fake_submit() {
	farm submit a.ini --chunk 2 -- --time=5 >"$tmp/out" 2>&1 || { cat "$tmp/out"; return 1; }
	cat "$tmp/out" "$fake/sbatch.log"
	has_text "$tmp/out" "8 frames in 4 tasks of 2; bake job 1, frames job 2 after it" &&
		grep -q "^1: .*--time=5 .*/drape-farm/a/1.sh bake\$" "$fake/sbatch.log" &&
		! grep -q "^1: .*--array" "$fake/sbatch.log" &&
		grep -q "^2: .*--array=0-3 --dependency=afterok:1 --kill-on-invalid-dep=yes --time=5 .*/1.sh frames\$" "$fake/sbatch.log" &&
		[ "$(cat drape-farm/a/1.frames | tr '\n' ' ')" = "1 s1.png 2 s2.png 3 s3.png 4 s4.png 5 s5.png 6 s6.png 7 s7.png 8 s8.png " ]
}
check "submit: the bake job, then the array after it, with sbatch's own options" fake_submit
whole_png() { printf '\211PNG\r\n\032\n\0\0\0\0IEND\256B`\202' >"$1"; }
whole_png scenes/s1.png
whole_png scenes/s2.png
printf '\211PNG\r\n\032\n' >scenes/s3.png # cut short
printf '1|COMPLETED\n2_0|COMPLETED\n2_1|FAILED\n2_2|CANCELLED by 0\n2_[3]|PENDING\n' >"$fake/sacct.txt"
echo "3|RUNNING" >"$fake/queue.txt"
fake_status() {
	farm status 2 >"$tmp/out" 2>&1 || { cat "$tmp/out"; return 1; }
	cat "$tmp/out"
	has_text "$tmp/out" "8 frames: 2 done, 2 running, 0 queued, 4 failed, 0 left" &&
		has_text "$tmp/out" "failed: frame 3 (task 2_1: FAILED" &&
		has_text "$tmp/out" "failed: frame 5 (task 2_2: CANCELLED" &&
		has_text "$tmp/out" "submission 1: bake job 1 (COMPLETED), frames job 2" &&
		! has_text "$tmp/out" "again:"
}
check "status: whole frames done, the accounting's failed, the queue's running" fake_status
fake_resume() {
	farm resume >"$tmp/out" 2>&1 || { cat "$tmp/out"; return 1; }
	cat "$tmp/out"
	has_text "$tmp/out" "4 frames in 2 tasks of 2; bake job 3, frames job 4" &&
		[ "$(cat drape-farm/a/2.frames | tr '\n' ' ')" = "3 s3.png 4 s4.png 5 s5.png 6 s6.png " ] &&
		grep -q "^4: .*--array=0-1 --dependency=afterok:3 --kill-on-invalid-dep=yes --time=5 .*/2.sh frames\$" "$fake/sbatch.log"
}
check "resume: only the frames neither done nor running, the chunk and sbatch's options kept" fake_resume
live_refused() {
	farm submit a.ini >"$tmp/out" 2>&1
	code=$?
	cat "$tmp/out"
	[ "$code" -eq 2 ] && has_text "$tmp/out" "the shot's job 2 is still queued or running" &&
		[ "$(grep -c . "$fake/sbatch.log")" -eq 4 ]
}
check "submit while the shot's frames run: refused, exit 2, nothing submitted" live_refused
farm_status_of() { farm status >"$tmp/out" 2>&1; cat "$tmp/out"; has_text "$tmp/out" "$1"; }
old_frame() { # a whole frame older than the submission that asked for it is not done
	touch -d 2000-01-01 scenes/s2.png
	farm_status_of "8 frames: 1 done"
	code=$?
	touch scenes/s2.png
	return $code
}
check "a frame left from an older render of the shot is not counted done" old_frame
fake_damaged() {
	cp drape-farm/a/jobs "$tmp/jobs.keep"
	echo "3 4 3 0 2" >>drape-farm/a/jobs
	farm status >"$tmp/out" 2>&1
	code=$?
	cp "$tmp/jobs.keep" drape-farm/a/jobs
	cat "$tmp/out"
	[ "$code" -eq 2 ] && has_text "$tmp/out" "drape-farm/a/jobs: damaged"
}
check "a damaged jobs file: status says so, exit 2" fake_damaged
fake_script() { # the script a task runs: the frames of its chunk, renamed in whole
	sh -n drape-farm/a/2.sh &&
		grep -q "^export SOURCE_DATE_EPOCH=" drape-farm/a/2.sh &&
		grep -q "cache=read" drape-farm/a/2.sh &&
		grep -q "^frames=.*/drape-farm/a/2.frames'\$" drape-farm/a/2.sh
}
check "the task script parses, carries the render date and reads the cache only" fake_script
check "status of a job of another shot: exit 2" exits 2 "has the job 99" status 99

echo "1..$tap_n"
[ "$tap_failed" -eq 0 ]
