# Read by cpack before it builds each package (CPACK_PROJECT_CONFIG_FILE in
# cmake/install.cmake). A dynamically linked quadsim's package takes its Depends
# from dpkg-shlibdeps; CPack without it only prints a note and writes a package
# that depends on nothing, which installs and then cannot start.
if(NOT CPACK_QUADSIM_STATIC_EXECUTABLE)
  find_program(QUADSIM_DPKG_SHLIBDEPS dpkg-shlibdeps)
  if(NOT QUADSIM_DPKG_SHLIBDEPS)
    message(FATAL_ERROR "dpkg-shlibdeps (Debian package dpkg-dev) is needed for the "
      "runtime package's Depends: scripts/setup.sh installs it")
  endif()
endif()
