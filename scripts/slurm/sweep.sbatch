#!/bin/bash
# `quadsim sweep` as a Slurm array job: array task K of N runs shard
# K/N of the sweep (runs r with r mod N = K) into OUT/shard-K; after the array,
# `quadsim collect OUT/shard-*` gives the table of the whole sweep, identical to
# one `quadsim sweep` on one machine. See scripts/slurm/README.md.
#
#   QUADSIM=$PWD/build/quadsim sbatch --array=0-7 scripts/slurm/sweep.sbatch \
#       configs/sweeps/robustness_k1_amplitude.yaml results/robustness [--metrics-only ...]
#
# The array must be 0-(N-1) (or any contiguous range: task IDs count from its
# first). Each task uses --cpus-per-task threads. It always passes --resume, so a
# requeued or resubmitted task keeps the runs it already finished.
#SBATCH --job-name=quadsim-sweep
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

if (($# < 2)); then
  echo "usage: sbatch --array=0-(N-1) sweep.sbatch SWEEP.yaml OUT_DIR [quadsim sweep options]" >&2
  exit 2
fi
sweep=$1
out=$2
shift 2
quadsim=${QUADSIM:-build/quadsim}

task=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(N-1)}
count=${SLURM_ARRAY_TASK_COUNT:?}
shard=$((task - ${SLURM_ARRAY_TASK_MIN:-0}))
if ((shard < 0 || shard >= count)); then
  echo "sweep.sbatch: task $task is not in a contiguous array of $count tasks" >&2
  exit 2
fi

echo "quadsim sweep $sweep: shard $shard/$count on $(hostname) with ${SLURM_CPUS_PER_TASK:-1} CPUs" >&2
exec "$quadsim" sweep "$sweep" --shard "$shard/$count" -o "$out/shard-$shard" \
  -j "${SLURM_CPUS_PER_TASK:-1}" --resume "$@"
