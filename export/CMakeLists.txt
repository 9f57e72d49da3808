# `vdwgran export` (issue 17): a vdwgran trajectory as extended XYZ or LAMMPS dump, for ASE,
# OVITO, VMD and MDAnalysis, and an XDMF sidecar for ParaView. Only trajectory_input.cpp talks to
# HDF5, through h5/ (vdwgran_h5).
add_library(vdwgran_export STATIC
  trajectory_input.cpp
  text_formats.cpp
  xdmf_format.cpp
  export.cpp)
target_include_directories(vdwgran_export PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(vdwgran_export PUBLIC vdwgran_sim vdwgran_analysis PRIVATE vdwgran_h5)
