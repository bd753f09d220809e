mural_cc_test(NAME base_test SRCS base_test.cc DEPS mural::base LABELS unit)
mural_cc_test(NAME base_tsan_mutex_test SRCS tsan_mutex_test.cc DEPS absl::synchronization
  LABELS unit concurrency)
mural_cc_test(NAME base_json_test SRCS json_test.cc DEPS mural::json LABELS unit)
mural_cc_test(NAME base_read_file_test SRCS read_file_test.cc DEPS mural::base LABELS unit)
mural_cc_test(NAME base_grpc_tls_test SRCS grpc_tls_test.cc DEPS mural::grpc_tls LABELS unit)
mural_cc_test(NAME base_flags_test SRCS flags_test.cc DEPS mural::flags LABELS unit)
mural_cc_test(NAME base_status_matchers_test SRCS status_matchers_test.cc
  DEPS absl::status absl::statusor absl::strings LABELS unit)
mural_cc_test(NAME base_log_test SRCS log_test.cc DEPS mural::log mural::flags LABELS unit)
mural_cc_test(NAME base_cpu_quota_test SRCS cpu_quota_test.cc DEPS mural::base LABELS unit)
mural_cc_test(NAME base_metrics_test SRCS metrics_test.cc DEPS mural::metrics
  LABELS unit concurrency)
mural_cc_test(NAME base_http_server_test SRCS http_server_test.cc
  DEPS mural::http PkgConfig::CppHttplib absl::strings LABELS unit concurrency)
