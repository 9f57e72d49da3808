# The documented interface against the code (issue 17): the scene-key table of
# docs/INTERFACE.md against the parser, the H5MD layout of traj.h5 against the spec, and
# `vdwgran export` read back by ASE and MDAnalysis.
add_executable(test_scene_schema test_scene_schema.cpp)
target_link_libraries(test_scene_schema PRIVATE vdwgran_sim GTest::gtest_main)
add_test(NAME interface.scene_schema COMMAND test_scene_schema)

set(INTERFACE_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with h5py and numpy")
add_test(NAME interface.docs
         COMMAND ${INTERFACE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py $<TARGET_FILE:vdwgran>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(interface.scene_schema interface.docs PROPERTIES LABELS "unit" TIMEOUT 120)

add_test(NAME interface.h5md
         COMMAND ${INTERFACE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_h5md.py $<TARGET_FILE:vdwgran>
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch/h5md)
set_tests_properties(interface.h5md PROPERTIES LABELS "unit" TIMEOUT 300)

# `vdwgran export` read back by ASE (extended XYZ) and MDAnalysis (LAMMPS dump); each skips,
# saying why, where its Python package is missing (Debian python3-ase, python3-mdanalysis:
# make deps installs both).
foreach(reader ase mdanalysis)
  add_test(NAME interface.export_${reader}
           COMMAND ${INTERFACE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_export.py $<TARGET_FILE:vdwgran>
                   ${CMAKE_CURRENT_BINARY_DIR}/scratch/export_${reader} ${reader})
  set_tests_properties(interface.export_${reader} PROPERTIES LABELS "unit" TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# The XDMF sidecar for ParaView: parsed with xml.etree and every HDF5 path it names resolved
# with h5py (ParaView itself is not needed: docs/INTERFACE.md says how it was checked once).
add_test(NAME interface.export_xdmf
         COMMAND ${INTERFACE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_export.py $<TARGET_FILE:vdwgran>
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch/export_xdmf xdmf)
set_tests_properties(interface.export_xdmf PROPERTIES LABELS "unit" TIMEOUT 300)
