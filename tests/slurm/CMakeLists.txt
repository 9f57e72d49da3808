# The Slurm launcher against a real one-node Slurm on localhost (label `slurm`): with slurm-wlm
# and munge (installed by `make test-deps`, which `make test` runs), starts the daemons in a temporary folder, makes a smoke figure
# through cluster/slurm-run and compares it with a local run bit for bit, then preempts and
# signals a longer run and checks that it resumes to the local run's state. Needs root; where
# the daemons cannot start it exits 77, which CTest reports as skipped, never as passed.
add_test(NAME slurm.smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_smoke.sh $<TARGET_FILE:vdwgran>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.smoke PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 420
                     PROCESSORS 2)
