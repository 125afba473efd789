#!/usr/bin/env bash
# Fuzzes the scenario loader (io::load_scenario_string, with --set overrides) with
# libFuzzer, ASan and UBSan for SECONDS (default 60). Builds fuzz/ with clang into
# build-fuzz/, seeds from configs/, tests/configs/, tests/bad_configs/ and
# fuzz/regressions/, and copies every input that breaks the loader (crash, leak,
# sanitizer report, timeout, broken property) into fuzz/regressions/, where the
# unit tests replay it; the run then exits non-zero.
#
#   scripts/fuzz.sh [SECONDS]
#   FUZZ_BUILD_DIR=other scripts/fuzz.sh 600
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${1:-60}
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found; libFuzzer needs the Debian packages clang and libclang-rt-dev" >&2
  exit 2
fi

CC=clang CXX=clang++ cmake -S fuzz -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" --target fuzz_scenario_yaml -j "$(nproc)"

corpus=$build_dir/corpus          # what the fuzzer learns, kept between runs
artifacts=$build_dir/findings/    # what breaks the loader, this run
rm -rf "$artifacts"
mkdir -p "$corpus" "$artifacts" fuzz/regressions

status=0
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$build_dir/fuzz_scenario_yaml" \
  -max_total_time="$seconds" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
  -dict=fuzz/scenario.dict -artifact_prefix="$artifacts" -print_final_stats=1 \
  "$corpus" fuzz/regressions configs tests/configs tests/bad_configs || status=$?

for finding in "$artifacts"*; do
  [[ -f $finding ]] || continue
  cp "$finding" fuzz/regressions/
  echo "fuzz: saved $(basename "$finding") in fuzz/regressions/; fix the loader, keep the file" >&2
  status=1
done
if ((status == 0)); then echo "fuzz: ${seconds} s of fuzzing found nothing" >&2; fi
exit "$status"
