#!/usr/bin/env bash
# A throwaway single-node Slurm cluster for torsobench's tests (docs/cluster.md):
#
#   scripts/slurm-local.sh start [DIR]   installs slurm-wlm and munge when missing, generates a
#                                        munge key in DIR, starts munged, slurmctld and slurmd
#                                        on loopback with DIR's own slurm.conf, waits until the
#                                        node is idle, and prints the line to source (DIR/env).
#   scripts/slurm-local.sh stop [DIR]    stops the three daemons by the pids in DIR, waits for
#                                        them to exit and removes DIR.
#
# DIR defaults to $TB_SLURM_DIR or /tmp/torsobench-slurm. Nothing outside DIR is written or
# read (no /etc/slurm, no /etc/munge, no system munged), so it runs beside a real installation.
# Ports: TB_SLURM_PORT (slurmctld, default 16817) and the next one (slurmd). Needs root: slurmd
# runs jobs as their user, and munged's key must be root's.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmd="${1:-}"
dir="${2:-${TB_SLURM_DIR:-/tmp/torsobench-slurm}}"
port="${TB_SLURM_PORT:-16817}"

die() { echo "slurm-local: $*" >&2; exit 1; }

# Ends the process in pid file $1 (TERM, then KILL after 10 s) and waits for it.
stop_pid() {
  local file="$1" pid
  [ -f "$file" ] || return 0
  pid="$(cat "$file" 2>/dev/null || true)"
  [ -n "$pid" ] || return 0
  if kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null || true
  fi
  rm -f "$file"
}

stop() {
  [ -d "$dir" ] || return 0
  # Jobs first (their steps belong to slurmd), then the daemons in the reverse order of start.
  if [ -f "$dir/slurm.conf" ] && [ -f "$dir/slurmctld.pid" ] && command -v scancel >/dev/null; then
    SLURM_CONF="$dir/slurm.conf" timeout 10 scancel --full --quiet --user "$(id -un)" 2>/dev/null ||
      true
  fi
  stop_pid "$dir/slurmd.pid"
  stop_pid "$dir/slurmctld.pid"
  stop_pid "$dir/munged.pid"
  rm -rf "$dir"
}

start() {
  [ "$(id -u)" -eq 0 ] || die "needs root (slurmd runs the jobs as their users)"
  "$root/scripts/install-deps.sh" slurm-wlm munge
  if [ -f "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    die "$dir: a cluster is already running there (stop it first: $0 stop $dir)"
  fi
  rm -rf "$dir"
  mkdir -p "$dir/state" "$dir/spool"
  chmod 700 "$dir"
  # munge: a fresh key, its own socket, pid, log and seed.
  dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge.key"
  munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" ||
    die "munged did not start (see $dir/munged.log)"
  local host node
  host="$(hostname -s)"
  # The node as slurmd sees it (CPUs, sockets, memory), so that it is not drained for a mismatch.
  node="$(slurmd -C | head -1)"
  cat >"$dir/slurm.conf" <<EOF
# Written by scripts/slurm-local.sh: a throwaway single-node cluster on loopback.
ClusterName=torsobench
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
PlugStackConfig=$dir/plugstack.conf
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$dir/plugstack.conf"
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -f "$SLURM_CONF" || die "slurmctld did not start (see $dir/slurmctld.log)"
  slurmd -f "$SLURM_CONF" || die "slurmd did not start (see $dir/slurmd.log)"
  local state=""
  for _ in $(seq 60); do
    state="$(sinfo --noheader --format=%t 2>/dev/null | head -1 || true)"
    [ "$state" = "idle" ] && break
    sleep 0.5
  done
  [ "$state" = "idle" ] || die "the node is '${state:-not answering}' after 30 s (see $dir/*.log)"
  echo "export SLURM_CONF=$SLURM_CONF" >"$dir/env"
  echo "slurm-local: node $host idle; . $dir/env  (stop: $0 stop $dir)"
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  *) die "usage: $0 start|stop [DIR]" ;;
esac
