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
