find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per area; each test case is its own ctest entry.
function(quadsim_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE quadsim::core quadsim::io GTest::gtest_main quadsim_warnings)
  target_compile_definitions(${name} PRIVATE
    QUADSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QUADSIM_BINARY="$<TARGET_FILE:quadsim>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

quadsim_unit_test(test_signal test_signal.cpp)
quadsim_unit_test(test_random test_random.cpp)
quadsim_unit_test(test_integrator test_integrator.cpp)
quadsim_unit_test(test_sincos test_sincos.cpp)
quadsim_unit_test(test_arcsine test_arcsine.cpp)
# SLEEF's four- and eight-lane variants from translation units of their own
# instruction sets (tests/elementary_isa.hpp); the test calls each only on a CPU
# that has it.
add_library(quadsim_test_elementary_avx OBJECT elementary_isa.cpp)
target_compile_options(quadsim_test_elementary_avx PRIVATE -mavx)
add_library(quadsim_test_elementary_avx512 OBJECT elementary_isa.cpp)
target_compile_options(quadsim_test_elementary_avx512 PRIVATE -mavx512f)
target_compile_definitions(quadsim_test_elementary_avx512 PRIVATE QUADSIM_TEST_AVX512)
foreach(isa avx avx512)
  target_include_directories(quadsim_test_elementary_${isa} PRIVATE ${QUADSIM_SLEEF_INCLUDE_DIR})
  # The loop's headers and their flags (-ffp-contract=off) for its own forms.
  target_link_libraries(quadsim_test_elementary_${isa} PRIVATE quadsim::core)
endforeach()
quadsim_unit_test(test_elementary test_elementary.cpp
  $<TARGET_OBJECTS:quadsim_test_elementary_avx> $<TARGET_OBJECTS:quadsim_test_elementary_avx512>)
quadsim_unit_test(test_metrics test_metrics.cpp)
quadsim_unit_test(test_closed_loop test_closed_loop.cpp)
quadsim_unit_test(test_no_allocation test_no_allocation.cpp)
quadsim_unit_test(test_scenario_yaml test_scenario_yaml.cpp)
quadsim_unit_test(test_result_file test_result_file.cpp)
quadsim_unit_test(test_plane_deflate test_plane_deflate.cpp)
target_link_libraries(test_plane_deflate PRIVATE ZLIB::ZLIB)
quadsim_unit_test(test_paper_cases test_paper_cases.cpp)
quadsim_unit_test(test_beyond test_beyond.cpp)
# Batches: each lane of simulate_batch() against simulate(), bit for bit, on every
# lane path the CPU runs.
quadsim_unit_test(test_batch test_batch.cpp)
# The AVX2 and AVX-512F batch kernels bring no copy of shared code built for
# their instruction set (scripts/check_lane_isa.py), in a test binary and in the CLI.
if(QUADSIM_WIDE_LANE_KERNELS AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  foreach(binary test_batch quadsim)
    add_test(NAME BatchKernels.OnlyTheKernelsUseAvxIn_${binary}
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_lane_isa.py
                     $<TARGET_FILE:${binary}>)
    # Label "isa": a property of the machine code built, which runs none of it;
    # scripts/sanitize.sh skips it (the sanitized binaries are not the ones shipped,
    # and objdump over them takes 29 s there).
    set_tests_properties(BatchKernels.OnlyTheKernelsUseAvxIn_${binary} PROPERTIES LABELS isa)
  endforeach()
endif()

# Golden metric tables of the paper's four cases, of a spectrum and a gust scenario
# (SPEC §12.2) and of the sensor scenario (§12.3), checked through `quadsim check`;
# the table of configs/<dir>/<name>.yaml is tests/golden/<name>.csv.
foreach(case case1 case2 case3 case4 beyond/dryden_helix beyond/gusts_and_steps
        beyond/sensor_noise)
  get_filename_component(table ${case} NAME)
  add_test(NAME golden.${table}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/golden/check_case.sh $<TARGET_FILE:quadsim>
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/golden_out ${case})
endforeach()
quadsim_unit_test(test_cli test_cli.cpp)
add_dependencies(test_cli quadsim)

# Figures and the reproduction report (scripts/plot.py, report.py, plot_sweep.py,
# plot_tune.py) on short runs of the binary, with Debian's numpy, h5py and
# matplotlib; one ctest entry per test class so they run in parallel.
set(QUADSIM_PLOT_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python with numpy, h5py and matplotlib for the plot tests")
foreach(suite PlotCompleted PlotDiverged PlotRejects PlotBeyond Report ReportExtras Sweep
        SweepStatistics PlotTune)
  add_test(NAME plots.${suite}
    COMMAND ${QUADSIM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plots/test_plots.py
            $<TARGET_FILE:quadsim> ${PROJECT_SOURCE_DIR} -k ${suite}Test)
  # A private matplotlib cache: HOME may be read-only on CI.
  # Label "figures": matplotlib's time, not quadsim's; scripts/sanitize.sh skips them.
  set_tests_properties(plots.${suite} PROPERTIES TIMEOUT 180 LABELS figures
    ENVIRONMENT "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/plots_mplconfig")
endforeach()

# Spectra from the result file alone (SPEC §12.4): rebuilding d(t), the Welch PSD.
foreach(suite Rebuild Psd)
  add_test(NAME random.${suite}
    COMMAND ${QUADSIM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/random/test_spectra.py
            $<TARGET_FILE:quadsim> ${PROJECT_SOURCE_DIR} -k ${suite}Test)
  set_tests_properties(random.${suite} PROPERTIES TIMEOUT 300)
endforeach()

# Robustness: the bad-config corpus, bad result files and the fuzzer's
# regression inputs; divergence, signals, full disk and read-only folders.
quadsim_unit_test(test_bad_configs test_bad_configs.cpp)
target_include_directories(test_bad_configs PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
add_dependencies(test_bad_configs quadsim)
quadsim_unit_test(test_faults test_faults.cpp)
add_dependencies(test_faults quadsim)

# Parameter sweeps: the library, and `quadsim sweep` / `collect` end to end.
quadsim_unit_test(test_sweep test_sweep.cpp)
target_link_libraries(test_sweep PRIVATE quadsim::sweep)
add_dependencies(test_sweep quadsim)
# Batches: --lanes 1 against wider batches in sweeps and tunes, bit for bit
# (h5diff of the run files where hdf5-tools is installed).
quadsim_unit_test(test_sweep_batches test_sweep_batches.cpp)
target_link_libraries(test_sweep_batches PRIVATE quadsim::sweep)
add_dependencies(test_sweep_batches quadsim)
# scripts/sweep_gains.sh (shell loop) and scripts/sweep_parallel.sh (GNU parallel)
# give the same `quadsim collect` table; skipped without GNU parallel.
add_test(NAME Sweep.shell_scripts
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweeps/check_scripts.sh $<TARGET_FILE:quadsim>
          ${CMAKE_CURRENT_BINARY_DIR}/sweep_scripts)
set_tests_properties(Sweep.shell_scripts PROPERTIES SKIP_RETURN_CODE 77)

# Monte Carlo statistics of a sweep: Student's t, the aggregate and
# paired tables on constructed summaries, their CSV and HDF5 files, and
# `quadsim collect --statistics` of single runs.
quadsim_unit_test(test_statistics test_statistics.cpp)
target_link_libraries(test_statistics PRIVATE quadsim::sweep)
add_dependencies(test_statistics quadsim)

# `quadsim tune` (SPEC §14): the tuning file and the ranking, and the command end
# to end on short runs (CMA-ES against a grid, NSGA-II's front, -j, SIGINT and
# --resume, nothing feasible, the bad tuning files of tests/bad_tunes/).
quadsim_unit_test(test_tune test_tune.cpp)
target_link_libraries(test_tune PRIVATE quadsim::tune quadsim::sweep)
target_include_directories(test_tune PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
add_dependencies(test_tune quadsim)

# `quadsim run --verify-step` end to end (SPEC §13.6).
quadsim_unit_test(test_verify_step test_verify_step.cpp)
add_dependencies(test_verify_step quadsim)

# The HTML report as a reader sees it: built from short runs, opened in
# headless Chromium; every <img> loads and the screenshot is not blank. Skipped (77)
# without Debian's chromium (.ci/run installs it and runs the script itself too).
add_test(NAME report.chromium
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/check_report_chromium.sh --no-install
          $<TARGET_FILE:quadsim> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/report_chromium)
set_tests_properties(report.chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS figures)
# plots.ReportExtras builds a whole report (the four cases' 24 figures, 12 more
# runs, a beyond section): 90 s on a machine at load 14, so more than the 180 s above allows for.
set_tests_properties(plots.ReportExtras PROPERTIES TIMEOUT 600)

# Checksummed results: test_result_file edits results through HDF5
# itself and compares the Fletcher32 checksum with HDF5's filter; the mutation
# test (a short run here, 2000 mutants in .ci/run) runs `quadsim metrics` on
# corrupted copies of a real result; test_sweep replays the sweep fuzzer's inputs.
target_include_directories(test_result_file PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(test_result_file PRIVATE ${HDF5_LIBRARIES})
target_compile_definitions(test_result_file PRIVATE ${HDF5_DEFINITIONS})
add_test(NAME mutation.short
  COMMAND ${QUADSIM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mutation/mutate_results.py
          $<TARGET_FILE:quadsim> --mutants 300)
set_tests_properties(mutation.short PROPERTIES TIMEOUT 300)
target_include_directories(test_sweep PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)

# Installation: install into a temporary prefix, build examples/ against
# that prefix alone with this build's compiler and flags, run the examples and the
# installed CLI against the golden tables.
if(QUADSIM_INSTALL)
  add_test(NAME install.examples
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
            -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
            "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
            "-DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
  # Label "install": it compiles the examples, the longest test under
  # scripts/sanitize.sh, which skips it; the API they call runs sanitized in
  # the unit tests.
  set_tests_properties(install.examples PROPERTIES TIMEOUT 300 LABELS install)
endif()

# The notices file (packaging/copyright) as DEP-5, one paragraph a library.
add_test(NAME packaging.copyright
  COMMAND ${QUADSIM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/packaging/check_copyright.py
          ${PROJECT_SOURCE_DIR}/packaging/copyright)
# The man page and the bash completion (packaging/) against the program's own
# --help: every subcommand and option it prints is documented and completed.
# scripts/check_deb.sh runs both on the installed package too.
if(QUADSIM_INSTALL)
  add_test(NAME packaging.man_page
    COMMAND ${QUADSIM_PLOT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/packaging/check_man_page.py
            $<TARGET_FILE:quadsim> ${PROJECT_BINARY_DIR}/packaging/quadsim.1)
  add_test(NAME packaging.bash_completion
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packaging/check_completion.sh $<TARGET_FILE:quadsim>
            ${PROJECT_SOURCE_DIR}/packaging/quadsim.bash-completion
            ${CMAKE_CURRENT_BINARY_DIR}/packaging_completion)
endif()

# The longest tests first (COST: ctest starts the costliest first when it has no
# timings of its own yet, as on a clean clone), so that -j 2 does not end on one
# of them alone: about their seconds under scripts/sanitize.sh.
set_tests_properties(mutation.short PROPERTIES COST 60)
set_tests_properties(random.Psd PROPERTIES COST 8)
set_tests_properties(Sweep.shell_scripts PROPERTIES COST 6)
set_tests_properties(report.chromium PROPERTIES COST 30)
set_tests_properties(plots.ReportExtras plots.Report PROPERTIES COST 15)
if(QUADSIM_INSTALL)
  set_tests_properties(install.examples PROPERTIES COST 75)
endif()
