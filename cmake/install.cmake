# Installation, the CMake package and the Debian packages.
#
#   cmake --install build --prefix P      P/bin/quadsim, P/share/quadsim/{configs,slurm},
#                                         the headers, archives, CMake package, examples,
#                                         the man page, bash completion, licenses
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
# quadsim-tune runs `quadsim tune` for quadsim (apps/quadsim/tune_forward.cpp);
# nobody types its name, so it is a program of quadsim's, not a command on PATH.
install(TARGETS quadsim_tune_command RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/quadsim
  COMPONENT runtime)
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

# The documents of both packages, in Debian's places (also under any other
# prefix): packaging/copyright, quadsim's license and those of the libraries the
# program and the archives contain, in Debian's machine-readable format (DEP-5);
# packaging/changelog, kept by hand because a package is built from a release
# tarball as well as from git, and the configure check below keeps its first
# entry at the project's version; and for the runtime package the man page and
# bash completion. Lintian's rules: a native package's (a version without a
# Debian revision) changelog is changelog.gz, and gzip -9n compresses at the
# maximum without a name or a time stamp, so that the package is reproducible.
file(STRINGS ${PROJECT_SOURCE_DIR}/packaging/changelog quadsim_changelog_top LIMIT_COUNT 1)
if(NOT quadsim_changelog_top MATCHES "^quadsim \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "packaging/changelog starts with '${quadsim_changelog_top}', "
    "not an entry for version ${PROJECT_VERSION}")
endif()
find_program(QUADSIM_GZIP gzip REQUIRED)
set(quadsim_packaging_dir ${PROJECT_BINARY_DIR}/packaging)
configure_file(${PROJECT_SOURCE_DIR}/packaging/quadsim.1.in ${quadsim_packaging_dir}/quadsim.1 @ONLY)
add_custom_command(OUTPUT ${quadsim_packaging_dir}/quadsim.1.gz ${quadsim_packaging_dir}/changelog.gz
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/packaging/changelog ${quadsim_packaging_dir}/changelog
  COMMAND ${QUADSIM_GZIP} -9n --force --keep ${quadsim_packaging_dir}/quadsim.1 ${quadsim_packaging_dir}/changelog
  DEPENDS ${quadsim_packaging_dir}/quadsim.1 ${PROJECT_SOURCE_DIR}/packaging/changelog
  COMMENT "Compressing the man page and the changelog")
add_custom_target(quadsim_packaging_documents ALL
  DEPENDS ${quadsim_packaging_dir}/quadsim.1.gz ${quadsim_packaging_dir}/changelog.gz)
set(quadsim_documents ${PROJECT_SOURCE_DIR}/packaging/copyright ${quadsim_packaging_dir}/changelog.gz)
install(FILES ${quadsim_documents} DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/quadsim
  COMPONENT runtime)
install(FILES ${quadsim_documents} DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/quadsim-dev
  COMPONENT development)
install(FILES ${quadsim_packaging_dir}/quadsim.1.gz
  DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/quadsim.bash-completion
  DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/bash-completion/completions RENAME quadsim
  COMPONENT runtime)
# Lintian overrides, each with its reason: only the static executable needs any.
if(QUADSIM_STATIC_EXECUTABLE)
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/quadsim.static-pie.lintian-overrides
    DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/lintian/overrides RENAME quadsim COMPONENT runtime)
endif()

# Debian packages: quadsim_<version>_<arch>.deb and quadsim-dev_<version>_<arch>.deb.
# scripts/check_deb.sh builds them, runs lintian on them and installs them.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME quadsim)
set(CPACK_PACKAGE_VENDOR "The quadsim authors")
set(CPACK_PACKAGE_CONTACT "quadsim maintainers <maintainers@users.noreply.quadsim.example>")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME quadsim)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
# The descriptions, one string a line: the summary, then the long description,
# whose lines Debian wants within 80 columns and CPack indents by one.
string(JOIN "\n" CPACK_DEBIAN_RUNTIME_DESCRIPTION
  "batch experiment runner for robust quadrotor control"
  "The quadsim command: backstepping sliding-mode control of a quadrotor with a"
  "super-twisting disturbance observer, from a YAML scenario to metric tables"
  "and an HDF5 result; parameter sweeps with Monte Carlo statistics, Slurm"
  "shards and the table that collects them. The paper's four cases are in"
  "/usr/share/quadsim/configs; man quadsim lists every command.")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME quadsim-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
string(JOIN "\n" CPACK_DEBIAN_DEVELOPMENT_DESCRIPTION
  "C++ library of quadsim: the quadrotor closed loop, metrics, YAML and HDF5"
  "quadsim's C++ library: headers, static archives and the CMake package"
  "(find_package(quadsim 0.1): quadsim::core, quadsim::io). Three examples are in"
  "/usr/share/quadsim/examples.")
# The runtime Depends are the shared libraries the executable loads, as
# dpkg-shlibdeps (package dpkg-dev, which scripts/setup.sh installs) finds them;
# packaging/cpack_project.cmake stops cpack when it is missing, since the
# package would then depend on nothing.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_SOURCE_DIR}/packaging/cpack_project.cmake)
set(CPACK_QUADSIM_STATIC_EXECUTABLE ${QUADSIM_STATIC_EXECUTABLE})
# The headers' dependencies, and the files the link interfaces of
# libquadsim_scenario.a and libquadsim_results.a name.
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
  "quadsim (= ${PROJECT_VERSION}), libeigen3-dev, libfmt-dev, libhdf5-dev, libsleef-dev, libyaml-cpp-dev, zlib1g-dev")
include(CPack)
