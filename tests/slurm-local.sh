# slurm-local.sh: a one-node Slurm cluster on localhost for the tests, as the
# test's own processes (sourced). slurm_start DIR starts munged, slurmctld and
# slurmd with a generated slurm.conf in DIR and exports SLURM_CONF; slurm_stop
# stops them by their pids. Needs root (slurmd runs jobs as their user) and
# Debian's slurm-wlm and munge.
slurm_start() {
	sd=$1
	mkdir -p "$sd/state" "$sd/spool" "$sd/munge"
	chmod 700 "$sd/munge"
	# a key for this cluster only; munged wants it private and refuses root unless forced
	head -c 1024 /dev/urandom > "$sd/munge/key"
	chmod 400 "$sd/munge/key"
	munged --force --key-file="$sd/munge/key" --socket="$sd/munge/sock" --pid-file="$sd/munge/pid" \
		--log-file="$sd/munge/log" --seed-file="$sd/munge/seed" || return 1
	# ports above the usual ones, from the test's pid, so two runs do not meet
	port=$((20000 + ($$ % 20000) * 2))
	host=$(hostname -s)
	cat > "$sd/slurm.conf" <<EOF
ClusterName=appfab-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sd/munge/sock
StateSaveLocation=$sd/state
SlurmdSpoolDir=$sd/spool
SlurmctldPidFile=$sd/slurmctld.pid
SlurmdPidFile=$sd/slurmd.pid
SlurmctldLogFile=$sd/slurmctld.log
SlurmdLogFile=$sd/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=tiles Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
	SLURM_CONF=$sd/slurm.conf
	export SLURM_CONF
	slurmctld -D -f "$SLURM_CONF" > "$sd/slurmctld.out" 2>&1 &
	ctld=$!
	slurmd -D -f "$SLURM_CONF" > "$sd/slurmd.out" 2>&1 &
	sdd=$!
	# up when the node answers idle (at most 30 s)
	for i in $(seq 150); do
		sinfo -h -o %t 2>/dev/null | grep -q idle && return 0
		sleep 0.2
	done
	return 1
}

slurm_stop() {
	kill -TERM ${sdd:-} ${ctld:-} 2>/dev/null
	wait ${sdd:-} ${ctld:-} 2>/dev/null
	[ -s "$sd/munge/pid" ] && kill -TERM "$(cat "$sd/munge/pid")" 2>/dev/null
	for i in $(seq 50); do [ -e "$sd/munge/pid" ] || break; sleep 0.1; done
	unset SLURM_CONF
}
