#!/usr/bin/env bash
# A single-node Slurm cluster on localhost for tests: munged, slurmctld and slurmd of Debian's
# slurm-wlm/munge packages, all state under one private folder (no /etc, no systemd, no
# cgroups), on its own ports and munge socket so that it cannot meet a real cluster.
#
#   scripts/slurm-local.sh start   # idempotent; prints `export SLURM_CONF=...`
#   scripts/slurm-local.sh stop    # stops the three daemons it started (by their pid files)
#   scripts/slurm-local.sh status
#
# ROCKFIT_SLURM_DIR (default /tmp/rockfit-slurm) holds slurm.conf, the munge key and socket,
# state, spool, pid files and logs. Runs as root (SlurmUser=SlurmdUser=root), as in CI.
set -euo pipefail

dir="${ROCKFIT_SLURM_DIR:-/tmp/rockfit-slurm}"
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"

die() { echo "slurm-local: $*" >&2; exit 1; }

alive() { # pid file → true if that process runs
    [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null
}

ready() { # the controller answers and the node takes jobs
    alive "$dir/slurmctld.pid" && alive "$dir/slurmd.pid" || return 1
    local st
    st="$(sinfo -h -N -o %T 2>/dev/null | head -n1)" || return 1
    case "$st" in idle|mixed|allocated|completing) return 0 ;; *) return 1 ;; esac
}

stop_pid() { # pid file, name: TERM, wait, then KILL only that pid
    local f="$1" pid i
    alive "$f" || { rm -f "$f"; return 0; }
    pid="$(cat "$f")"
    kill "$pid" 2>/dev/null || true
    for i in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then kill -9 "$pid" 2>/dev/null || true; fi
    rm -f "$f"
    echo "slurm-local: stopped $2 (pid $pid)"
}

stop() {
    stop_pid "$dir/slurmd.pid" slurmd
    stop_pid "$dir/slurmctld.pid" slurmctld
    stop_pid "$dir/munged.pid" munged
}

start() {
    for b in munged slurmctld slurmd sbatch sinfo scontrol; do
        command -v "$b" >/dev/null || die "$b not found: apt-get install -y slurm-wlm munge"
    done
    [ "$(id -u)" = 0 ] || die "must run as root (SlurmUser=root, SlurmdUser=root)"
    if ready; then
        echo "slurm-local: already running ($conf)"
        echo "export SLURM_CONF=$conf"
        return 0
    fi
    stop >/dev/null # leftovers of a half-started cluster
    rm -rf "$dir/state" "$dir/spool"
    mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
    # munged wants its socket folder searchable by all and its key private to its user.
    chmod 755 "$dir" "$dir/munge"
    if [ ! -s "$dir/munge/munge.key" ]; then
        head -c 1024 /dev/urandom > "$dir/munge/munge.key"
    fi
    chmod 400 "$dir/munge/munge.key"
    local sock="$dir/munge/munge.socket"
    munged --force --socket="$sock" --key-file="$dir/munge/munge.key" \
        --log-file="$dir/munged.log" --pid-file="$dir/munged.pid" \
        --seed-file="$dir/munge/munged.seed" ||
        die "munged did not start: $(tail -n 3 "$dir/munged.log" 2>/dev/null)"
    munge -S "$sock" -n | unmunge -S "$sock" >/dev/null ||
        die "munge does not round-trip a credential (see $dir/munged.log)"
    # The short host name may not resolve on a CI machine: the node is named after it but
    # every address is 127.0.0.1, and slurmd is told its name (-N).
    local node cpus
    node="$(hostname -s 2>/dev/null || echo localhost)"
    [ -n "$node" ] || node=localhost
    cpus="$(nproc)"
    # The node as slurmd sees the hardware (sockets, cores, threads, memory), so that it is not
    # drained for a mismatch; config_overrides below covers what this misses.
    local hw
    hw="$(slurmd -C 2>/dev/null | head -n1 | tr ' ' '\n' | grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' | tr '\n' ' ')" || true
    [ -n "$hw" ] || hw="CPUs=$cpus"
    cat > "$conf" <<CONF
# Written by scripts/slurm-local.sh: a single-node test cluster on localhost.
ClusterName=rockfit-local
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node ${hw}State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    slurmctld -c || die "slurmctld did not start: $(tail -n 5 "$dir/slurmctld.log" 2>/dev/null)"
    slurmd -N "$node" || die "slurmd did not start: $(tail -n 5 "$dir/slurmd.log" 2>/dev/null)"
    local i
    for i in $(seq 60); do
        ready && break
        # A node that registered with an odd state (e.g. after an unclean stop) is resumed.
        if [ $((i % 10)) = 5 ]; then scontrol update nodename="$node" state=resume 2>/dev/null || true; fi
        sleep 0.5
    done
    ready || die "node not idle after 30 s: $(sinfo -N 2>&1 | tail -n 2); logs: $(tail -n 3 "$dir/slurmctld.log" "$dir/slurmd.log" 2>&1)"
    echo "slurm-local: running, node $node with $cpus CPUs ($conf)"
    echo "export SLURM_CONF=$conf"
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    status) if ready; then echo "running ($conf)"; else echo "not running"; exit 1; fi ;;
    *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
