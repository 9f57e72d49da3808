add_executable(vdwgran main.cpp info_command.cpp analyze_command.cpp export_command.cpp)
target_link_libraries(vdwgran PRIVATE vdwgran_sim vdwgran_analysis vdwgran_export)
find_path(CLI11_INCLUDE CLI/CLI.hpp)
target_include_directories(vdwgran PRIVATE ${CLI11_INCLUDE})
# The executable lives at build/vdwgran (CONTRACT.md).
set_target_properties(vdwgran PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
