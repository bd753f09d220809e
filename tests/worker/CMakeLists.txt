mural_cc_test(NAME worker_trial_test SRCS trial_test.cc DEPS mural::worker LABELS sim concurrency)
mural_cc_test(NAME worker_plan_trials_test SRCS plan_trials_test.cc DEPS mural::worker mural::plans LABELS sim concurrency)
mural_cc_test(NAME worker_experiment_run_test SRCS experiment_run_test.cc DEPS mural::worker mural::plans LABELS sim concurrency)
mural_cc_test(NAME worker_client_test SRCS client_test.cc DEPS mural::worker_client mural::coordinator_service LABELS system concurrency)
# Trials on our Soccer Server started per trial, against in-process: a real `mural sim serve`.
# Serial: under other tests' load (two busy loops beside it) 8 and 9 of 12 trials were
# identical, 12 of 12 alone; likely because players that connect after the server's first
# (think), 50 ms after the first player, are asked from the next cycle on.
mural_cc_test(NAME worker_soccer_server_test SRCS soccer_server_test.cc DEPS mural::worker
  LABELS sim system SERIAL)
target_compile_definitions(worker_soccer_server_test PRIVATE MURAL_BIN="$<TARGET_FILE:mural>")
add_dependencies(worker_soccer_server_test mural)
