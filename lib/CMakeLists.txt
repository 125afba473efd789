# Core: model, observer, controller, signals, integrators, simulation loop, metrics.
# Depends on Eigen and fmt only; no YAML or HDF5 types.
add_library(quadsim_core
  core/src/signal.cpp
  core/src/scenario.cpp
  core/src/metrics.cpp
  core/src/closed_loop.cpp
  core/src/exogenous.cpp
  core/src/simulation.cpp
)
add_library(quadsim::core ALIAS quadsim_core)
target_compile_features(quadsim_core PUBLIC cxx_std_20)
target_include_directories(quadsim_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(quadsim_core PUBLIC Eigen3::Eigen fmt::fmt PRIVATE quadsim_warnings)
target_compile_definitions(quadsim_core PUBLIC QUADSIM_VERSION="${PROJECT_VERSION}")

# IO: scenario YAML in and out, HDF5 results, metric tables as text/CSV/JSON,
# golden-table comparison.
add_library(quadsim_io
  io/src/scenario_yaml.cpp
  io/src/result_file.cpp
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
          quadsim_warnings)
target_compile_definitions(quadsim_io PRIVATE ${HDF5_DEFINITIONS})
