# Core: model, observer, controller, signals, integrators, simulation loop, metrics.
# Depends on Eigen and fmt only; no YAML or HDF5 types.
add_library(quadsim_core
  core/src/signal.cpp
  core/src/spectrum.cpp
  core/src/scenario.cpp
  core/src/metrics.cpp
  core/src/closed_loop.cpp
  core/src/exogenous.cpp
  core/src/simulation.cpp
  core/src/sensor.cpp
  core/src/actuators.cpp
)
add_library(quadsim::core ALIAS quadsim_core)
target_compile_features(quadsim_core PUBLIC cxx_std_20)
target_include_directories(quadsim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>
  $<INSTALL_INTERFACE:include>)
# Warnings are this build's business: an installed target does not carry them.
target_link_libraries(quadsim_core PUBLIC Eigen3::Eigen ${QUADSIM_FMT}
  PRIVATE $<BUILD_INTERFACE:quadsim_warnings>)
target_compile_definitions(quadsim_core PUBLIC QUADSIM_VERSION="${PROJECT_VERSION}")
# The loop never reads errno, and without it sqrt is one instruction with no
# branch to a library call for negative arguments: the same values, bit for bit.
target_compile_options(quadsim_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)

# IO: scenario YAML in and out, HDF5 results, metric tables as text/CSV/JSON,
# golden-table comparison.
add_library(quadsim_io
  io/src/scenario_yaml.cpp
  io/src/scenario_writer.cpp
  io/src/yaml_document.cpp
  io/src/result_writer.cpp
  io/src/spectra_group.cpp
  io/src/result_reader.cpp
  io/src/trajectory_layout.cpp
  io/src/metric_tables.cpp
  io/src/plane_deflate.cpp
  io/src/fletcher32.cpp
  io/src/metrics_format.cpp
  io/src/golden.cpp
)
add_library(quadsim::io ALIAS quadsim_io)
target_compile_features(quadsim_io PUBLIC cxx_std_20)
target_include_directories(quadsim_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/io/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(quadsim_io PRIVATE ${HDF5_INCLUDE_DIRS})
if(QUADSIM_STATIC_DEPENDENCIES)
  # The yaml-cpp headers come with the static archive's package.
  target_include_directories(quadsim_io PRIVATE $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
endif()
target_link_libraries(quadsim_io
  PUBLIC quadsim::core
  PRIVATE ${QUADSIM_YAML_CPP} ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES} ZLIB::ZLIB Threads::Threads
          $<BUILD_INTERFACE:quadsim_warnings>)
target_compile_definitions(quadsim_io PRIVATE ${HDF5_DEFINITIONS})

# Sweep: parameter sweeps over scenarios — the sweep file, its
# expansion into runs, the thread pool that runs them, the aggregate table
# (CSV and HDF5), the manifest, and collecting shards.
add_library(quadsim_sweep
  sweep/src/sweep_file.cpp
  sweep/src/yaml_text.cpp
  sweep/src/plan.cpp
  sweep/src/summary.cpp
  sweep/src/statistics.cpp
  sweep/src/manifest.cpp
  sweep/src/runner.cpp
  sweep/src/collect.cpp
)
add_library(quadsim::sweep ALIAS quadsim_sweep)
target_compile_features(quadsim_sweep PUBLIC cxx_std_20)
target_include_directories(quadsim_sweep PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sweep/include>
  $<INSTALL_INTERFACE:include>)
# yaml-cpp as quadsim_io links it (the static archive with QUADSIM_STATIC_DEPENDENCIES).
if(NOT DEFINED QUADSIM_YAML_CPP)
  set(QUADSIM_YAML_CPP yaml-cpp)
endif()
target_include_directories(quadsim_sweep PRIVATE ${HDF5_INCLUDE_DIRS}
  $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
find_package(Threads REQUIRED)
# Boost.Math's Student's t for the confidence intervals (header-only).
find_package(Boost 1.74 REQUIRED CONFIG)
target_link_libraries(quadsim_sweep
  PUBLIC quadsim::io quadsim::core
  PRIVATE ${QUADSIM_YAML_CPP} ${HDF5_C_LIBRARIES} Threads::Threads Boost::headers quadsim_warnings)
target_compile_definitions(quadsim_sweep PRIVATE ${HDF5_DEFINITIONS})
