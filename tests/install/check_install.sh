#!/usr/bin/env bash
# Installs quadsim into a temporary prefix, builds examples/ (the copy installed
# under share/quadsim/examples) against that prefix alone, runs both examples and
# the installed CLI, and checks their numbers against the golden tables.
#
#   check_install.sh BUILD_DIR SOURCE_DIR [CMAKE_ARG]...
#
# The CMAKE_ARGs configure the examples (compiler, flags, build type) as the
# build that made the archives: a sanitized libquadsim_io.a needs a sanitized link.
set -euo pipefail
build_dir=$(cd "$1" && pwd) source_dir=$(cd "$2" && pwd)
shift 2
golden=$source_dir/tests/golden

work=$(mktemp -d /tmp/quadsim-install-test.XXXXXX)  # outside the source and build trees
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
fail() { echo "check_install: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$prefix" >/dev/null
for file in bin/quadsim include/quadsim/core/simulation.hpp include/quadsim/io/result_file.hpp \
            include/quadsim/io/scenario_yaml.hpp lib/cmake/quadsim/quadsimConfig.cmake \
            lib/cmake/quadsim/quadsimConfigVersion.cmake share/quadsim/configs/case3.yaml \
            share/quadsim/configs/sweeps/throughput.yaml share/quadsim/slurm/sweep.sbatch \
            share/quadsim/examples/CMakeLists.txt; do
  [[ -e $prefix/$file ]] || fail "$file was not installed"
done
for archive in core scenario results; do
  [[ -e $prefix/lib/libquadsim_$archive.a ]] || fail "lib/libquadsim_$archive.a was not installed"
done
[[ ! -e $prefix/include/quadsim/io/plane_deflate.hpp ]] || fail "an internal header was installed"
[[ ! -e $prefix/include/quadsim/sweep ]] || fail "quadsim::sweep's headers were installed"
if grep -rlF -e "$source_dir" -e "$build_dir" "$prefix/include" "$prefix/lib/cmake"; then
  fail "the installed files above name the source or build tree"
fi

# 0.x: find_package(quadsim 0.1) accepts 0.1.z, and a request for 0.2 is refused.
echo 'include(${FILE})
message("${PACKAGE_VERSION_COMPATIBLE}")' >"$work/version.cmake"
compatible() {
  cmake -DPACKAGE_FIND_VERSION="$1" -DPACKAGE_FIND_VERSION_MAJOR="${1%%.*}" \
    -DPACKAGE_FIND_VERSION_MINOR="${1#*.}" -DFILE="$prefix/lib/cmake/quadsim/quadsimConfigVersion.cmake" \
    -P "$work/version.cmake" 2>&1
}
[[ $(compatible 0.1) == TRUE && $(compatible 0.2) == FALSE ]] ||
  fail "quadsimConfigVersion.cmake: 0.1 compatible '$(compatible 0.1)', 0.2 '$(compatible 0.2)'"

# The examples find quadsim through CMAKE_PREFIX_PATH only: no quadsim_DIR from the
# environment, no package registry that could point into a build tree.
env -u quadsim_DIR -u CMAKE_PREFIX_PATH cmake -S "$prefix/share/quadsim/examples" -B "$work/examples" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "$@" >/dev/null
found=$(sed -n 's/^quadsim_DIR:PATH=//p' "$work/examples/CMakeCache.txt")
[[ $found == "$prefix/lib/cmake/quadsim" ]] || fail "find_package(quadsim) found '$found'"
cmake --build "$work/examples" -j 2 >/dev/null
if grep -F -e "$source_dir" -e "$build_dir" "$work/examples/compile_commands.json"; then
  fail "the examples were compiled with the source or build tree's headers"
fi

# quadsim::scenario on its own: a program that reads a scenario links neither
# HDF5 nor quadsim::results; and quadsim::io is both libraries.
mkdir -p "$work/scenario_only"
cat >"$work/scenario_only/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.20)
project(scenario_only LANGUAGES CXX)
find_package(quadsim 0.1 REQUIRED)
get_target_property(io_links quadsim::io INTERFACE_LINK_LIBRARIES)
if(NOT io_links STREQUAL "quadsim::scenario;quadsim::results")
  message(FATAL_ERROR "quadsim::io links '${io_links}'")
endif()
add_executable(scenario_only main.cpp)
target_link_libraries(scenario_only PRIVATE quadsim::scenario)
EOF
cat >"$work/scenario_only/main.cpp" <<'EOF'
#include <cstdio>
#include <quadsim/io/scenario_yaml.hpp>
int main(int, char** argv) {
  const quadsim::Scenario scenario = quadsim::io::load_scenario_file(argv[1]);
  std::printf("%s %g\n", scenario.name.c_str(), scenario.simulation.duration);
}
EOF
env -u quadsim_DIR -u CMAKE_PREFIX_PATH cmake -S "$work/scenario_only" -B "$work/scenario_only/build" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "$@" >/dev/null ||
  fail "a program linking quadsim::scenario alone does not configure"
cmake --build "$work/scenario_only/build" >/dev/null || fail "quadsim::scenario alone does not link"
loaded=$("$work/scenario_only/build/scenario_only" "$prefix/share/quadsim/configs/case3.yaml")
[[ $loaded == "case3 15" ]] || fail "quadsim::scenario alone read case 3 as '$loaded'"
if nm "$work/scenario_only/build/scenario_only" | grep -q H5open; then
  fail "a program linking quadsim::scenario alone holds HDF5"
fi

cd "$work"
# Example 1: case 2 built in code. Its ISE of z with the paper's gains is the
# golden table's within SPEC §6's agreement (1e-4 relative for ISE).
"$work/examples/case2_gain" | tee case2_gain.txt
field() { sed -n "s/^$1: .*$2 = \([^ ,]*\).*/\1/p" case2_gain.txt; }
ise=$(field "case 2" ISE_z) ise_k2=$(field "case 2, k2.z = 4" ISE_z)
max_abs=$(field "case 2" "max |e_z|")
samples=$(sed -n 's/^case 2: .* over \([0-9]*\) samples$/\1/p' case2_gain.txt)
golden_ise=$(awk -F, '$1 == "tracking" && $2 == "z" && $3 == "ISE" {print $4}' "$golden/case2.csv")
golden_max=$(awk -F, '$1 == "tracking" && $2 == "z" && $3 == "max_abs" {print $4}' "$golden/case2.csv")
awk -v got="$ise" -v want="$golden_ise" 'BEGIN {
  d = got - want; if (d < 0) d = -d; exit !(d <= 1e-4 * want) }' ||
  fail "case 2 ISE_z = $ise, golden $golden_ise: beyond 1e-4 relative"
# The recorder saw every 10th of the 150000 steps and the last: k = 0, 10, ..., 150000.
[[ $samples == 15001 ]] || fail "the recorder saw '$samples' samples, expected 15001"
# Its max over the stored samples is the full-rate max at 6 digits or below it.
awk -v got="$max_abs" -v full="$golden_max" 'BEGIN { exit !(got > 0 && got <= full * (1 + 1e-5)) }' ||
  fail "max |e_z| over the stored samples $max_abs, full rate $golden_max"
awk -v a="$ise_k2" -v b="$ise" 'BEGIN { exit !(a < 0.9 * b) }' ||
  fail "k2.z = 4 gave ISE_z = $ise_k2, not below case 2's $ise"
echo "check_install: case 2 ISE_z = $ise, golden $golden_ise"

# Example 2 and the installed CLI, on the installed configs.
"$work/examples/yaml_to_hdf5" "$prefix/share/quadsim/configs/case3.yaml" case3.h5 >case3.txt
head -1 case3.txt
"$prefix/bin/quadsim" check case3.h5 "$golden/case3.csv"
"$prefix/bin/quadsim" --version | grep -q "0\.1" || fail "quadsim --version: $("$prefix/bin/quadsim" --version)"
"$prefix/bin/quadsim" "$prefix/share/quadsim/configs/case1.yaml" --quiet --no-trajectory -o case1.h5
"$prefix/bin/quadsim" check case1.h5 "$golden/case1.csv"

# Example 3: case 3 with k1 = 0.5 ... 4 in batches on the widest lane path. Eight
# lanes, all completed (exit 0); the k1 = 1 lane is case 3 itself, so its ISE_z is
# the golden table's within SPEC §6's agreement (1e-4 relative for ISE).
"$work/examples/batch_k1_grid" "$prefix/share/quadsim/configs/case3.yaml" | tee batch_k1_grid.txt
[[ $(grep -c '^k1 = ' batch_k1_grid.txt) == 8 ]] || fail "batch_k1_grid printed $(grep -c '^k1 = ' batch_k1_grid.txt) lanes, not 8"
grid_ise=$(sed -n 's/^k1 = 1\.0: ISE_z = \([^ ]*\) .*/\1/p' batch_k1_grid.txt)
golden_ise3=$(awk -F, '$1 == "tracking" && $2 == "z" && $3 == "ISE" {print $4}' "$golden/case3.csv")
awk -v got="$grid_ise" -v want="$golden_ise3" 'BEGIN {
  d = got - want; if (d < 0) d = -d; exit !(got != "" && d <= 1e-4 * want) }' ||
  fail "batch_k1_grid's k1 = 1 lane has ISE_z = '$grid_ise', golden $golden_ise3: beyond 1e-4 relative"
# An installed sweep finds its base scenario (../case2.yaml) beside it: 2 of its 100 runs.
"$prefix/bin/quadsim" sweep "$prefix/share/quadsim/configs/sweeps/throughput.yaml" \
  --shard 0/50 --metrics-only -j 1 -o sweep >sweep.log 2>&1 || { cat sweep.log; fail "sweep failed"; }
echo "check_install: ok"
