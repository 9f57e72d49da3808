# All test suites (labels: unit, regression, pipeline, slurm, slow).
find_package(GTest REQUIRED)
add_subdirectory(sim)
add_subdirectory(cli)
add_subdirectory(fuzz)
add_subdirectory(analysis)
add_subdirectory(pipeline)
add_subdirectory(slurm)
add_subdirectory(interface)
