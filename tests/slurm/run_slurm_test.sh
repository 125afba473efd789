#!/usr/bin/env bash
# A real single-node Slurm cluster on localhost runs scripts/slurm/sweep.sbatch
# as an array job, and the collected table must equal the table of the same
# sweep run locally.
#
#   tests/slurm/run_slurm_test.sh build/quadsim
#
# As root (it installs Debian's slurm-wlm and munge when missing, and starts
# munged, slurmctld and slurmd by hand, no systemd): every daemon gets its own
# key, socket, ports, state and logs in a temporary folder, is stopped at exit,
# and its log is printed when anything fails. Every wait is bounded; the whole
# test takes about a minute (plus the package install on a fresh machine).
set -euo pipefail

quadsim=$(realpath "${1:?usage: run_slurm_test.sh QUADSIM}")
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
sweep=tests/sweeps/small.yaml   # 12 runs of 0.2 s, relative to $root
shards=3

say() { echo "slurm test: $*"; }
if [[ $(id -u) -ne 0 ]]; then
  say "must run as root (installs packages, starts munged, slurmctld and slurmd)" >&2
  exit 1
fi

# --- packages --------------------------------------------------------------
missing=()
for package in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed' ||
    missing+=("$package")
done
if ((${#missing[@]} > 0)); then
  say "installing ${missing[*]}"
  timeout 300 apt-get update -qq
  DEBIAN_FRONTEND=noninteractive timeout 300 \
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# --- a private cluster in a temporary folder --------------------------------
work=$(mktemp -d /tmp/quadsim-slurm.XXXXXX)
chmod 755 "$work"
mkdir -m 755 "$work/munge" "$work/log" "$work/state" "$work/spool"
export SLURM_CONF=$work/slurm.conf
socket=$work/munge/munge.socket

stop_pid_file() {  # stop_pid_file FILE: the daemon that wrote FILE, and only it
  [[ -s $1 ]] || return 0
  local pid
  pid=$(cat "$1")
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
}
cleanup() {
  timeout 10 scontrol shutdown >/dev/null 2>&1 || true
  stop_pid_file "$work/slurmd.pid"
  stop_pid_file "$work/slurmctld.pid"
  stop_pid_file "$work/munge/munged.pid"
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 1' INT TERM  # so that a timeout still stops the daemons
fail() {
  say "FAILED: $*" >&2
  for log in "$work"/log/* "$work"/cluster/slurm-*.out; do
    [[ -f $log ]] || continue
    echo "----- $log" >&2
    tail -n 60 "$log" >&2
  done
  exit 1
}

# munge: a fresh key, its own socket.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --socket="$socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" \
  --log-file="$work/log/munged.log" || fail "munged did not start"
timeout 10 bash -c "until [[ -S '$socket' ]]; do sleep 0.1; done" || fail "no munge socket"
munge -n -S "$socket" | unmunge -S "$socket" >/dev/null || fail "munge cannot encode and decode"

# Two free loopback ports for slurmctld and slurmd.
read -r controller_port node_port < <(/usr/bin/python3 -c '
import socket
held = [socket.socket() for _ in range(2)]
for s in held: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in held))')

host=$(hostname -s)
cat >"$SLURM_CONF" <<EOF
ClusterName=quadsimtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$controller_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
NodeName=quadsim-node NodeHostname=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=10 State=UP
EOF

slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" -N quadsim-node || fail "slurmd did not start"
timeout 60 bash -c 'until sinfo -h -N -o %T 2>/dev/null | grep -qx idle; do sleep 1; done' ||
  fail "the node did not become idle within 60 s ($(sinfo -N 2>&1 | tr '\n' ' '))"
say "slurmctld and slurmd up on ports $controller_port, $node_port ($(sinfo -h -N -o '%N %T %c CPUs'))"

# --- the same sweep locally and as an array job ------------------------------
cd "$root"
timeout 120 "$quadsim" sweep "$sweep" -j 2 -q -o "$work/local" || fail "the local sweep failed"

mkdir -m 755 "$work/cluster"
say "sbatch --wait --array=0-$((shards - 1)) scripts/slurm/sweep.sbatch $sweep"
QUADSIM=$quadsim timeout 300 sbatch --wait --quiet --array=0-$((shards - 1)) --time=5 \
  --chdir="$root" --output="$work/cluster/slurm-%A_%a.out" \
  scripts/slurm/sweep.sbatch "$sweep" "$work/cluster" ||
  fail "the array job failed or timed out"

shopt -s nullglob
shard_folders=("$work"/cluster/shard-*)
((${#shard_folders[@]} == shards)) || fail "expected $shards shard folders, got ${#shard_folders[@]}"
timeout 60 "$quadsim" collect "${shard_folders[@]}" -o "$work/collected.csv" ||
  fail "quadsim collect reported missing runs"
cmp "$work/collected.csv" "$work/local/summary.csv" ||
  fail "the collected table differs from the local sweep's summary.csv"
rows=$(($(wc -l <"$work/collected.csv") - 1))
say "the array job's $shards shards collect to the local table ($rows runs)"
say "passed"
