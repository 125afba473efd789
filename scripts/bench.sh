#!/usr/bin/env bash
# Whole-process timings of quadsim (docs/performance.md): for each run, hyperfine times one
# warm-up and then RUNS runs (default 11) of the process itself, started without
# a shell, and reports their median, min and max; one more run under
# /usr/bin/time -v gives the peak RSS. Prints a Markdown table and writes it to
# results/bench.md.
#
#   scripts/bench.sh                 uses build/quadsim
#   RUNS=21 QUADSIM=other/quadsim scripts/bench.sh
#   ROWS='^64 ' scripts/bench.sh     only the rows whose label matches the regex
#   BASELINE=old/quadsim scripts/bench.sh
#                                    each row also times the old binary, in the
#                                    same hyperfine call right after the new one,
#                                    and gives old / new (the before-and-after of
#                                    a change, measured in the same minutes)
#
# Run it on an otherwise idle machine: the trajectory writer compresses on a
# second thread, so other load on the second core shows up in the --every rows.
# Each timed run writes a new result file, as the runs of a sweep do (the old
# one is removed before the run, untimed); one extra row replaces the previous
# run's result instead, as re-running a scenario does, which adds the kernel's
# freeing of the old file.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

quadsim=${QUADSIM:-build/quadsim}
baseline=${BASELINE:-}
runs=${RUNS:-11}
rows=${ROWS:-}
out_dir=$(mktemp -d)
trap 'rm -rf "$out_dir"' EXIT
# Start-up: configs/sweeps/startup_grid.yaml's 20 runs as a shell loop of single
# runs, as scripts/sweep_gains.sh does it.
# The binary is the script's argument ("@quadsim@" in its row, replaced by the
# binary the row times).
startup_loop="bash $out_dir/startup_loop.sh @quadsim@"
cat >"$out_dir/startup_loop.sh" <<EOF
for k1 in 0.5 1.0 1.5 2.0 2.5; do
  for k2 in 0.5 1.0 2.0 4.0; do
    "\$1" configs/case3.yaml --set simulation.duration=1 --set controller.k1=\$k1 \\
      --set controller.k2=\$k2 --no-trajectory -q -o $out_dir/loop.h5
  done
done
EOF
[[ -x $quadsim ]] || { echo "bench: $quadsim not found; run scripts/setup.sh" >&2; exit 2; }
[[ -z $baseline || -x $baseline ]] || { echo "bench: BASELINE=$baseline is not an executable" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "bench: /usr/bin/time is missing (Debian package 'time')" >&2; exit 2; }
command -v hyperfine >/dev/null || { echo "bench: hyperfine is missing (Debian package 'hyperfine')" >&2; exit 2; }

# label | steps | arguments [| mode]; mode "replace" keeps the previous result,
# "bare" passes the arguments alone (no -q -o), "sweep" writes a sweep's folder
# (-q -o, removed before each run), "command" runs the arguments as a command.
cases=(
  "case 3 (sign), --no-trajectory|150000|configs/case3.yaml --no-trajectory"
  "case 4 (tanh), --no-trajectory|150000|configs/case4.yaml --no-trajectory"
  "case 3, --every 10 (default)|150000|configs/case3.yaml --every 10"
  "case 3, --every 10, replacing the last result|150000|configs/case3.yaml --every 10|replace"
  "case 3, --every 1|150000|configs/case3.yaml --every 1"
  "case 3, 150 s, --no-trajectory|1500000|configs/case3.yaml --no-trajectory --set simulation.duration=150"
  "case 3, 1500 s, --no-trajectory|15000000|configs/case3.yaml --no-trajectory --set simulation.duration=1500"
  "case 3, 150 s, --every 10|1500000|configs/case3.yaml --every 10 --set simulation.duration=150"
  "case 3, 0.01 s, --no-trajectory|100|configs/case3.yaml --no-trajectory --set simulation.duration=0.01"
  "case 3, 0.01 s, --every 10|100|configs/case3.yaml --every 10 --set simulation.duration=0.01"
  "validate configs/case3.yaml|0|validate configs/case3.yaml|bare"
  "sweep throughput.yaml -j 1 (100 runs of 15 s)|15000000|sweep configs/sweeps/throughput.yaml --metrics-only -j 1|sweep"
  "20 runs of 1 s: quadsim sweep -j 1|200000|sweep configs/sweeps/startup_grid.yaml --metrics-only -j 1|sweep"
  "20 runs of 1 s: a shell loop of processes|200000|$startup_loop|command"
  "tune bench_case3.yaml -j 1 (cmaes 16 x 10 generations, 176 runs of 3 s)|5280000|tune configs/tune/bench_case3.yaml -j 1|sweep"
  "case 3 + 6 x 256-component flat spectra, --no-trajectory|150000|configs/beyond/spectrum_bench.yaml --no-trajectory"
  "case 3 with sensor noise on all six channels, --no-trajectory|150000|configs/case3.yaml --no-trajectory --set sensors.noise=0.001"
  "case 3 in attitude mode with rotors, --no-trajectory|150000|configs/beyond/helix_attitude.yaml --no-trajectory --set actuators.model=rotors"
)
# Batches (docs/sweeps.md): 64 runs of 15 s each, in batches of the widest lanes
# the CPU runs and, for comparison, with --lanes 1 (every run alone).
gains="sweep configs/sweeps/bench_case3_gains.yaml"
for lanes in "" " --lanes 1"; do
  cases+=(
    "64 runs of case 3's gains, --metrics-only, sweep -j 1$lanes|9600000|$gains --metrics-only -j 1$lanes|sweep"
    "64 runs of case 3's gains, --metrics-only, sweep -j 2$lanes|9600000|$gains --metrics-only -j 2$lanes|sweep"
    "64 seeds of dryden_helix.yaml, --metrics-only, sweep -j 1$lanes|9600000|sweep configs/sweeps/bench_dryden_seeds.yaml --metrics-only -j 1$lanes|sweep"
    "64 runs in attitude mode with rotors, --metrics-only, sweep -j 1$lanes|9600000|sweep configs/sweeps/bench_attitude_rotors.yaml --metrics-only -j 1$lanes|sweep"
    "64 runs of case 3's gains, every 10th step kept, sweep -j 1$lanes|9600000|$gains -j 1$lanes|sweep"
  )
done
# A binary from before batches has no --lanes: its rows stay empty.
has_lanes() { "$1" sweep --help | grep -q -- --lanes; }
lanes_option=false baseline_lanes=false
if has_lanes "$quadsim"; then lanes_option=true; fi
if [[ -n $baseline ]] && has_lanes "$baseline"; then baseline_lanes=true; fi

# The command line of a row for binary $1 (sets command_line and fresh_file).
row_command() {
  command_line="$1 $args -q -o $out_dir/result.h5"
  fresh_file=(--prepare "rm -f $out_dir/result.h5")
  case $mode in
    replace) fresh_file=() ;;
    bare) command_line="$1 $args" fresh_file=() ;;
    command) command_line=${args//@quadsim@/$1} fresh_file=() ;;
    sweep)
      command_line="$1 $args -q -o $out_dir/sweep"
      fresh_file=(--prepare "rm -rf $out_dir/sweep")
      ;;
  esac
}

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
declare -A median_ms
table="| run | median [ms] | min [ms] | max [ms] | per RK4 step [ns] | steps/s | peak RSS [MiB] |"
table_rule="|---|---|---|---|---|---|---|"
if [[ -n $baseline ]]; then
  table+=" baseline median [ms] | baseline / today |"
  table_rule+="---|---|"
fi
table+=$'\n'"$table_rule"
for entry in "${cases[@]}"; do
  IFS='|' read -r label steps args mode <<<"$entry"
  [[ $label =~ $rows ]] || continue
  if [[ $args == *--lanes* && $lanes_option == false ]]; then
    row="| $label | - | - | - | - | - | - |"
    [[ -z $baseline ]] || row+=" - | - |"
    table+=$'\n'"$row"
    echo "$row (no --lanes in $quadsim)" >&2
    continue
  fi
  baseline_command=()
  if [[ -n $baseline && ( $args != *--lanes* || $baseline_lanes == true ) ]]; then
    row_command "$baseline"
    baseline_command=("$command_line")
  fi
  row_command "$quadsim"
  hyperfine --shell=none --style=none --warmup 1 --runs "$runs" "${fresh_file[@]}" \
    --export-csv "$out_dir/times.csv" "$command_line" "${baseline_command[@]}" >/dev/null
  # shellcheck disable=SC2086 # the arguments are word lists on purpose
  /usr/bin/time -v -o "$out_dir/time.txt" $command_line >/dev/null
  rss_kib=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$out_dir/time.txt")
  # times.csv: command,mean,stddev,median,user,system,min,max (seconds); the
  # baseline's on the third line.
  row=$(awk -F, -v steps="$steps" -v label="$label" -v rss="$rss_kib" -v base="$baseline" '
    NR == 2 {
      per_step = steps > 0 ? sprintf("%.0f", $4 * 1e9 / steps) : "-"
      rate = steps > 0 ? sprintf("%.3g", steps / $4) : "-"
      today = $4
      printf "| %s | %.1f | %.1f | %.1f | %s | %s | %.1f |", label, $4 * 1e3, $7 * 1e3,
             $8 * 1e3, per_step, rate, rss / 1024
    }
    NR == 3 { printf " %.1f | %.2f |", $4 * 1e3, $4 / today }
    END { if (base != "" && NR < 3) printf " - | - |" }' "$out_dir/times.csv")
  table+=$'\n'"$row"
  echo "$row" >&2
  median_ms[$label]=$(awk -F, 'NR == 2 {printf "%.3f", $4 * 1e3}' "$out_dir/times.csv")
done

# Row against row: "-" when one of them did not run (ROWS, no --lanes).
ratio() {
  awk -v a="${median_ms[$1]:-}" -v b="${median_ms[$2]:-}" \
    'BEGIN {if (a == "" || b == "") printf "-"; else printf "%.2fx", a / b}'
}
# The cost of a trajectory: --every 10 against --no-trajectory (target 1.25x).
ratios="--every 10 / --no-trajectory: $(ratio "case 3, --every 10 (default)" "case 3 (sign), --no-trajectory") at 15 s, $(ratio "case 3, 150 s, --every 10" "case 3, 150 s, --no-trajectory") at 150 s."
# Start-up: the shell loop against the in-process sweep (target 1.6x).
ratios+=$'\n'"shell loop / quadsim sweep -j 1 (20 runs of 1 s): $(ratio "20 runs of 1 s: a shell loop of processes" "20 runs of 1 s: quadsim sweep -j 1")."
# Batches: --lanes 1 against the widest lanes, row by row.
batch_ratios=""
for entry in "${cases[@]}"; do
  IFS='|' read -r label _ <<<"$entry"
  [[ $label == *" --lanes 1" ]] || continue
  batch_ratios+="${batch_ratios:+; }${label% --lanes 1}: $(ratio "$label" "${label% --lanes 1}")"
done
ratios+=$'\n'"--lanes 1 / batches: $batch_ratios."

machine="$(nproc) cores, $(awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo), $(free -g | awk '/Mem:/ {print $2}') GiB"
against=""
[[ -z $baseline ]] || against=", each row's baseline ($baseline) right after it in the same hyperfine call"
report="Measured $(date -u +%Y-%m-%d) on $machine (load average $load_before before), median of $runs runs after one warm-up, whole process (\`scripts/bench.sh\`$against).

$table

$ratios"
mkdir -p results
echo "$report" | tee results/bench.md
