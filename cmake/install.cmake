# Installation, the CMake package and the Debian packages.
#
#   cmake --install build --prefix P      P/bin/quadsim, P/share/quadsim/{configs,slurm},
#                                         the headers, archives, CMake package, examples
#   cmake --build build --target package  build/quadsim_<version>_<arch>.deb (the CLI
#                                         and configs) and quadsim-dev_... (the library)
#
# The library API is quadsim::core, quadsim::scenario and quadsim::results
# (quadsim::io: both). quadsim_sweep stays inside the CLI: its interface is the
# sweep file and `quadsim sweep`, and its headers (run plans, the thread pool,
# shard folders) are machinery that will keep changing.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(QUADSIM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/quadsim)

# Two components, one Debian package each: `runtime` is what a cluster node needs,
# `development` what a program built against the library needs.
install(TARGETS quadsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/quadsim/configs COMPONENT runtime)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/slurm/sweep.sbatch
  DESTINATION ${CMAKE_INSTALL_DATADIR}/quadsim/slurm COMPONENT runtime)

# quadsim::io is an interface target: quadsim::scenario and quadsim::results.
foreach(library core scenario results io)
  set_target_properties(quadsim_${library} PROPERTIES EXPORT_NAME ${library})
endforeach()
install(TARGETS quadsim_core quadsim_scenario quadsim_results quadsim_io EXPORT quadsimTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
# Every core and scenario header is API; scenario's and results' both go to
# include/quadsim/io/. Of results', the chunk encoder is the writer's detail.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/core/include/ ${PROJECT_SOURCE_DIR}/lib/scenario/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/results/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development
  PATTERN plane_deflate.hpp EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/quadsim/examples COMPONENT development)

# libquadsim_scenario.a leaves its yaml-cpp symbols, libquadsim_results.a its
# HDF5 and zlib symbols to the program that links them: CMake exports these
# PRIVATE dependencies of a static library in its link interface, targets as
# $<LINK_ONLY:...> and files as they were found (absolute paths to Debian's
# archives and libraries).
# The package config checks that those files exist, so that a missing -dev
# package is a find_package error that names the file rather than a link error.
set(QUADSIM_IO_LINKED_FILES "")
foreach(library quadsim_scenario quadsim_results)
  get_target_property(links ${library} LINK_LIBRARIES)
  foreach(item IN LISTS links)
    if(IS_ABSOLUTE "${item}")
      list(APPEND QUADSIM_IO_LINKED_FILES "${item}")
    endif()
  endforeach()
endforeach()
list(REMOVE_DUPLICATES QUADSIM_IO_LINKED_FILES)

install(EXPORT quadsimTargets NAMESPACE quadsim:: FILE quadsimTargets.cmake
  DESTINATION ${QUADSIM_INSTALL_CMAKEDIR} COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/quadsimConfig.cmake.in
  ${PROJECT_BINARY_DIR}/quadsimConfig.cmake INSTALL_DESTINATION ${QUADSIM_INSTALL_CMAKEDIR})
# 0.x: the C++ API may change between minor versions, so 0.1 accepts 0.1.z only.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/quadsimConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/quadsimConfig.cmake ${PROJECT_BINARY_DIR}/quadsimConfigVersion.cmake
  DESTINATION ${QUADSIM_INSTALL_CMAKEDIR} COMPONENT development)

# Debian packages: quadsim_<version>_<arch>.deb and quadsim-dev_<version>_<arch>.deb.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME quadsim)
set(CPACK_PACKAGE_VENDOR "quadsim maintainers")
set(CPACK_PACKAGE_CONTACT "quadsim maintainers <maintainers@users.noreply.quadsim.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Batch experiment runner for robust quadrotor control")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME quadsim)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
# The long descriptions; CPack puts the summary above each.
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION "The quadsim command: backstepping sliding-mode \
control with a super-twisting disturbance observer, from a YAML scenario to HDF5 results. \
The paper's four cases are in /usr/share/quadsim/configs.")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME quadsim-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_DESCRIPTION "quadsim's C++ library: headers, static \
archives and the CMake package (find_package(quadsim 0.1): quadsim::core, quadsim::io). \
Two examples are in /usr/share/quadsim/examples.")
# The runtime Depends are the shared libraries the executable really loads
# (HDF5 and yaml-cpp are inside it with QUADSIM_STATIC_DEPENDENCIES), as
# dpkg-shlibdeps (package dpkg-dev) finds them.
find_program(QUADSIM_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(QUADSIM_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
else()
  # The packages of the executable's NEEDED libraries on Debian 12 (bookworm),
  # with HDF5 and yaml-cpp linked in; scripts/setup.sh installs dpkg-dev.
  message(STATUS "dpkg-shlibdeps not found (package dpkg-dev): the .deb lists Debian 12's packages")
  set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "libc6, libfmt9, libgcc-s1, libstdc++6, libsz2, zlib1g")
endif()
# The headers' dependencies, and the files libquadsim_io.a's link interface names.
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
  "quadsim (= ${PROJECT_VERSION}), libeigen3-dev, libfmt-dev, libhdf5-dev, libyaml-cpp-dev, zlib1g-dev")
include(CPack)
