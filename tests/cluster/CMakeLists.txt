# The coordinator, workers and `mural job` as real processes on loopback.
mural_cc_test(NAME cluster_test SRCS cluster_test.cc DEPS mural::coordinator mural::proto_grpc
  LABELS system concurrency)
target_compile_definitions(cluster_test PRIVATE
  MURAL_BIN="$<TARGET_FILE:mural>"
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(cluster_test mural mural-coordinator mural-worker)
# The daemons' flags: help, ranges and usage errors, as real processes.
mural_cc_test(NAME daemon_flags_test SRCS daemon_flags_test.cc DEPS absl::strings
  LABELS system concurrency)
target_compile_definitions(daemon_flags_test PRIVATE
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(daemon_flags_test mural-coordinator mural-worker)
# The daemons' logs: --log-level on real processes, the ready lines at every level.
mural_cc_test(NAME daemon_log_test SRCS daemon_log_test.cc DEPS absl::strings
  LABELS system concurrency)
target_compile_definitions(daemon_log_test PRIVATE
  MURAL_BIN="$<TARGET_FILE:mural>"
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(daemon_log_test mural mural-coordinator mural-worker)
