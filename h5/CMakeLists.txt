# The HDF5 layer (issue 18): RAII handles, files opened without HDF5's file locks, typed
# attributes and datasets, one error path. Only h5/ and the files that lay out an HDF5 file
# (sim/hdf5_io.cpp, analysis/h5md_io.cpp, export/trajectory_input.cpp, the tests' H5MD
# writer) include h5/h5.hpp, and with it hdf5.h.
add_library(vdwgran_h5 STATIC h5.cpp)
# The repository root, so that "h5/h5.hpp" and "sim/error.hpp" (header only) resolve.
target_include_directories(vdwgran_h5 PUBLIC ${CMAKE_SOURCE_DIR})
if(TARGET hdf5::hdf5)
  target_link_libraries(vdwgran_h5 PUBLIC hdf5::hdf5)
else()
  target_include_directories(vdwgran_h5 SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
  target_link_libraries(vdwgran_h5 PUBLIC ${HDF5_C_LIBRARIES})
endif()
