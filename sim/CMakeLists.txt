add_library(vdwgran_sim STATIC
  scene.cpp
  params.cpp
  init.cpp
  neighbour.cpp
  parallel.cpp
  simulation.cpp
  schedule.cpp
  files.cpp
  checkpoint.cpp
  guards.cpp
  hdf5_io.cpp
  provenance.cpp
  run.cpp
  probes.cpp)
# The vector form of the pair loop for AVX2 and AVX-512, each in a translation unit compiled for
# its instruction set (lanes.hpp says why), run only where the CPU has it.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(vdwgran_sim PRIVATE pair_loop_avx2.cpp pair_loop_avx512.cpp)
  set_source_files_properties(pair_loop_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(pair_loop_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mprefer-vector-width=512")
endif()
add_dependencies(vdwgran_sim provenance_header)
target_include_directories(vdwgran_sim PUBLIC ${CMAKE_SOURCE_DIR} PRIVATE ${CMAKE_BINARY_DIR}/generated)
# HDF5 through h5/ (vdwgran_h5), in hdf5_io.cpp only.
target_link_libraries(vdwgran_sim
  PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
  PRIVATE GSL::gsl tomlplusplus::tomlplusplus vdwgran_h5)
