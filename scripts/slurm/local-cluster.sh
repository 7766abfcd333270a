#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the test of array.sh (test.sh) or to try
# the array script by hand. Needs root and Debian's slurmctld, slurmd, slurm-client and munge
# packages. Everything it writes (configuration, state, logs) goes to DIR.
#
#   scripts/slurm/local-cluster.sh start DIR    # prints `export SLURM_CONF=DIR/slurm.conf`
#   scripts/slurm/local-cluster.sh stop DIR
set -euo pipefail
cmd=${1:?usage: local-cluster.sh start|stop DIR}
dir=${2:?usage: local-cluster.sh start|stop DIR}
export SLURM_CONF=$dir/slurm.conf

start() {
  mkdir -p "$dir/state" "$dir/spool"
  # munge: the packages' key, the default socket; started unless it runs already.
  if ! munge -n >/dev/null 2>&1; then
    mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
    if id munge >/dev/null 2>&1; then
      runuser -u munge -- /usr/sbin/munged
    else
      /usr/sbin/munged --force
    fi
    for _ in $(seq 50); do munge -n >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n >/dev/null || { echo "munged did not start" >&2; exit 1; }
    touch "$dir/munged-started-here"
  fi
  local node
  node=$(slurmd -C | head -1)   # NodeName=HOST CPUs=... as slurmd sees this machine
  cat > "$SLURM_CONF" <<CONF
ClusterName=aris-test
SlurmctldHost=$(hostname -s)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
$node State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  slurmctld -i
  slurmd
  for _ in $(seq 100); do
    state=$(sinfo -h -o %T 2>/dev/null | head -1 || true)
    [ "$state" = idle ] && break
    sleep 0.2
  done
  if [ "${state:-}" != idle ]; then
    echo "the local Slurm cluster did not come up (node state: ${state:-none}); logs in $dir" >&2
    tail -20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
    exit 1
  fi
  echo "export SLURM_CONF=$SLURM_CONF"
}

stop() {
  for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid"; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null || true
  done
  if [ -f "$dir/munged-started-here" ]; then
    pkill -x munged 2>/dev/null || true
    rm -f "$dir/munged-started-here"
  fi
}

case $cmd in
  start) start ;;
  stop) stop ;;
  *) echo "unknown command $cmd: start or stop" >&2; exit 2 ;;
esac
