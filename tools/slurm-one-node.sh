#!/bin/sh
# slurm-one-node.sh - a sweep through Slurm on this machine alone: installs
# Debian's slurm-wlm and munge if they are missing, writes a one-node
# slurm.conf for this host, starts munged, slurmctld and slurmd, submits
# the `marie sweep --slurm` array of SWEEP, waits for it, collects the
# results into OUT/results.csv and stops the daemons it started
# (docs/sweep.md, "Slurm"). Run as root; not part of the test suite, since
# a CI machine may not allow daemons.
#
# usage: tools/slurm-one-node.sh MARIE SWEEP OUT
set -eu
if [ $# -ne 3 ]; then
    echo "usage: $0 MARIE SWEEP OUT" >&2
    exit 2
fi
marie=$(realpath "$1")
sweep=$2
out=$3
say() { echo "slurm-one-node: $*" >&2; }

if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
    say "installing slurm-wlm and munge"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        slurm-wlm munge > /dev/null
fi

# munge: the key and the daemon, as the munge user.
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
mkdir -p /run/munge /var/lib/munge /var/log/munge
chown munge:munge /run/munge /var/lib/munge /var/log/munge
started=""
if ! munge -n > /dev/null 2>&1; then
    su -s /bin/sh munge -c /usr/sbin/munged
    started="munged"
    n=0
    until munge -n > /dev/null 2>&1; do
        n=$((n + 1))
        [ $n -lt 50 ] || { say "munged did not start"; exit 3; }
        sleep 0.1
    done
fi

# One node: this host, its processors and memory, every daemon as root.
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { print int($2 / 1024) - 512 }' /proc/meminfo)
conf=/etc/slurm/slurm.conf
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
if [ -e "$conf" ] && ! grep -q '^# written by marie slurm-one-node.sh' "$conf"; then
    say "$conf exists and is not this script's: left alone, using it as it is"
else
    cat > "$conf" <<EOF
# written by marie slurm-one-node.sh: a one-node cluster on $host
ClusterName=marie
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=marie Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
fi
stop() {
    for d in slurmd slurmctld; do
        case " $started " in
        *" $d "*) [ -s "/run/$d.pid" ] && kill "$(cat "/run/$d.pid")" 2> /dev/null || true ;;
        esac
    done
    case " $started " in
    *" munged "*) [ -s /run/munge/munged.pid ] && kill "$(cat /run/munge/munged.pid)" 2> /dev/null || true ;;
    esac
}
trap stop EXIT
if ! scontrol ping > /dev/null 2>&1; then
    slurmctld
    started="$started slurmctld"
fi
if ! [ -s /run/slurmd.pid ] || ! kill -0 "$(cat /run/slurmd.pid)" 2> /dev/null; then
    slurmd
    started="$started slurmd"
fi
n=0
until sinfo -h -o %t 2> /dev/null | grep -q '^idle\|^mix'; do
    n=$((n + 1))
    [ $n -lt 300 ] || { say "the node did not come up: $(sinfo 2>&1)"; exit 3; }
    sleep 0.2
done
say "node $host up ($cpus processors)"

script=$("$marie" sweep "$sweep" --out "$out" --slurm)
say "submitting $script"
sbatch --wait "$script"
"$marie" sweep --collect "$out"
say "done: $out/results.csv"
