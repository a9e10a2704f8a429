#!/usr/bin/env bash
# A single-node SLURM on this machine, for tests/test_slurm.py (docs: tests/README.md).
#
#   sudo tests/slurm/start-local-slurm.sh start   # install if needed, configure, start, wait idle
#   sudo tests/slurm/start-local-slurm.sh stop    # stop the daemons (configuration is kept)
#
# As root on Debian: installs slurm-wlm and munge from the Debian archive if missing, writes a
# munge key and a minimal slurm.conf (one node = this host with its cores and memory, one
# partition "local"), starts munged, slurmctld and slurmd directly (no systemd needed) and
# waits until `sinfo` shows the node idle. Nothing reaches outside the machine: the daemons
# listen on this host only. No accounting daemon: sacct then asks slurmctld, which keeps
# finished jobs for MinJobAge seconds (long enough for the executor plugin's status checks).
set -euo pipefail

ACTION=${1:-start}
CONF_DIR=/etc/slurm
STATE=/var/lib/slurm-local
LOGS=/var/log/slurm-local

stop() {
    pkill -x slurmd 2>/dev/null || true
    pkill -x slurmctld 2>/dev/null || true
    pkill -x munged 2>/dev/null || true
    for _ in $(seq 1 30); do
        pgrep -x slurmd >/dev/null || pgrep -x slurmctld >/dev/null || break
        sleep 1
    done
}

if [ "$ACTION" = stop ]; then
    stop
    echo "local SLURM stopped"
    exit 0
fi
if [ "$ACTION" != start ]; then
    echo "usage: $0 start|stop" >&2
    exit 2
fi
if [ "$(id -u)" -ne 0 ]; then
    echo "$0: must run as root (it installs packages and starts daemons)" >&2
    exit 1
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi

stop  # a clean start
mkdir -p "$CONF_DIR" "$STATE/ctld" "$STATE/d" "$LOGS" /etc/munge /var/lib/munge /var/log/munge /run/munge
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge 2>/dev/null || true
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0400 /etc/munge/munge.key

HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))  # 1 GiB for the OS
cat > "$CONF_DIR/slurm.conf" <<CONF
# written by tests/slurm/start-local-slurm.sh: a single-node test cluster
ClusterName=local
SlurmctldHost=$HOST
SlurmctldAddr=127.0.0.1
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=$LOGS/slurmctld.log
SlurmdLogFile=$LOGS/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MinJobAge=3600
KillWait=10
SlurmdTimeout=60
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

if id munge >/dev/null 2>&1; then
    su -s /bin/sh munge -c "munged"
else
    munged --force
fi
slurmctld
slurmd

for _ in $(seq 1 60); do
    if sinfo -h -o "%t" 2>/dev/null | grep -qx "idle"; then
        sinfo
        echo "local SLURM ready: $(sinfo --version)"
        exit 0
    fi
    sleep 1
done
echo "$0: the node did not become idle; see $LOGS/slurmctld.log and $LOGS/slurmd.log" >&2
sinfo >&2 || true
exit 1
