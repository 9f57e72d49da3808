# Simulator tests: one binary per file, one add_test per binary, labelled.
function(vdwgran_sim_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE vdwgran_sim GTest::gtest_main)
  add_test(NAME sim.${name} COMMAND ${name})
  set_tests_properties(sim.${name} PROPERTIES LABELS "${label}")
endfunction()

vdwgran_sim_test(test_pair_laws unit)
vdwgran_sim_test(test_scene unit)
vdwgran_sim_test(test_collisions unit)
vdwgran_sim_test(test_energy unit)
vdwgran_sim_test(test_neighbour unit)
vdwgran_sim_test(test_determinism regression)
vdwgran_sim_test(test_checkpoint unit)
vdwgran_sim_test(test_guards unit)
vdwgran_sim_test(test_hard_cases unit)

# The run command's tests through the executable, and the scene-parser fuzzer (issue 6).
if(TARGET vdwgran)
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../cli ${CMAKE_CURRENT_BINARY_DIR}/../cli)
endif()
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../fuzz ${CMAKE_CURRENT_BINARY_DIR}/../fuzz)
