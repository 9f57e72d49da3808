# The HDF5 layer (h5/, issue 18): round trips, errors naming file and object, no identifier
# left open on a throw, files opened without locks.
add_executable(test_h5 test_h5.cpp)
target_link_libraries(test_h5 PRIVATE vdwgran_h5 GTest::gtest_main)
add_test(NAME h5.library COMMAND test_h5)
set_tests_properties(h5.library PROPERTIES LABELS "unit")
# The layouts' readers and writers: a refused file names itself and leaves nothing open.
add_executable(test_h5_layouts test_h5_layouts.cpp)
target_link_libraries(test_h5_layouts PRIVATE vdwgran_export vdwgran_sim vdwgran_analysis
                                              vdwgran_h5 GTest::gtest_main)
add_test(NAME h5.layouts COMMAND test_h5_layouts)
set_tests_properties(h5.layouts PROPERTIES LABELS "unit")

# Crafted HDF5 inputs for `vdwgran analyze` (issue 19): the corpus tests/h5/bad, each refused
# with its exit status and message; and the reader fuzzed through files damaged from a seed.
add_test(NAME h5.bad_inputs
         COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_h5.py $<TARGET_FILE:vdwgran>
                 ${CMAKE_CURRENT_SOURCE_DIR}/bad ${CMAKE_CURRENT_BINARY_DIR}/scratch/bad)
add_test(NAME h5.fuzz_reader
         COMMAND ${VDWGRAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_reader.py $<TARGET_FILE:vdwgran>
                 ${CMAKE_CURRENT_BINARY_DIR}/scratch/fuzz 19 150)
set_tests_properties(h5.bad_inputs PROPERTIES LABELS "unit" TIMEOUT 300)
set_tests_properties(h5.fuzz_reader PROPERTIES LABELS "fuzz" TIMEOUT 300)
