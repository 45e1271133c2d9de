#!/usr/bin/env bash
# A single-node Slurm on this machine, to try a job array before a cluster (the test suite's
# tests/slurm.rs runs the README's array on it):
#
#   scripts/slurm-local.sh start DIR   start munged, slurmctld and slurmd, all their files in DIR
#   scripts/slurm-local.sh stop DIR    stop them, by the PIDs they wrote in DIR
#
# then, in the shell that submits:  export SLURM_CONF=DIR/slurm.conf; sbatch ...; squeue
#
# It installs Debian's slurmctld, slurmd, slurm-client and munge where they are missing (apt,
# as root or through sudo) and runs as root without systemd, touching nothing outside DIR:
# its own munge key and socket, its own configuration, state and logs. SLURM_PORT (default
# 6817) is slurmctld's port and the next one slurmd's.
set -euo pipefail

usage() { echo "usage: $0 start DIR | stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
mkdir -p "$2"
dir=$(cd "$2" && pwd)

stop() {
  # Daemons first, then munged (they sign their last messages with it); each by its PID file.
  for name in slurmd slurmctld munged; do
    local pidfile="$dir/$name.pid"
    [ -s "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile")
    if kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
}

start() {
  # 1. The packages (22.05 on Debian 12), without the recommended extras.
  local missing=()
  for p in slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "installing: ${missing[*]}" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
  fi

  # 2. munge: a key of our own, and a socket in DIR (munged refuses folders others can write).
  mkdir -p "$dir/munge" "$dir/state" "$dir/spool"
  chmod 700 "$dir" "$dir/munge"
  [ -s "$dir/munge/munge.key" ] || head -c 1024 /dev/urandom >"$dir/munge/munge.key"
  chmod 400 "$dir/munge/munge.key"
  munged --force --socket="$dir/munge/socket" --key-file="$dir/munge/munge.key" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/seed"

  # 3. slurm.conf: one node with this machine's CPUs and memory, one partition. No cgroups
  # (proctrack/linuxproc, task/none) and no accounting, so nothing but these daemons is needed.
  # batch_sched_delay=0 starts a pending task as soon as CPUs free up (by default Slurm may
  # wait 3 s, most of a short task's time on one node).
  local port=${SLURM_PORT:-6817} cpus mem
  cpus=$(nproc)
  mem=$(awk '/MemTotal/ { print int($2 / 1024) }' /proc/meminfo)
  cat >"$dir/slurm.conf" <<EOF
ClusterName=local
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SchedulerParameters=batch_sched_delay=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"

  # 4. The controller and the node's daemon; a fresh state (-c) each start.
  slurmctld -c -f "$SLURM_CONF" -L "$dir/slurmctld.log"
  slurmd -N localhost -f "$SLURM_CONF" -L "$dir/slurmd.log"

  # 5. Ready when the node is idle (seconds).
  for _ in $(seq 150); do
    if [ "$(sinfo -h -N -o %T 2>/dev/null)" = idle ]; then
      echo "export SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 0.2
  done
  echo "error: the node did not become idle within 30 s; see $dir/slurmctld.log and $dir/slurmd.log" >&2
  sinfo -N >&2 || true
  stop
  exit 1
}

case "$cmd" in
  start) stop; start ;;
  stop) stop ;;
  *) usage ;;
esac
