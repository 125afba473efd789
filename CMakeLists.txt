cmake_minimum_required(VERSION 3.20)
project(quadsim VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QUADSIM_BUILD_TESTS "Build the unit and regression tests" ON)
option(QUADSIM_BUILD_BENCHMARKS "Build the Google Benchmark harness" OFF)
# Debian's shared HDF5 drags in libcurl, OpenSSL, Kerberos and ~25 more libraries
# (for its S3 driver), which costs ~10 ms at every process start; a sweep starts
# thousands. The static archives, linked with --as-needed, bring in none of them.
option(QUADSIM_STATIC_DEPENDENCIES "Link HDF5 and yaml-cpp statically" ON)
# A static PIE starts with no dynamic loader: it maps no shared libraries and
# relocates nothing, ~3 M instructions less per process (docs/performance.md,
# "Start-up"). But the core links SLEEF (docs/design.md, "Elementary
# functions"), which Debian ships as a shared library only, so build/quadsim is
# a dynamic PIE by default, with HDF5 and yaml-cpp static and fmt header-only
# (Debian ships no libfmt.a). quadsim-tune, which runs `quadsim tune`
# (apps/quadsim/tune_forward.cpp), also links pagmo2, TBB and
# Boost.Serialization, shared only too; they stay out of build/quadsim, whose
# every start they would cost ~21 M instructions (docs/tuning.md). The
# sanitizers' runtimes need the dynamic loader (scripts/sanitize.sh).
option(QUADSIM_STATIC_EXECUTABLE "Link build/quadsim as a static executable (needs a static SLEEF)" OFF)
if(QUADSIM_STATIC_EXECUTABLE AND NOT QUADSIM_STATIC_DEPENDENCIES)
  message(FATAL_ERROR "QUADSIM_STATIC_EXECUTABLE needs QUADSIM_STATIC_DEPENDENCIES")
endif()

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The quadsim executable lands at build/quadsim, as README and scripts expect.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
# pagmo2's algorithms for `quadsim tune` (lib/tune, linked into quadsim-tune);
# it brings Eigen's include path and Boost.Serialization, and its shared
# library loads TBB.
find_package(pagmo REQUIRED)
if(QUADSIM_STATIC_DEPENDENCIES)
  set(QUADSIM_FMT fmt::fmt-header-only)
else()
  set(QUADSIM_FMT fmt::fmt)
endif()
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
if(QUADSIM_STATIC_DEPENDENCIES)
  set(HDF5_USE_STATIC_LIBRARIES ON)
endif()
find_package(HDF5 REQUIRED COMPONENTS C CXX)
if(QUADSIM_STATIC_DEPENDENCIES)
  find_library(QUADSIM_YAML_CPP_STATIC NAMES libyaml-cpp.a REQUIRED)
  set(QUADSIM_YAML_CPP ${QUADSIM_YAML_CPP_STATIC})
  add_link_options(LINKER:--as-needed)
else()
  set(QUADSIM_YAML_CPP yaml-cpp)
endif()
if(QUADSIM_STATIC_EXECUTABLE)
  # HDF5's link interface names shared libraries: libcurl and libcrypto for its
  # S3 driver, which the static archive leaves unreferenced (--as-needed dropped
  # them before), and libsz/libz, whose archives are used instead (libsz.a
  # needs libaec.a).
  find_library(QUADSIM_ZLIB_STATIC NAMES libz.a REQUIRED)
  set_target_properties(ZLIB::ZLIB PROPERTIES IMPORTED_LOCATION ${QUADSIM_ZLIB_STATIC}
    IMPORTED_LOCATION_RELEASE ${QUADSIM_ZLIB_STATIC} IMPORTED_LOCATION_DEBUG ${QUADSIM_ZLIB_STATIC})
  find_library(QUADSIM_SZIP_STATIC NAMES libsz.a REQUIRED)
  find_library(QUADSIM_AEC_STATIC NAMES libaec.a REQUIRED)
  foreach(hdf5_list HDF5_LIBRARIES HDF5_C_LIBRARIES HDF5_CXX_LIBRARIES)
    list(FILTER ${hdf5_list} EXCLUDE REGEX "/lib(curl|crypto|ssl)[.]so$")
    list(TRANSFORM ${hdf5_list} REPLACE ".*/libsz[.]so$" "${QUADSIM_SZIP_STATIC};${QUADSIM_AEC_STATIC}")
    list(TRANSFORM ${hdf5_list} REPLACE ".*/libz[.]so$" "${QUADSIM_ZLIB_STATIC}")
    list(TRANSFORM ${hdf5_list} REPLACE ".*/libm[.]so$" "m")
  endforeach()
  # Smaller text, and fewer of its pages to fault in at start-up.
  add_compile_options(-ffunction-sections -fdata-sections)
endif()

# Warnings through an interface target rather than global flags.
add_library(quadsim_warnings INTERFACE)
target_compile_options(quadsim_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

add_subdirectory(lib)
add_subdirectory(apps)
if(QUADSIM_STATIC_EXECUTABLE)
  # A static PIE, not -static: GCC links a non-PIE static executable without
  # --eh-frame-hdr and with crtbeginT.o, which registers .eh_frame, so the first
  # exception (an error, or CLI11's --version) sorted every FDE: +30 M
  # instructions. The PIE's start-up relocations cost ~20 page faults instead.
  # HDF5's plugin loader (H5PL, dlopen) is never reached: the datasets use only
  # the built-in shuffle and deflate filters.
  # pack-relative-relocs (DT_RELR, applied by glibc >= 2.36's static-PIE start)
  # packs the ~6,200 relative relocations into 1.5 KiB instead of 150 KiB of
  # .rela.dyn, which every start reads.
  target_link_options(quadsim PRIVATE -static-pie LINKER:--gc-sections
                      LINKER:-z,pack-relative-relocs)
endif()

# Install rules, the CMake package and the Debian packages; by default only when
# quadsim is not a subdirectory of another project (as in fuzz/).
string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" QUADSIM_IS_TOP_LEVEL)
option(QUADSIM_INSTALL "Install rules, find_package(quadsim) and CPack" ${QUADSIM_IS_TOP_LEVEL})
if(QUADSIM_INSTALL)
  include(cmake/install.cmake)
endif()

if(QUADSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
