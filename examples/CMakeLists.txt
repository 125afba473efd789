# Three programs that use quadsim as a library, built against an installed copy:
#
#   cmake --install build --prefix $HOME/opt/quadsim           (or the quadsim-dev .deb)
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=$HOME/opt/quadsim
#   cmake --build build-examples
#   build-examples/case2_gain                                   (quadsim::core only)
#   build-examples/yaml_to_hdf5 configs/case3.yaml case3.h5     (quadsim::io)
#   build-examples/batch_k1_grid configs/case3.yaml             (batches, quadsim::io)
cmake_minimum_required(VERSION 3.20)
project(quadsim_examples LANGUAGES CXX)

find_package(quadsim 0.1 REQUIRED)

add_executable(case2_gain case2_gain.cpp)
target_link_libraries(case2_gain PRIVATE quadsim::core)

add_executable(yaml_to_hdf5 yaml_to_hdf5.cpp)
target_link_libraries(yaml_to_hdf5 PRIVATE quadsim::io)

add_executable(batch_k1_grid batch_k1_grid.cpp)
target_link_libraries(batch_k1_grid PRIVATE quadsim::io)
