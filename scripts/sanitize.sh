#!/usr/bin/env bash
# Builds quadsim and every test with AddressSanitizer and UndefinedBehaviorSanitizer
# into build-asan/ (RelWithDebInfo with line tables only, clang) and runs the ctest suite
# there but the figure, machine-code and install tests, the CLI tests running the sanitized executable. Any report fails
# the run: UBSan halts on the first one, ASan and LeakSanitizer always do.
#
#   scripts/sanitize.sh
#   ASAN_BUILD_DIR=other scripts/sanitize.sh
#   SANITIZE_CC=gcc SANITIZE_CXX=g++ ASAN_BUILD_DIR=build-asan-gcc scripts/sanitize.sh
#
# The compiler is chosen when the build folder is first configured; an existing
# folder keeps the compiler it was made with.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build_dir=${ASAN_BUILD_DIR:-build-asan}
if ! command -v "${SANITIZE_CXX:-clang++}" >/dev/null; then
  echo "sanitize: ${SANITIZE_CXX:-clang++} not found; scripts/setup.sh installs clang and libclang-rt-dev" >&2
  exit 2
fi
sanitizers="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"

# Exported before the build too: test discovery runs the test executables.
export ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0

# Line tables only (-g1): the reports' stacks keep their files and lines, and the
# build takes about a third less time than with full debug information
# (the AVX-512F batch kernel: 35.5 s against 52.3 s).
# clang rather than GCC: the same sanitizers, compiled in a fraction of the
# time. simulation.cpp with -O2 -g1 -fsanitize=address,undefined takes 30 s of
# CPU with clang 14 and 151 s with GCC 12 (70 s at -O1), measured one after the
# other on the same loaded machine; the Release build (scripts/setup.sh) is
# GCC's, and the fuzz build is clang's too.
CC=${SANITIZE_CC:-clang} CXX=${SANITIZE_CXX:-clang++} cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DCMAKE_C_FLAGS="$sanitizers" -DCMAKE_CXX_FLAGS="$sanitizers" \
  -DCMAKE_EXE_LINKER_FLAGS="$sanitizers" -DCMAKE_SHARED_LINKER_FLAGS="$sanitizers" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
# The tests labelled "figures" (plots.*, report.chromium) spend their time in
# matplotlib and Chromium drawing the figures of 15 s runs, about 7 of the suite's
# CPU minutes in Release and several times that with quadsim sanitized; the C++ they
# run (the paper's cases, metrics, sweeps, corrupt results) is covered by the CLI,
# golden, sweep and mutation tests that do run here. The tests labelled "isa"
# (BatchKernels.OnlyTheKernelsUseAvxIn_*) read the machine code of the shipped
# Release binaries with objdump and run none of it: scripts/test.sh runs them.
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" -LE 'figures|isa|install'
