#!/usr/bin/env bash
# A real one-node Slurm cluster in a folder, from Debian's slurm-wlm and munge, to try
# scripts/slurm_sweep.sh on one machine and to test it (apps/tests/slurm_test.sh). Not a
# cluster to share: no accounting, no cgroups, run as root (slurmd starts jobs as their user).
#
#   scripts/slurm_local.sh start DIR   munged, slurmctld and slurmd with their state, logs and
#                                      slurm.conf in DIR (fresh); prints "export SLURM_CONF=..."
#                                      once the node is idle (at most 20 s)
#   scripts/slurm_local.sh stop DIR    SIGTERM to the daemons DIR's pid files name (each checked
#                                      by its /proc comm; never by name), SIGKILL after 10 s
#
# Ports: SLURM_TEST_CTLD_PORT (16817) and SLURM_TEST_SLURMD_PORT (16818), away from a real
# Slurm's; two clusters on one host need other ports and folders. Facts behind it: a Slurm
# install's traps are in docs/cluster.md ("A cluster on one machine").
case "${1:-}" in -h | --help | "") sed -n '2,/^[^#]/s/^# \{0,1\}//p' "$0" | grep -v '^#!' ; exit 0 ;; esac
set -euo pipefail
cmd=$1 dir=${2:?"usage: slurm_local.sh start|stop DIR"}
die() { echo "slurm_local: $*" >&2; exit 2; }

# the daemons of DIR: "pidfile comm"
daemons() {
  echo "$dir/run/slurmd.pid slurmd"
  echo "$dir/run/slurmctld.pid slurmctld"
  echo "$dir/run/munged.pid munged"
}

stop() {
  local pids=() pidfile comm pid
  # the jobs first: under proctrack/linuxproc their steps outlive slurmd
  if [ -s "$dir/slurm.conf" ] && [ -s "$dir/run/slurmctld.pid" ]; then
    SLURM_CONF=$dir/slurm.conf timeout 10 scancel --full --partition debug 2> /dev/null || true
    for _ in $(seq 100); do
      [ -z "$(SLURM_CONF=$dir/slurm.conf timeout 5 squeue -h 2> /dev/null)" ] && break
      sleep 0.1
    done
  fi
  while read -r pidfile comm; do
    [ -s "$pidfile" ] || continue
    pid=$(cat "$pidfile")
    # only a daemon of ours: a recycled pid is left alone
    [ "$(cat "/proc/$pid/comm" 2> /dev/null)" = "$comm" ] && pids+=("$pid")
  done < <(daemons)
  [ ${#pids[@]} -gt 0 ] || return 0
  kill -TERM "${pids[@]}" 2> /dev/null || true
  for _ in $(seq 100); do
    local alive=0
    for pid in "${pids[@]}"; do kill -0 "$pid" 2> /dev/null && alive=1; done
    [ $alive -eq 0 ] && return 0
    sleep 0.1
  done
  echo "slurm_local: a daemon outlived SIGTERM by 10 s: SIGKILL" >&2
  kill -KILL "${pids[@]}" 2> /dev/null || true
}

case $cmd in
  stop) stop; exit 0 ;;
  start) ;;
  *) die "unknown command '$cmd' (start or stop)" ;;
esac

for b in munged mungekey slurmctld slurmd sinfo; do
  command -v "$b" > /dev/null || die "$b not found: install Debian's slurm-wlm and munge (scripts/setup.sh)"
done
[ "$(id -u)" -eq 0 ] || die "a one-node cluster needs root here (slurmd runs jobs as their users)"
ctld_port=${SLURM_TEST_CTLD_PORT:-16817} slurmd_port=${SLURM_TEST_SLURMD_PORT:-16818}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
{ [ -e "$dir/slurm.conf" ] || [ -e "$dir/munge/munge.key" ]; } &&
  die "$dir already holds a cluster: stop it and use a fresh folder"
mkdir -p "$dir"/{munge,run,state,spool,log}
# a daemon that does not come up leaves the others stopped and its log's tail
trap 'echo "slurm_local: the cluster did not come up; logs in $dir/log:" >&2; tail -n 5 "$dir"/log/*.log >&2 || true; stop' ERR
# the socket's folder searchable by all, the key's private (munged refuses otherwise)
chmod 700 "$dir/munge"
chmod 755 "$dir" "$dir/run"
mungekey -c -k "$dir/munge/munge.key"
munged -S "$dir/run/munge.socket" --key-file="$dir/munge/munge.key" \
       --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
       --seed-file="$dir/munge/munged.seed"
host=$(hostname -s)
# the node as slurmd sees it (its CPUs, cores and memory), reached on the loopback
node=$(slurmd -C | head -1)
cat > "$dir/slurm.conf" <<EOF
ClusterName=exolocal
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$dir/run/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
KillWait=5
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N "$(echo "$node" | sed 's/^NodeName=\([^ ]*\).*/\1/')"
for _ in $(seq 200); do
  [ "$(sinfo -h -o %T 2> /dev/null)" = idle ] && { trap - ERR; echo "export SLURM_CONF=$SLURM_CONF"; exit 0; }
  sleep 0.1
done
false  # not idle after 20 s: the ERR trap stops it
