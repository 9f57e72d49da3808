# Structure analysis of H5MD trajectories (issue 3): g(r), q_l, Z, solid bonds, clusters,
# x profile, phase label. Only h5md_io.cpp includes hdf5.h.
add_library(vdwgran_analysis STATIC
  neighbors.cpp
  spherical_harmonics.cpp
  bond_order.cpp
  cna.cpp
  clusters.cpp
  rdf.cpp
  density.cpp
  histogram.cpp
  fit.cpp
  phase.cpp
  frame_analysis.cpp
  analyze.cpp
  summary.cpp
  h5md_io.cpp)
# The repository root, so that "analysis/..." and "sim/error.hpp" resolve.
target_include_directories(vdwgran_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(TARGET hdf5::hdf5)
  target_link_libraries(vdwgran_analysis PRIVATE hdf5::hdf5)
else()
  target_include_directories(vdwgran_analysis PRIVATE ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(vdwgran_analysis PRIVATE ${HDF5_C_LIBRARIES})
endif()
target_link_libraries(vdwgran_analysis PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(vdwgran_analysis PRIVATE Eigen3::Eigen)
