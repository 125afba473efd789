#!/usr/bin/env bash
# Fuzzes, with libFuzzer, ASan and UBSan, for SECONDS each (default 60):
#   scenario  the scenario loader (io::load_scenario_string, with --set overrides),
#             seeded from configs/, tests/configs/, tests/bad_configs/ and
#             fuzz/regressions/, with fuzz/scenario.dict;
#   sweep     the sweep-file reader and its plan (sweep::parse_sweep, SweepPlan),
#             seeded from fuzz/regressions_sweep/ and the shipped sweeps, with
#             fuzz/sweep.dict;
#   tune      the tuning-file reader (tune::parse_tune), seeded from
#             fuzz/regressions_tune/ and configs/tune/, with fuzz/tune.dict.
# The targets fuzz side by side, each for SECONDS of wall time (on 2 cores, three
# targets get two thirds of a core each), their outputs printed one after the
# other when all are done.
# Builds fuzz/ with clang into build-fuzz/ (line tables only, -g1: the reports'
# stacks keep their files and lines; the batch kernels of AVX2 and AVX-512F,
# which no reader runs, are left out), and copies every input that breaks a
# target (crash, leak, sanitizer report, timeout, broken property) into its
# regressions folder (fuzz/regressions/, fuzz/regressions_sweep/,
# fuzz/regressions_tune/), where the unit
# tests replay it; the run then exits non-zero.
#
#   scripts/fuzz.sh [SECONDS] [scenario|sweep|tune]...    (default: all three)
#   FUZZ_BUILD_DIR=other scripts/fuzz.sh 600 sweep
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(scenario sweep tune)
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found; libFuzzer needs the Debian packages clang and libclang-rt-dev" >&2
  exit 2
fi

CC=clang CXX=clang++ cmake -S fuzz -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DQUADSIM_WIDE_LANE_KERNELS=OFF >/dev/null

# fuzz NAME EXECUTABLE REGRESSIONS DICTIONARY SEED_FOLDER...: fuzzes one target,
# saves what broke it; non-zero when anything did.
fuzz() {
  local name=$1 executable=$2 regressions=$3 dictionary=$4
  shift 4
  local corpus=$build_dir/corpus_$name        # what the fuzzer learns, kept between runs
  local artifacts=$build_dir/findings_$name/  # what breaks the target, this run
  rm -rf "$artifacts"
  mkdir -p "$corpus" "$artifacts" "$regressions"
  local target_status=0
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$build_dir/$executable" \
    -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
    -dict="$dictionary" -artifact_prefix="$artifacts" -print_final_stats=1 \
    "$corpus" "$regressions" "$@" || target_status=$?
  for finding in "$artifacts"*; do
    [[ -f $finding ]] || continue
    cp "$finding" "$regressions/"
    echo "fuzz: saved $(basename "$finding") in $regressions/; fix the $name reader, keep the file" >&2
    target_status=1
  done
  if ((target_status == 0)); then
    echo "fuzz: ${seconds} s of fuzzing the $name reader found nothing" >&2
  fi
  return "$target_status"
}

executables=()
for target in "${targets[@]}"; do
  case $target in
    scenario) executables+=(fuzz_scenario_yaml) ;;
    sweep) executables+=(fuzz_sweep_file) ;;
    tune) executables+=(fuzz_tune_file) ;;
    *)
      echo "fuzz: unknown target '$target' (scenario, sweep or tune)" >&2
      exit 2 ;;
  esac
done
cmake --build "$build_dir" --target "${executables[@]}" -j "$(nproc)"

pids=()
for target in "${targets[@]}"; do
  case $target in
    scenario)
      fuzz scenario fuzz_scenario_yaml fuzz/regressions fuzz/scenario.dict \
        configs tests/configs tests/bad_configs ;;
    sweep)
      fuzz sweep fuzz_sweep_file fuzz/regressions_sweep fuzz/sweep.dict \
        configs/sweeps tests/sweeps ;;
    tune)
      fuzz tune fuzz_tune_file fuzz/regressions_tune fuzz/tune.dict configs/tune ;;
  esac >"$build_dir/fuzz_$target.log" 2>&1 &
  pids+=($!)
done
status=0
for i in "${!targets[@]}"; do
  wait "${pids[i]}" || status=1
  echo "--- fuzz: ${targets[i]}"
  cat "$build_dir/fuzz_${targets[i]}.log"
done
exit "$status"
