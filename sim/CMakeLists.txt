add_library(vdwgran_sim STATIC
  scene.cpp
  params.cpp
  init.cpp
  neighbour.cpp
  parallel.cpp
  simulation.cpp
  files.cpp
  checkpoint.cpp
  guards.cpp
  hdf5_io.cpp
  provenance.cpp
  run.cpp
  probes.cpp)
add_dependencies(vdwgran_sim provenance_header)
target_include_directories(vdwgran_sim PUBLIC ${CMAKE_SOURCE_DIR} PRIVATE ${CMAKE_BINARY_DIR}/generated)
# HDF5 through h5/ (vdwgran_h5), in hdf5_io.cpp only.
target_link_libraries(vdwgran_sim
  PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
  PRIVATE GSL::gsl tomlplusplus::tomlplusplus vdwgran_h5)
