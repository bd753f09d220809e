# GoogleTest suites mirroring the source tree, plus fuzz targets (MURAL_FUZZ).
add_subdirectory(base)
add_subdirectory(plans)
add_subdirectory(agent)
add_subdirectory(experiment)
add_subdirectory(worker)
add_subdirectory(coordinator)
add_subdirectory(cluster)
add_subdirectory(cli)
add_subdirectory(sim)
if(MURAL_FUZZ)
  add_subdirectory(fuzz)
endif()

# What the sanitizer builds (presets asan and tsan) build and run: the tests labelled
# `concurrency` (threads, processes, gRPC) and the binaries the system tests start.
add_custom_target(sanitized DEPENDS
  base_tsan_mutex_test
  coordinator_lease_table_test coordinator_store_test coordinator_test coordinator_hardening_test
  cluster_test
  worker_trial_test worker_plan_trials_test worker_experiment_run_test
  experiment_spec_test experiment_statistics_test experiment_trial_result_test experiment_driver_test
  mural mural-coordinator mural-worker)
