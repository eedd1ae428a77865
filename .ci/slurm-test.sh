#!/usr/bin/env bash
# The cluster path on a real scheduler: a one-node Slurm with munge, started by hand, runs
# bench-scenarios/slurm/sweep-array.sh as an array of 4 over a 36,000-episode sweep; the
# merged shards must be the bytes of a single run. A second array has one task cancelled
# part way (scancel) and resubmitted with RESUME=1; it must merge into the same bytes.
# Skipped, with the reason printed, only where Slurm cannot be installed. The daemons it
# starts are stopped by their process ids whatever the outcome.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
  if ! { apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1 ||
         { apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1; }; }; then
    echo "SKIPPED: the Slurm test: slurm-wlm and munge cannot be installed on this machine"
    exit 0
  fi
fi

cargo build --quiet --release -p compare
compare=$root/target/release/compare
job=$root/bench-scenarios/slurm/sweep-array.sh

work=$(mktemp -d)
cleanup() {
  status=$?
  for f in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    if [[ -s "$f" ]]; then kill "$(cat "$f")" 2>/dev/null || true; fi
  done
  sleep 1
  for f in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    if [[ -s "$f" ]]; then kill -9 "$(cat "$f")" 2>/dev/null || true; fi
  done
  if [[ $status -ne 0 ]]; then
    echo "== the Slurm test failed; the daemons' logs:"
    tail -n 20 "$work"/log/*.log 2>/dev/null || true
  fi
  rm -rf "$work"
  exit $status
}
trap cleanup EXIT

mkdir -p "$work"/{spool,state,log,munge}
host=$(hostname)
port=$((20000 + RANDOM % 20000))
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge/munge.key"
munged --key-file="$work/munge/munge.key" --socket="$work/munge/munge.sock" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" --seed-file="$work/munge/seed" --force
cat > "$work/slurm.conf" <<CONF
ClusterName=ci
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 1 60); do
  if sinfo -h -o %t 2>/dev/null | grep -q idle; then break; fi
  sleep 0.5
done
sinfo -h -o %t | grep -q idle || { echo "Slurm did not come up"; exit 1; }
echo "== a one-node Slurm is up on $host ($(nproc) CPUs)"

cat > "$work/sweep.json" <<'SWEEP'
{"name": "slurm-ci", "scenarios": [{"random": {"count": 12000, "seed": 19, "obstacles": [3, 12], "moving_fraction": 0.25}}],
 "planners": ["mouton", "wilschut/as-printed", "wilschut/corrected"]}
SWEEP
"$compare" sweep "$work/sweep.json" --out "$work/single" --quiet

wait_for() { # job id
  for _ in $(seq 1 1200); do
    if [[ -z "$(squeue -h -j "$1" 2>/dev/null)" ]]; then return 0; fi
    sleep 0.5
  done
  echo "job $1 did not finish in 10 minutes"; exit 1
}
submit() { # out dir, extra sbatch arguments...
  local out=$1; shift
  sbatch --parsable --chdir="$work" --export="ALL,COMPARE=$compare" "$@" "$job" "$work/sweep.json" "$out"
}

echo "== an array of 4, merged"
jid=$(submit "$work/a" --array=1-4)
wait_for "$jid"
"$compare" merge --out "$work/a/merged" "$work"/a/shard-{1,2,3,4}
diff -r "$work/single" "$work/a/merged"
echo "the merged shards are the bytes of a single run"

echo "== an array of 4 with task 2 cancelled part way, then resumed"
jid=$(submit "$work/b" --array=1-4)
manifest=$work/b/shard-2/manifest.json
for _ in $(seq 1 2000); do
  if [[ -f "$manifest" ]] && grep -q '"complete": false' "$manifest" && ! grep -q '"done": 0,' "$manifest"; then break; fi
  sleep 0.05
done
scancel "${jid}_2"
wait_for "$jid"
grep -q '"complete": false' "$manifest" || { echo "task 2 finished before it could be cancelled"; exit 1; }
echo "task 2 cancelled after $(grep -o '"done": [0-9]*' "$manifest") of $(grep -o '"cells": [0-9]*' "$manifest")"
jid=$(sbatch --parsable --chdir="$work" --export="ALL,COMPARE=$compare,RESUME=1,SHARDS=4" --array=2 "$job" "$work/sweep.json" "$work/b")
wait_for "$jid"
"$compare" merge --out "$work/b/merged" "$work"/b/shard-{1,2,3,4}
diff -r "$work/single" "$work/b/merged"
echo "the cancelled and resumed shards merge into the bytes of a single run"
