find_package(benchmark REQUIRED)

add_executable(quadsim_bench bench_quadsim.cpp)
target_link_libraries(quadsim_bench PRIVATE quadsim::core quadsim::io benchmark::benchmark quadsim_warnings)
target_compile_definitions(quadsim_bench PRIVATE QUADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The lane type of a batched loop (docs/design.md, "The lane type"), one binary
# per instruction set at its register width. Eigen refuses AVX-512F without
# FMA (its own check), so that build has -mfma; -ffp-contract=off as in the core.
foreach(isa sse2 avx2 avx512)
  add_executable(quadsim_bench_lanes_${isa} bench_lane_type.cpp)
  target_link_libraries(quadsim_bench_lanes_${isa} PRIVATE Eigen3::Eigen benchmark::benchmark)
  target_compile_options(quadsim_bench_lanes_${isa} PRIVATE -ffp-contract=off -fno-math-errno)
endforeach()
target_compile_definitions(quadsim_bench_lanes_sse2 PRIVATE LANES=2)
target_compile_definitions(quadsim_bench_lanes_avx2 PRIVATE LANES=4)
target_compile_options(quadsim_bench_lanes_avx2 PRIVATE -mavx2)
target_compile_definitions(quadsim_bench_lanes_avx512 PRIVATE LANES=8)
target_compile_options(quadsim_bench_lanes_avx512 PRIVATE -mavx512f -mfma)
