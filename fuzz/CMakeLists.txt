# The libFuzzer targets for the scenario loader and the sweep file, in a build
# of their own:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz && cmake --build build-fuzz
# scripts/fuzz.sh builds and runs them. quadsim's libraries are compiled here with
# the same sanitizers and coverage, so a finding inside them shows where it is.
cmake_minimum_required(VERSION 3.20)
project(quadsim_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with CC=clang CXX=clang++ "
                      "(this is ${CMAKE_CXX_COMPILER_ID})")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# -fno-sanitize-recover: undefined behaviour aborts, so the fuzzer records it.
set(QUADSIM_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all
                       -fno-omit-frame-pointer)
add_compile_options(-fsanitize=fuzzer-no-link ${QUADSIM_SANITIZERS})
add_link_options(${QUADSIM_SANITIZERS})
set(QUADSIM_BUILD_TESTS OFF CACHE BOOL "The fuzz build needs no tests" FORCE)
add_subdirectory(.. quadsim EXCLUDE_FROM_ALL)

add_executable(fuzz_scenario_yaml fuzz_scenario_yaml.cpp)
target_link_libraries(fuzz_scenario_yaml PRIVATE quadsim::io quadsim_warnings)
target_link_options(fuzz_scenario_yaml PRIVATE -fsanitize=fuzzer)

# The sweep-file reader; its inputs name base scenarios in configs/.
add_executable(fuzz_sweep_file fuzz_sweep_file.cpp)
target_link_libraries(fuzz_sweep_file PRIVATE quadsim::sweep quadsim_warnings)
target_compile_definitions(fuzz_sweep_file PRIVATE QUADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}/..")
target_link_options(fuzz_sweep_file PRIVATE -fsanitize=fuzzer)

# The tuning-file reader (SPEC §14.1); its inputs name base scenarios in configs/.
add_executable(fuzz_tune_file fuzz_tune_file.cpp)
target_link_libraries(fuzz_tune_file PRIVATE quadsim::tune quadsim_warnings)
target_compile_definitions(fuzz_tune_file PRIVATE QUADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}/..")
target_link_options(fuzz_tune_file PRIVATE -fsanitize=fuzzer)
