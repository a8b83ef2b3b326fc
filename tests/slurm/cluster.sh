#!/usr/bin/env bash
# A one-node SLURM cluster from Debian's packages (slurm-wlm, munge) in a state folder of its
# own, without systemd: munged with its own key and socket, slurmctld and slurmd with a
# slurm.conf written for this host (CPUs and memory from `slurmd -C`), no cgroups
# (proctrack/linuxproc, task/none), select/cons_tres, no accounting. Every daemon runs in
# the foreground of a background job of this shell and is stopped by its own pid file.
#
#   tests/slurm/cluster.sh up DIR      start it (DIR is created); prints the SLURM_CONF line
#   tests/slurm/cluster.sh down DIR    stop the daemons started in DIR (DIR is kept)
#
# or, sourced by a test: slurm_cluster_up DIR / slurm_cluster_down DIR (the daemons are then
# children of the test's shell). Needs root (slurmd starts the job steps as the submitting
# user). A requeued job waits AuthInfo's cred_expire before it may start again, and pending
# jobs are looked at every sched_interval: 10 s and 2 s here instead of 120 s and 60 s, so
# that a self-requeueing job is tested in seconds.

# Two free TCP ports of the loopback interface, for slurmctld and slurmd.
slurm_free_ports() {
    python3 -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])'
}

# Write DIR/slurm.conf for this host.
slurm_write_conf() {
    local dir=$1 host node ports
    host=$(hostname -s)
    node=$(slurmd -C | head -1)   # NodeName=HOST CPUs=... RealMemory=... as slurmd sees them
    read -r -a ports <<< "$(slurm_free_ports)"
    cat > "$dir/slurm.conf" <<EOF
# written by tests/slurm/cluster.sh for a one-node test cluster in $dir
ClusterName=inletsph
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.sock,cred_expire=10
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
TmpFS=$dir/tmp
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=pmix
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=2,bf_interval=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
KillWait=10
MinJobAge=900
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

# Start munged (as the munge user, its own key) and wait for its socket.
slurm_start_munge() {
    local dir=$1 m=$1/munge i
    mkdir -p "$m"
    dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 status=none
    chown -R munge:munge "$m"
    chmod 755 "$m"          # munged wants its socket's folder open to all for clients
    chmod 400 "$m/munge.key"
    runuser -u munge -- munged -F --key-file="$m/munge.key" --socket="$m/munge.sock" \
        --pid-file="$m/munged.pid" --log-file="$m/munged.log" --seed-file="$m/munged.seed" \
        > "$dir/log/munged.out" 2>&1 &
    for i in $(seq 50); do
        [ -S "$m/munge.sock" ] && munge -S "$m/munge.sock" -n > /dev/null 2>&1 && return 0
        sleep 0.2
    done
    echo "cluster.sh: munged did not start (see $dir/log/munged.out)" >&2
    return 1
}

# Bring the cluster up in DIR; on success SLURM_CONF is exported, the node is idle.
slurm_cluster_up() {
    local dir i
    dir=$(mkdir -p "$1" && cd "$1" && pwd) || return 1
    chmod 755 "$dir"
    mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/tmp"
    slurm_write_conf "$dir"
    export SLURM_CONF=$dir/slurm.conf
    slurm_start_munge "$dir" || return 1
    slurmctld -D -f "$SLURM_CONF" > "$dir/log/slurmctld.out" 2>&1 &
    slurmd -D -f "$SLURM_CONF" > "$dir/log/slurmd.out" 2>&1 &
    for i in $(seq 100); do
        sinfo -h -o %t 2>/dev/null | grep -qx idle && return 0
        sleep 0.3
    done
    echo "cluster.sh: the node did not come up idle in 30 s (logs in $dir/log)" >&2
    return 1
}

# Stop a daemon by its pid file: SIGTERM, then SIGKILL after 10 s.
slurm_stop_pid() {
    local f=$1 pid i
    [ -f "$f" ] || return 0
    pid=$(cat "$f")
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid"
    for i in $(seq 50); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    kill -KILL "$pid" 2>/dev/null
}

# Stop what slurm_cluster_up started in DIR: jobs first, then slurmd, slurmctld, munged.
slurm_cluster_down() {
    local dir=$1
    [ -f "$dir/slurm.conf" ] || return 0
    SLURM_CONF=$dir/slurm.conf scancel --quiet --user="$(id -un)" 2>/dev/null
    slurm_stop_pid "$dir/slurmd.pid"
    slurm_stop_pid "$dir/slurmctld.pid"
    slurm_stop_pid "$dir/munge/munged.pid"
    wait 2>/dev/null
    return 0
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
    set -u
    case "${1:-}" in
        up) slurm_cluster_up "${2:?usage: cluster.sh up DIR}" || exit 1
            echo "export SLURM_CONF=$SLURM_CONF"
            disown -a ;;
        down) slurm_cluster_down "${2:?usage: cluster.sh down DIR}" ;;
        *) echo "usage: tests/slurm/cluster.sh up|down DIR" >&2; exit 2 ;;
    esac
fi
