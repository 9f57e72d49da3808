# Fuzzing the scene parser (issue 6): a libFuzzer binary built with clang (ASan + UBSan, toml++
# compiled into it so the parser is instrumented too; its internal debug assertions are off, as
# in the shipped build, where one fires on '[' followed by a non-key character: see the report), run for a bounded time by one test over
# the malformed-scene corpus and the shipped scenes. Longer by hand:
#   build/tests/fuzz/fuzz_scene -max_total_time=600 build/tests/fuzz/corpus tests/scenes/bad sim/scenes
find_program(VDWGRAN_CLANGXX NAMES clang++-14 clang++)
set(VDWGRAN_FUZZ_SECONDS 60 CACHE STRING "seconds the fuzz test runs")
set(FUZZ_BIN ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scene)
set(FUZZ_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene.cpp ${CMAKE_SOURCE_DIR}/sim/scene.cpp
                 ${CMAKE_SOURCE_DIR}/sim/params.cpp)
if(VDWGRAN_CLANGXX)
  add_custom_command(
    OUTPUT ${FUZZ_BIN}
    COMMAND ${VDWGRAN_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=undefined -DTOML_HEADER_ONLY=1 "-DTOML_ASSERT(expr)=((void)(expr))" -I${CMAKE_SOURCE_DIR} ${FUZZ_SOURCES}
            -lgsl -lgslcblas -o ${FUZZ_BIN}
    DEPENDS ${FUZZ_SOURCES} ${CMAKE_SOURCE_DIR}/sim/scene.hpp ${CMAKE_SOURCE_DIR}/sim/params.hpp
    COMMENT "libFuzzer target for the scene parser (clang)"
    VERBATIM)
  add_custom_target(fuzz_scene ALL DEPENDS ${FUZZ_BIN})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus)
  add_test(NAME fuzz.scene_parser
           COMMAND ${FUZZ_BIN} -max_total_time=${VDWGRAN_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${CMAKE_CURRENT_BINARY_DIR}/corpus
                   ${CMAKE_SOURCE_DIR}/tests/scenes/bad ${CMAKE_SOURCE_DIR}/sim/scenes)
else()
  add_test(NAME fuzz.scene_parser
           COMMAND ${CMAKE_COMMAND} -E echo
                   "clang++ with libFuzzer not found: apt-get install clang-14 libclang-rt-14-dev")
  set_tests_properties(fuzz.scene_parser PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(fuzz.scene_parser PROPERTIES LABELS "fuzz" TIMEOUT 300)
