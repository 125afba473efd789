# quadsim_library(NAME SOURCE...): the static library quadsim_NAME, also
# quadsim::NAME, in C++20, with the public headers of NAME/include.
function(quadsim_library name)
  add_library(quadsim_${name} ${ARGN})
  add_library(quadsim::${name} ALIAS quadsim_${name})
  target_compile_features(quadsim_${name} PUBLIC cxx_std_20)
  target_include_directories(quadsim_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:include>)
endfunction()

# The batch loop once per instruction set, chosen at run time (batch.cpp): SSE2
# (x86-64's baseline, 2 lanes) in every build, AVX2 (4) and AVX-512F (8) on
# x86-64. No -mfma: with -ffp-contract=off every path computes the same bits.
# They are the longest translation units: listed first, so that a parallel build
# starts them first and does not end on one of them alone.
option(QUADSIM_WIDE_LANE_KERNELS
  "The AVX2 and AVX-512F batch kernels on x86-64 (the fuzz build runs no batch: scripts/fuzz.sh leaves them out)" ON)
set(QUADSIM_LANE_KERNEL_SOURCES core/src/batch_lanes_2.cpp)
if(QUADSIM_WIDE_LANE_KERNELS AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(quadsim_wide_lane_kernels ON)
  set(QUADSIM_LANE_KERNEL_SOURCES core/src/batch_lanes_8.cpp core/src/batch_lanes_4.cpp
    ${QUADSIM_LANE_KERNEL_SOURCES})
endif()

# Core: model, observer, controller, signals, integrators, simulation loop, metrics.
# Depends on Eigen, fmt and SLEEF only; no YAML or HDF5 types.
quadsim_library(core
  ${QUADSIM_LANE_KERNEL_SOURCES}
  core/src/signal.cpp
  core/src/spectrum.cpp
  core/src/scenario.cpp
  core/src/metrics.cpp
  core/src/closed_loop.cpp
  core/src/exogenous.cpp
  core/src/simulation.cpp
  core/src/sensor.cpp
  core/src/actuators.cpp
  core/src/batch.cpp
)
# Warnings are this build's business: an installed target does not carry them.
target_link_libraries(quadsim_core PUBLIC Eigen3::Eigen ${QUADSIM_FMT}
  PRIVATE $<BUILD_INTERFACE:quadsim_warnings>)
target_compile_definitions(quadsim_core PUBLIC QUADSIM_VERSION="${PROJECT_VERSION}")
# The loop never reads errno, and without it sqrt is one instruction with no
# branch to a library call for negative arguments: the same values, bit for bit.
target_compile_options(quadsim_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
# The loop's bits must not depend on the instruction set (docs/design.md,
# "Elementary functions"): no a b + c contracted into an FMA, in the core and in
# whatever compiles its inline headers.
target_compile_options(quadsim_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
if(quadsim_wide_lane_kernels)
  # The kernels use no Eigen type (their states are lanes); Eigen's check that
  # refuses AVX-512F without FMA is for its own packets, which they do not build.
  set_source_files_properties(core/src/batch_lanes_4.cpp PROPERTIES COMPILE_OPTIONS -mavx2
    COMPILE_DEFINITIONS EIGEN_DONT_VECTORIZE)
  # Scheduled for Zen 3's pipelines (-mtune changes no operation, only their
  # order and registers): with GCC 12's generic tuning the stage kept fewer of
  # its values in registers, and the case-3 grid ran 1 to 3.5 % slower
  # (docs/performance.md, "Batches").
  set_source_files_properties(core/src/batch_lanes_8.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mtune=znver3" COMPILE_DEFINITIONS EIGEN_DONT_VECTORIZE)
  target_compile_definitions(quadsim_core PRIVATE QUADSIM_LANE_KERNELS_X86)
endif()
# SLEEF's deterministic elementary functions (elementary.hpp); Debian ships it
# as a shared library only.
find_path(QUADSIM_SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(QUADSIM_SLEEF_LIBRARY sleef REQUIRED)
target_include_directories(quadsim_core SYSTEM PUBLIC $<BUILD_INTERFACE:${QUADSIM_SLEEF_INCLUDE_DIR}>)
target_link_libraries(quadsim_core PUBLIC $<BUILD_INTERFACE:${QUADSIM_SLEEF_LIBRARY}>
  $<INSTALL_INTERFACE:sleef>)

# Scenario: YAML in, bounded and strict (SPEC §10), the schema, the --set
# overrides, and the resolved scenario written back as YAML (yaml-cpp).
quadsim_library(scenario
  scenario/src/scenario_yaml.cpp
  scenario/src/scenario_writer.cpp
  scenario/src/yaml_document.cpp
)
if(QUADSIM_STATIC_DEPENDENCIES)
  # The yaml-cpp headers come with the static archive's package.
  target_include_directories(quadsim_scenario PRIVATE
    $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
endif()
target_link_libraries(quadsim_scenario
  PUBLIC quadsim::core
  PRIVATE ${QUADSIM_YAML_CPP} $<BUILD_INTERFACE:quadsim_warnings>)

# Results: HDF5 out and in (SPEC §9), the trajectory layout, the chunk encoder
# and its checksums, the metric tables as text/CSV/JSON, golden-table comparison.
quadsim_library(results
  results/src/result_writer.cpp
  results/src/spectra_group.cpp
  results/src/result_reader.cpp
  results/src/trajectory_layout.cpp
  results/src/metric_tables.cpp
  results/src/plane_deflate.cpp
  results/src/fletcher32.cpp
  results/src/metrics_format.cpp
  results/src/golden.cpp
)
target_include_directories(quadsim_results PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(quadsim_results
  PUBLIC quadsim::core
  PRIVATE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} ZLIB::ZLIB Threads::Threads
          $<BUILD_INTERFACE:quadsim_warnings>)
target_compile_definitions(quadsim_results PRIVATE ${HDF5_DEFINITIONS})

# quadsim::io, both of them: what programs written before the split link.
add_library(quadsim_io INTERFACE)
add_library(quadsim::io ALIAS quadsim_io)
target_link_libraries(quadsim_io INTERFACE quadsim::scenario quadsim::results)

# Sweep: parameter sweeps over scenarios — the sweep file, its
# expansion into runs, the thread pool that runs them, the aggregate table
# (CSV and HDF5), the manifest, and collecting shards.
quadsim_library(sweep
  sweep/src/sweep_file.cpp
  sweep/src/yaml_reader.cpp
  sweep/src/yaml_text.cpp
  sweep/src/plan.cpp
  sweep/src/summary.cpp
  sweep/src/statistics.cpp
  sweep/src/manifest.cpp
  sweep/src/manifest_header.cpp
  sweep/src/runner.cpp
  sweep/src/collect.cpp
)
# yaml-cpp as quadsim_scenario links it (the static archive with QUADSIM_STATIC_DEPENDENCIES).
if(NOT DEFINED QUADSIM_YAML_CPP)
  set(QUADSIM_YAML_CPP yaml-cpp)
endif()
target_include_directories(quadsim_sweep PRIVATE ${HDF5_INCLUDE_DIRS}
  $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
find_package(Threads REQUIRED)
# Boost.Math's Student's t for the confidence intervals (header-only).
find_package(Boost 1.74 REQUIRED CONFIG)
target_link_libraries(quadsim_sweep
  PUBLIC quadsim::scenario quadsim::results quadsim::core
  PRIVATE ${QUADSIM_YAML_CPP} ${HDF5_C_LIBRARIES} Threads::Threads Boost::headers quadsim_warnings)
target_compile_definitions(quadsim_sweep PRIVATE ${HDF5_DEFINITIONS})

# Tune: `quadsim tune` (SPEC §14) — the tuning file, pagmo2's algorithms over the
# unit cube of the parameters, candidates evaluated through the sweep runner,
# the tuning folder. Like quadsim::sweep, it stays inside the CLI.
quadsim_library(tune
  tune/src/tune_file.cpp
  tune/src/ranking.cpp
  tune/src/output.cpp
  tune/src/search.cpp
)
target_include_directories(quadsim_tune PRIVATE
  $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(quadsim_tune
  PUBLIC quadsim::sweep
  PRIVATE Pagmo::pagmo ${QUADSIM_YAML_CPP} quadsim_warnings)
# libpagmo.so, built without AddressSanitizer, allocates its Eigen matrices with
# malloc (Eigen trusts glibc's 16-byte alignment); under ASan Eigen stops
# trusting it, and pagmo's inline destructors compiled here would free those
# matrices as Eigen's own aligned blocks. Only search.cpp includes pagmo (and
# Eigen's dynamic matrices); it trusts malloc as the library does.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  target_compile_definitions(quadsim_tune PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
