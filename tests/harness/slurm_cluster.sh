#!/usr/bin/env bash
# A private single-node Slurm for the tests: munged, slurmctld and slurmd from
# Debian, on loopback ports, every file under one folder, processes tracked
# by /proc (proctrack/linuxproc) so neither systemd nor cgroups are needed.
#
#   slurm_cluster.sh start   prints the folder; its slurm.conf is what
#                            SLURM_CONF must name for sbatch, squeue, ...
#   slurm_cluster.sh stop DIR
#
# start exits 3, with the reason on stderr, where the daemons cannot run
# here (not installed, not root, a daemon refuses to start), so a test can
# skip with that reason.
set -euo pipefail

unavailable() {
  echo "slurm_cluster: $*" >&2
  exit 3
}

stop() {
  local dir=$1
  [ -f "$dir/slurmctld.pid" ] && SLURM_CONF=$dir/slurm.conf scancel --user=root --full 2>/dev/null && sleep 1
  for pidfile in slurmd.pid slurmctld.pid munged.pid; do
    [ -f "$dir/$pidfile" ] && kill "$(cat "$dir/$pidfile")" 2>/dev/null || true
  done
  # slurmctld saves its state on the way down: wait so the folder can go.
  for _ in $(seq 50); do
    local alive=0
    for pidfile in slurmd.pid slurmctld.pid munged.pid; do
      [ -f "$dir/$pidfile" ] && kill -0 "$(cat "$dir/$pidfile")" 2>/dev/null && alive=1
    done
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  rm -rf "$dir"
}

start() {
  for tool in munged slurmctld slurmd sbatch scontrol squeue; do
    command -v "$tool" >/dev/null || unavailable "$tool is not installed (scripts/setup.sh installs munge, slurmctld, slurmd, slurm-client)"
  done
  [ "$(id -u)" -eq 0 ] || unavailable "slurmd launches jobs as their user and must run as root; this is uid $(id -u)"

  # munged wants a socket folder that every user can enter and no one else
  # can write: /tmp's sticky bit passes, a 0700 build folder does not.
  local dir
  dir=$(mktemp -d /tmp/gd-slurm.XXXXXX)
  chmod 711 "$dir"
  mkdir "$dir/state" "$dir/spool"
  head -c 1024 /dev/urandom > "$dir/munge.key"
  chmod 400 "$dir/munge.key"
  munged --key-file="$dir/munge.key" --socket="$dir/munge.sock" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munge.seed" 2>"$dir/munged.err" ||
    { stop "$dir"; unavailable "munged did not start: $(tail -n1 "$dir/munged.err")"; }

  # Ports from the process id, so two runs on one machine do not collide.
  local port=$((20000 + ($$ % 20000) * 2))
  cat > "$dir/slurm.conf" <<EOF
ClusterName=gdtest
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge.sock
CredType=cred/munge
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
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
ReturnToService=2
NodeName=gdnode NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=gdnode Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -i 2>"$dir/slurmctld.err" ||
    { stop "$dir"; unavailable "slurmctld did not start: $(tail -n1 "$dir/slurmctld.err")"; }
  slurmd -N gdnode 2>"$dir/slurmd.err" ||
    { stop "$dir"; unavailable "slurmd did not start: $(tail -n1 "$dir/slurmd.err")"; }
  for _ in $(seq 100); do
    if sinfo -h -o %t 2>/dev/null | grep -qx idle; then
      echo "$dir"
      return
    fi
    sleep 0.2
  done
  stop "$dir"
  unavailable "the node did not come up idle in 20 s: $(tail -n2 "$dir/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
}

case "${1:-}" in
  start) start ;;
  stop) stop "${2:?slurm_cluster.sh stop DIR}" ;;
  *) echo "usage: slurm_cluster.sh start | stop DIR" >&2; exit 2 ;;
esac
