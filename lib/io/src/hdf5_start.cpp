// Starting HDF5's C++ wrappers on first use rather than at process start (issue 11).
//
// The wrappers create their constants (PredType::NATIVE_INT, PropList::DEFAULT,
// ...) in static initialisers, and the first of them initialises the whole HDF5
// library: ~1.7 M instructions and ~130 fresh pages in every process, also in
// `quadsim --version` and `quadsim validate`, and again at exit. With
// QUADSIM_STATIC_DEPENDENCIES the build links a copy of libhdf5_cpp.a whose
// .init_array sections are renamed quadsim_hdf5_cpp_init, but H5PredType.o's
// quadsim_hdf5_cpp_types_init (CMakeLists.txt), and these functions run them,
// in link order as the C++ runtime would, before the first HDF5 object is made.
// The writer needs no PredType constant, so a run does not build them.
#include <mutex>

#include "hdf5_support.hpp"

#if QUADSIM_HDF5_CPP_DEFERRED
// Bounds of the renamed sections, defined by the linker; weak, so that a program
// without the wrappers links too (and then has nothing to run).
extern "C" {
extern void (*const __start_quadsim_hdf5_cpp_init[])() __attribute__((weak));
extern void (*const __stop_quadsim_hdf5_cpp_init[])() __attribute__((weak));
extern void (*const __start_quadsim_hdf5_cpp_types_init[])() __attribute__((weak));
extern void (*const __stop_quadsim_hdf5_cpp_types_init[])() __attribute__((weak));
}

namespace {

void run_initialisers(void (*const* first)(), void (*const* last)()) {
  for (auto* initialiser = first; initialiser != last; ++initialiser) (*initialiser)();
}

}  // namespace
#endif

namespace quadsim::io::detail {

void start_hdf5() {
#if QUADSIM_HDF5_CPP_DEFERRED
  static std::once_flag started;
  std::call_once(started, [] {
    run_initialisers(__start_quadsim_hdf5_cpp_init, __stop_quadsim_hdf5_cpp_init);
  });
#endif
}

void start_hdf5_predefined_types() {
  start_hdf5();
#if QUADSIM_HDF5_CPP_DEFERRED
  static std::once_flag started;
  std::call_once(started, [] {
    run_initialisers(__start_quadsim_hdf5_cpp_types_init, __stop_quadsim_hdf5_cpp_types_init);
  });
#endif
}

}  // namespace quadsim::io::detail
