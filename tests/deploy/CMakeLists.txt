# The deploy/ launchers, each on its real engine.

# deploy/slurm/mural-cluster.sbatch on a one-node SLURM that the test starts (skips, saying
# why, where slurmctld/slurmd are missing or cannot start).
add_test(NAME slurm_launcher
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.py ${PROJECT_SOURCE_DIR}
    $<TARGET_FILE:mural> $<TARGET_FILE:mural-coordinator> $<TARGET_FILE:mural-worker>)
set_tests_properties(slurm_launcher PROPERTIES LABELS "slurm;system" SKIP_RETURN_CODE 77
  TIMEOUT 300 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
