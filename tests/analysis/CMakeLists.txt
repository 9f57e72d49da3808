# Tests of the structure analysis (issue 3): one GoogleTest binary per file, one add_test
# each, plus end-to-end runs of `vdwgran analyze`.
find_package(GTest REQUIRED)
set(VDWGRAN_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with h5py and numpy")

add_library(analysis_test_support STATIC support.cpp)
target_include_directories(analysis_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(analysis_test_support PUBLIC vdwgran_analysis PRIVATE vdwgran_h5)

set(H5PY_DIR ${CMAKE_CURRENT_BINARY_DIR}/h5py)
set(H5PY_TRAJ ${H5PY_DIR}/traj.h5)

foreach(name spherical_harmonics neighbors bond_order clusters rdf phase structure h5md_io timing
             fit)
  add_executable(test_analysis_${name} test_${name}.cpp)
  target_link_libraries(test_analysis_${name} PRIVATE analysis_test_support GSL::gsl
                        GTest::gtest_main)
  add_test(NAME analysis.${name} COMMAND test_analysis_${name})
  set_tests_properties(analysis.${name} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()
# Builds and relaxes a polycrystal and five random packings: a minute on a loaded machine.
set_tests_properties(analysis.structure PROPERTIES TIMEOUT 300)
# Wall-clock bounds on the analysis of one frame: `ctest -LE slow` leaves it out.
set_tests_properties(analysis.timing PROPERTIES LABELS slow)

# A trajectory written by h5py, read by the library test and by the executable.
add_test(NAME analysis.h5py_write
         COMMAND ${CMAKE_COMMAND} -E env ${VDWGRAN_PYTHON}
                 ${CMAKE_CURRENT_SOURCE_DIR}/write_h5py_traj.py ${H5PY_TRAJ})
set_tests_properties(analysis.h5py_write PROPERTIES LABELS unit FIXTURES_SETUP analysis_h5py)
file(MAKE_DIRECTORY ${H5PY_DIR})
set_tests_properties(analysis.h5md_io PROPERTIES FIXTURES_REQUIRED analysis_h5py
                     ENVIRONMENT VDWGRAN_H5PY_TRAJ=${H5PY_TRAJ})

set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
add_test(NAME analysis.cli_h5py
         COMMAND $<TARGET_FILE:vdwgran> analyze ${H5PY_TRAJ} -o ${H5PY_DIR}/out
                 --diameter 7e-5 --frames 0:-1)
set_tests_properties(analysis.cli_h5py PROPERTIES LABELS unit
                     FIXTURES_REQUIRED analysis_h5py FIXTURES_SETUP analysis_h5py_out)
add_test(NAME analysis.cli_h5py_summary
         COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_summary.py
                 ${H5PY_DIR}/out/summary.json PC-gas)
set_tests_properties(analysis.cli_h5py_summary PROPERTIES LABELS unit
                     FIXTURES_REQUIRED analysis_h5py_out)
add_test(NAME analysis.cli_needs_diameter
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vdwgran>;analyze;${H5PY_TRAJ};-o;${H5PY_DIR}/nodiam"
                 -DEXPECT_RC=2 -DEXPECT_TEXT=--diameter -P ${EXPECT})
set_tests_properties(analysis.cli_needs_diameter PROPERTIES LABELS unit
                     FIXTURES_REQUIRED analysis_h5py)
add_test(NAME analysis.cli_not_hdf5
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vdwgran>;analyze;${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt;-o;${H5PY_DIR}/bad"
                 -DEXPECT_RC=2 "-DEXPECT_TEXT=is not an HDF5 file" -P ${EXPECT})
set_tests_properties(analysis.cli_not_hdf5 PROPERTIES LABELS unit)
add_test(NAME analysis.cli_missing_input
         COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:vdwgran>;analyze;${H5PY_DIR}/does_not_exist"
                 -DEXPECT_RC=2 "-DEXPECT_TEXT=no such file" -P ${EXPECT})
set_tests_properties(analysis.cli_missing_input PROPERTIES LABELS unit)

# The simulator's own output, end to end: a short run of the demo scene, then analyze.
set(SIM_RUN ${CMAKE_CURRENT_BINARY_DIR}/sim_run)
add_test(NAME analysis.sim_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${SIM_RUN})
set_tests_properties(analysis.sim_clean PROPERTIES LABELS unit FIXTURES_SETUP analysis_sim_clean)
add_test(NAME analysis.sim_run
         COMMAND $<TARGET_FILE:vdwgran> run ${CMAKE_SOURCE_DIR}/sim/scenes/demo.toml -o ${SIM_RUN}
                 --set run.steps=2000 --set run.snapshot_every=1000 --threads 1)
set_tests_properties(analysis.sim_run PROPERTIES LABELS unit
                     FIXTURES_REQUIRED analysis_sim_clean FIXTURES_SETUP analysis_sim_run)
add_test(NAME analysis.cli_sim_output COMMAND $<TARGET_FILE:vdwgran> analyze ${SIM_RUN} --frames 0:-1)
set_tests_properties(analysis.cli_sim_output PROPERTIES LABELS unit
                     FIXTURES_REQUIRED analysis_sim_run)
# Reads analysis.h5 back to check each frame metric's dataset.
target_link_libraries(test_analysis_h5md_io PRIVATE vdwgran_h5)
