# SPDX-License-Identifier: GPL-3.0-or-later
# Sourced by the farm tests: a real one-machine Slurm cluster in a folder
# of its own.  munged with a key made here, slurmctld and slurmd with a
# slurm.conf written here (free ports, this machine as the one node, the
# job completion log as the accounting), every file, socket and pid in
# that folder.  No system-wide configuration is read or changed, and
# cluster_stop leaves nothing running.
#
#   cluster_start DIR   starts it; exports SLURM_CONF; 1 when it cannot
#   cluster_stop        cancels every job, stops the daemons, waits
#   cluster_skip_reason why Slurm cannot run here ("" when it can)
#   $cluster_cpus       the node's CPUs (default: this machine's)

cluster_skip_reason() {
	for c in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
		command -v "$c" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin
		command -v "$c" >/dev/null 2>&1 ||
			{ echo "no $c (Debian's slurm-wlm and munge: sh scripts/setup)"; return; }
	done
	[ "$(id -u)" -eq 0 ] || { echo "a one-machine Slurm cluster runs as root here"; return; }
	echo ""
}

# a TCP port nobody listens on, from /proc/net/tcp{,6}
free_port() {
	while :; do
		p=$((20000 + $(od -An -N2 -tu2 /dev/urandom) % 40000))
		hex=$(printf '%04X' "$p")
		if ! cat /proc/net/tcp /proc/net/tcp6 2>/dev/null |
			awk '{print $2}' | grep -qi ":$hex\$"; then
			echo "$p"
			return
		fi
	done
}

cluster_start() {
	cluster=$1
	mkdir -p "$cluster/munge" "$cluster/state" "$cluster/spool" "$cluster/log"
	chmod 700 "$cluster/munge"
	mungekey --create --keyfile="$cluster/munge/munge.key" --force >/dev/null 2>&1 ||
		dd if=/dev/urandom of="$cluster/munge/munge.key" bs=1024 count=1 2>/dev/null
	chmod 600 "$cluster/munge/munge.key"
	munged --socket="$cluster/munge/socket" --key-file="$cluster/munge/munge.key" \
		--log-file="$cluster/log/munged.log" --pid-file="$cluster/munge/pid" \
		--seed-file="$cluster/munge/seed" --force 2>"$cluster/log/munged.err" ||
		{ cat "$cluster/log/munged.err"; return 1; }
	node=$(hostname -s)
	cpus=${cluster_cpus:-$(nproc)}
	cat >"$cluster/slurm.conf" <<EOF
ClusterName=drapetest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
AuthInfo=socket=$cluster/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobCompType=jobcomp/filetxt
JobCompLoc=$cluster/log/jobcomp.txt
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=farm Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
	SLURM_CONF=$cluster/slurm.conf
	export SLURM_CONF
	slurmctld -f "$SLURM_CONF" 2>"$cluster/log/slurmctld.err" ||
		{ cat "$cluster/log/slurmctld.err"; return 1; }
	slurmd -f "$SLURM_CONF" 2>"$cluster/log/slurmd.err" ||
		{ cat "$cluster/log/slurmd.err"; return 1; }
	# the node is up when it is idle
	for _ in $(seq 1 100); do
		sinfo -h -o %t 2>/dev/null | grep -q idle && return 0
		sleep 0.2
	done
	echo "the one-machine cluster did not come up:"
	tail -n 5 "$cluster/log/slurmctld.log" "$cluster/log/slurmd.log"
	return 1
}

stop_pid_file() {
	[ -f "$1" ] || return 0
	pid=$(cat "$1")
	kill "$pid" 2>/dev/null || return 0
	for _ in $(seq 1 100); do
		kill -0 "$pid" 2>/dev/null || return 0
		sleep 0.1
	done
	kill -9 "$pid" 2>/dev/null || true
}

cluster_stop() {
	[ -n "${cluster:-}" ] || return 0
	scancel --full --quiet --user=root 2>/dev/null || true
	# the jobs' steps end before their daemon does
	for _ in $(seq 1 50); do
		[ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
		sleep 0.2
	done
	stop_pid_file "$cluster/slurmd.pid"
	stop_pid_file "$cluster/slurmctld.pid"
	stop_pid_file "$cluster/munge/pid"
	cluster=
}
