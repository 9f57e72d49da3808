find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE vdwgran_sim benchmark::benchmark Threads::Threads)
add_executable(speed_vs_error speed_vs_error.cpp)
target_link_libraries(speed_vs_error PRIVATE vdwgran_sim)
# The benchmark scenes read bench/coexistence_state.txt from the source tree.
target_compile_definitions(bench_step PRIVATE VDWGRAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Issue 20: the half-list layout against a full list on the coexistence state (bench/LAYOUT.md).
# AVX-512 intrinsics: x86-64 only (it checks the CPU at run time).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(layout_probe layout_probe.cpp)
  target_link_libraries(layout_probe PRIVATE vdwgran_sim)
  target_compile_definitions(layout_probe PRIVATE VDWGRAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# Issue 20: how long the neighbour list stays exactly valid against the half-skin trigger.
add_executable(list_lifetime list_lifetime.cpp)
target_link_libraries(list_lifetime PRIVATE vdwgran_sim)
target_compile_definitions(list_lifetime PRIVATE VDWGRAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Issue 20: one cache line's round trip between the two cores (what a line shared by the threads
# costs).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(core_to_core core_to_core.cpp)
  target_link_libraries(core_to_core PRIVATE Threads::Threads)
endif()
