# Structure analysis of H5MD trajectories (issue 3): g(r), q_l, Z, solid bonds, clusters,
# x profile, phase label. Only h5md_io.cpp talks to HDF5, through h5/ (vdwgran_h5).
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
  frame_metrics.cpp
  analyze.cpp
  summary.cpp
  h5md_io.cpp)
# The repository root, so that "analysis/..." and "sim/error.hpp" resolve.
target_include_directories(vdwgran_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(vdwgran_analysis PRIVATE vdwgran_h5)
target_link_libraries(vdwgran_analysis PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(vdwgran_analysis PRIVATE Eigen3::Eigen)
