mural_cc_test(NAME experiment_spec_test SRCS spec_test.cc DEPS mural::experiment LABELS unit concurrency)
mural_cc_test(NAME experiment_statistics_test SRCS statistics_test.cc DEPS mural::experiment LABELS unit concurrency)
mural_cc_test(NAME experiment_driver_test SRCS driver_test.cc DEPS mural::experiment LABELS unit concurrency)
mural_cc_test(NAME experiment_report_test SRCS report_test.cc DEPS mural::experiment nlohmann_json::nlohmann_json
  LABELS unit)
mural_cc_test(NAME experiment_trial_result_test SRCS trial_result_test.cc DEPS mural::experiment LABELS unit concurrency)
mural_cc_test(NAME experiment_states_test SRCS states_test.cc DEPS mural::experiment LABELS unit)
# One suite over every Executor: a fake, the local pool, and the coordinator's remote
# executor with real workers over gRPC on loopback.
mural_cc_test(NAME experiment_executor_conformance_test SRCS executor_conformance_test.cc
  DEPS mural::worker_client mural::coordinator_service LABELS system concurrency)
