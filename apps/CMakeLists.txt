add_executable(quadsim
  quadsim/main.cpp
  quadsim/run_command.cpp
  quadsim/verify_step.cpp
  quadsim/result_commands.cpp
  quadsim/sweep_command.cpp
  quadsim/tune_command.cpp
)
target_link_libraries(quadsim PRIVATE quadsim::core quadsim::io quadsim::sweep quadsim::tune CLI11::CLI11 ${QUADSIM_FMT} quadsim_warnings)
