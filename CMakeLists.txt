cmake_minimum_required(VERSION 3.20)
project(quadsim VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUADSIM_BUILD_TESTS "Build the unit and regression tests" ON)
option(QUADSIM_BUILD_BENCHMARKS "Build the Google Benchmark harness" OFF)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The quadsim executable lands at build/quadsim, as README and scripts expect.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)

# Warnings through an interface target rather than global flags.
add_library(quadsim_warnings INTERFACE)
target_compile_options(quadsim_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

add_subdirectory(lib)
add_subdirectory(apps)

if(QUADSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
