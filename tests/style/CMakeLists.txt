# Style checks (label unit): the C++ sources as the root .clang-format writes them.
add_test(NAME style.clang_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(style.clang_format PROPERTIES LABELS "unit" TIMEOUT 120 SKIP_RETURN_CODE 77)
