#!/usr/bin/env bash
# scripts/sweep_gains.sh through GNU parallel: the same runs, files and table,
# JOBS at a time (default: every core).
#
#   scripts/sweep_parallel.sh [OUT_DIR] [more quadsim options...]
#   JOBS=2 scripts/sweep_parallel.sh results/gains --set simulation.duration=5
#
# GNU parallel is Debian's `parallel` (scripts/setup.sh installs it); installed
# here when missing and running as root. The table is OUT_DIR/summary.csv.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
quadsim=${QUADSIM:-$root/build/quadsim}
config=$root/configs/case2.yaml
out=${1:-results/sweep_gains}
(($# > 0)) && shift
mkdir -p "$out"

if ! command -v parallel >/dev/null; then
  if [[ $(id -u) -ne 0 ]]; then
    echo "sweep_parallel: GNU parallel is missing: sudo apt-get install parallel" >&2
    exit 2
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends parallel >&2
fi

# run_one K1 AMPLITUDE [quadsim options...]; exit code 3 (diverged) is a row.
run_one() {
  local k1=$1 amplitude=$2
  shift 2
  "$quadsim" "$config" --quiet --no-trajectory \
    --set controller.compensation=false \
    --set controller.k1="$k1" --set disturbance.all.sines.0.amplitude="$amplitude" \
    "$@" -o "$out/k1_${k1}_amplitude_${amplitude}.h5" || [[ $? -eq 3 ]]
}
export -f run_one
export quadsim config out

PARALLEL_SHELL=bash parallel --will-cite --jobs "${JOBS:-$(nproc)}" --halt now,fail=1 \
  run_one '{1}' '{2}' "$@" ::: 0.5 1.0 2.0 ::: 0.5 1.3 3.0

"$quadsim" collect "$out" -o "$out/summary.csv"
