#!/usr/bin/env bash
# A one-node SLURM cluster on this machine for tests/test_slurm.py (make test-slurm): munge,
# slurmctld and slurmd started directly (no systemd; this is meant for containers and CI).
# Idempotent: does nothing when `sinfo` already answers with a usable node. Needs root and the
# Debian packages slurm-wlm and munge (make test-slurm installs them).
#   tests/slurm/start.sh          start (or check) the cluster
#   tests/slurm/start.sh stop     stop the daemons this script started
set -euo pipefail

CONF=/etc/slurm/slurm.conf
MARK="# written by swfg-bench tests/slurm/start.sh"
STATE=/var/lib/swfg-slurm          # spool, state, logs, pid files
NODE=$(hostname -s)

if [[ ${1:-} == stop ]]; then
    for pid in "$STATE/slurmd.pid" "$STATE/slurmctld.pid" /run/munge/munged.pid; do
        [[ -f $pid ]] && kill "$(cat "$pid")" 2>/dev/null || true
    done
    exit 0
fi

ready() { sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; }
if ready; then
    echo "slurm: already running ($(sinfo -h -N -o '%N %c CPUs %m MB %T'))"
    exit 0
fi

for cmd in munged slurmctld slurmd sinfo; do
    command -v "$cmd" >/dev/null || { echo "slurm: $cmd missing (apt-get install -y slurm-wlm munge)" >&2; exit 1; }
done
if [[ -f $CONF ]] && ! grep -qF "$MARK" "$CONF"; then
    echo "slurm: $CONF exists and was not written by this script; not touching it" >&2
    exit 1
fi

# --- munge: a key and the daemon (as the munge user, as Debian's service does)
mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
[[ -s /etc/munge/munge.key ]] || mungekey --create --keyfile=/etc/munge/munge.key
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 0700 /etc/munge && chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- munged
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
fi

# --- slurm.conf: one node with this machine's CPUs and 80 % of its memory, one partition
mkdir -p "$STATE"/{ctld,d} /etc/slurm
CPUS=$(nproc)
MEM=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
cat > "$CONF" <<EOF
$MARK
ClusterName=swfgtest
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
# no cgroups in a container: plain process tracking, no task affinity, no accounting daemon
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/linux
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
SlurmdTimeout=60
MinJobAge=300
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
# no cgroup.conf needed: no cgroup plugin is configured

# --- the daemons (they fork into the background themselves; -c: start from a clean state)
pgrep -F "$STATE/slurmctld.pid" >/dev/null 2>&1 || slurmctld -c
pgrep -F "$STATE/slurmd.pid" >/dev/null 2>&1 || slurmd
for _ in $(seq 60); do
    ready && break
    scontrol update nodename="$NODE" state=resume >/dev/null 2>&1 || true
    sleep 1
done
if ! ready; then
    echo "slurm: the node did not come up; logs:" >&2
    tail -n 20 "$STATE"/slurmctld.log "$STATE"/slurmd.log >&2 || true
    exit 1
fi
echo "slurm: running ($(sinfo -h -N -o '%N %c CPUs %m MB %T')); config $CONF, logs $STATE"
