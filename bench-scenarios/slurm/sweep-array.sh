#!/bin/bash
# One shard of a sweep per task of a Slurm job array:
#
#   sbatch --array=1-16 bench-scenarios/slurm/sweep-array.sh SWEEP.json OUT_DIR
#   # ... when every task has finished:
#   compare merge --out OUT_DIR/merged OUT_DIR/shard-*
#
# Task K of N runs the cells i with i mod N = K - 1 into OUT_DIR/shard-K. A task that was
# cancelled or failed continues where it stopped when it is submitted again with RESUME=1
# (`sbatch --array=K --export=ALL,RESUME=1 ...`): rows already written are kept, and the
# merged output is the same bytes as an uninterrupted run.
#
# Environment: COMPARE, the compare binary (default `compare` on the PATH); SHARDS, the
# shard count (default: the array's task count, SLURM_ARRAY_TASK_COUNT); RESUME=1 to resume.
#SBATCH --job-name=sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

sweep=${1:?usage: sweep-array.sh SWEEP.json OUT_DIR}
out=${2:?usage: sweep-array.sh SWEEP.json OUT_DIR}
k=${SLURM_ARRAY_TASK_ID:?run this script as a Slurm job array (sbatch --array=1-N)}
shards=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set SHARDS to the shard count}}
compare=${COMPARE:-compare}

args=(sweep "$sweep" --shard "$k/$shards" --out "$out/shard-$k" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet)
if [[ "${RESUME:-0}" == 1 ]]; then
  args+=(--resume)
fi
exec "$compare" "${args[@]}"
