find_package(benchmark REQUIRED)

add_executable(quadsim_bench bench_quadsim.cpp)
target_link_libraries(quadsim_bench PRIVATE quadsim::core quadsim::io benchmark::benchmark quadsim_warnings)
target_compile_definitions(quadsim_bench PRIVATE QUADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
