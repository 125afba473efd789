add_executable(quadsim quadsim/main.cpp)
target_link_libraries(quadsim PRIVATE quadsim::core quadsim::io CLI11::CLI11 fmt::fmt quadsim_warnings)
