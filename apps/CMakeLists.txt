# Every command but `tune`'s search, shared by quadsim and quadsim-tune.
add_library(quadsim_commands OBJECT
  quadsim/main.cpp
  quadsim/run_command.cpp
  quadsim/verify_step.cpp
  quadsim/result_commands.cpp
  quadsim/sweep_command.cpp
  quadsim/tune_options.cpp
)
target_link_libraries(quadsim_commands PUBLIC quadsim::core quadsim::io quadsim::sweep CLI11::CLI11
  ${QUADSIM_FMT} PRIVATE quadsim_warnings)

add_executable(quadsim quadsim/tune_forward.cpp)
target_link_libraries(quadsim PRIVATE quadsim_commands quadsim_warnings)
# Where an installed quadsim finds quadsim-tune: a program of its own, not a
# command on PATH (cmake/install.cmake). In the build tree it is beside quadsim.
include(GNUInstallDirs)
file(RELATIVE_PATH quadsim_tune_from_bin ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBEXECDIR}/quadsim)
set_property(SOURCE quadsim/tune_forward.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             QUADSIM_TUNE_FROM_BIN="${quadsim_tune_from_bin}")

# quadsim-tune: the same commands, and `tune` run here with pagmo2 (shared, with
# TBB and Boost.Serialization), which quadsim does not load (tune_forward.cpp).
add_executable(quadsim_tune_command quadsim/tune_command.cpp)
set_target_properties(quadsim_tune_command PROPERTIES OUTPUT_NAME quadsim-tune)
target_link_libraries(quadsim_tune_command PRIVATE quadsim_commands quadsim::tune quadsim_warnings)
add_dependencies(quadsim quadsim_tune_command)
