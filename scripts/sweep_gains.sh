#!/usr/bin/env bash
# A gain sweep as users write it: a plain shell loop of single `quadsim` runs,
# one result file each, then one table from `quadsim collect`.
#
#   scripts/sweep_gains.sh [OUT_DIR] [more quadsim options...]
#   scripts/sweep_gains.sh results/gains --set simulation.duration=5
#
# Switching gain k1 x disturbance amplitude on case 2 without compensation: the
# sliding mode alone tracks only where k1 dominates the disturbance. The table
# is OUT_DIR/summary.csv (default results/sweep_gains/). `quadsim sweep` does the
# same from one file, in parallel, resumable: configs/sweeps/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
quadsim=${QUADSIM:-$root/build/quadsim}
out=${1:-results/sweep_gains}
(($# > 0)) && shift
mkdir -p "$out"

for k1 in 0.5 1.0 2.0; do
  for amplitude in 0.5 1.3 3.0; do
    # Exit code 3 (diverged) still writes the result: a row, not a failure.
    "$quadsim" "$root/configs/case2.yaml" --quiet --no-trajectory \
      --set controller.compensation=false \
      --set controller.k1="$k1" --set disturbance.all.sines.0.amplitude="$amplitude" \
      "$@" -o "$out/k1_${k1}_amplitude_${amplitude}.h5" || [[ $? -eq 3 ]]
  done
done

"$quadsim" collect "$out" -o "$out/summary.csv"
