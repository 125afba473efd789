#!/usr/bin/env bash
# Whole-process timings of quadsim (issue 3): for each run, one warm-up and then
# RUNS timed runs (default 7); prints the median, min and max wall time, the time
# per step and the peak RSS (from /usr/bin/time -v) as a Markdown table, and
# writes the same table to results/bench.md.
#
#   scripts/bench.sh                 uses build/quadsim
#   RUNS=11 QUADSIM=other/quadsim scripts/bench.sh
#
# Run it on an otherwise idle machine: the trajectory writer compresses on a
# second thread, so other load on the second core shows up in the --every rows.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

quadsim=${QUADSIM:-build/quadsim}
runs=${RUNS:-7}
out_dir=$(mktemp -d)
trap 'rm -rf "$out_dir"' EXIT
[[ -x $quadsim ]] || { echo "bench: $quadsim not found; run scripts/setup.sh" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "bench: /usr/bin/time is missing (Debian package 'time')" >&2; exit 2; }

# label | steps | arguments
cases=(
  "case 3 (sign), --no-trajectory|150000|configs/case3.yaml --no-trajectory"
  "case 4 (tanh), --no-trajectory|150000|configs/case4.yaml --no-trajectory"
  "case 3, --every 10 (default)|150000|configs/case3.yaml --every 10"
  "case 3, --every 1|150000|configs/case3.yaml --every 1"
  "case 3, 150 s, --no-trajectory|1500000|configs/case3.yaml --no-trajectory --set simulation.duration=150"
  "case 3, 1500 s, --no-trajectory|15000000|configs/case3.yaml --no-trajectory --set simulation.duration=1500"
  "case 3, 150 s, --every 10|1500000|configs/case3.yaml --every 10 --set simulation.duration=150"
)

# Prints "wall_ns peak_rss_kib" for one run.
time_once() {
  local start end
  start=$(date +%s%N)
  # shellcheck disable=SC2086 # the arguments are word lists on purpose
  /usr/bin/time -v -o "$out_dir/time.txt" "$quadsim" $1 -q -o "$out_dir/result.h5"
  end=$(date +%s%N)
  echo "$((end - start)) $(awk -F': ' '/Maximum resident set size/ {print $2}' "$out_dir/time.txt")"
}

table="| run | median [ms] | min [ms] | max [ms] | per RK4 step [ns] | steps/s | peak RSS [MiB] |
|---|---|---|---|---|---|---|"
for entry in "${cases[@]}"; do
  IFS='|' read -r label steps args <<<"$entry"
  time_once "$args" >/dev/null  # warm-up: page cache, CPU frequency
  : >"$out_dir/samples"
  for ((i = 0; i < runs; i++)); do time_once "$args" >>"$out_dir/samples"; done
  row=$(sort -n "$out_dir/samples" | awk -v steps="$steps" -v label="$label" '
    { wall[NR] = $1; if ($2 > rss) rss = $2 }
    END {
      median = (NR % 2) ? wall[(NR + 1) / 2] : (wall[NR / 2] + wall[NR / 2 + 1]) / 2
      printf "| %s | %.1f | %.1f | %.1f | %.0f | %.3g | %.1f |", label, median / 1e6,
             wall[1] / 1e6, wall[NR] / 1e6, median / steps, steps / (median / 1e9), rss / 1024
    }')
  table+=$'\n'"$row"
  echo "$row" >&2
done

machine="$(nproc) cores, $(awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo), $(free -g | awk '/Mem:/ {print $2}') GiB"
report="Measured $(date -u +%Y-%m-%d) on $machine, $runs runs after one warm-up, whole process (\`scripts/bench.sh\`).

$table"
mkdir -p results
echo "$report" | tee results/bench.md
