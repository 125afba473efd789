#!/usr/bin/env bash
# scripts/sweep_gains.sh (a shell loop) and scripts/sweep_parallel.sh (GNU
# parallel) on short runs: both end with `quadsim collect`, and their tables
# must be identical. Skipped (77) without GNU parallel.
# Usage: check_scripts.sh QUADSIM WORK_DIR
set -euo pipefail
export QUADSIM=$1
work=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
command -v parallel >/dev/null || { echo "GNU parallel is not installed"; exit 77; }
rm -rf "$work"
"$root/scripts/sweep_gains.sh" "$work/loop" --set simulation.duration=0.2
JOBS=2 "$root/scripts/sweep_parallel.sh" "$work/parallel" --set simulation.duration=0.2
rows=$(($(wc -l <"$work/loop/summary.csv") - 1))
[[ $rows -eq 9 ]] || { echo "expected 9 rows, got $rows"; exit 1; }
head -c 80 "$work/loop/summary.csv"; echo
cmp "$work/loop/summary.csv" "$work/parallel/summary.csv"
echo "both scripts: the same table of $rows runs"
