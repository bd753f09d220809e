mural_cc_test(NAME coordinator_lease_table_test SRCS lease_table_test.cc DEPS mural::coordinator LABELS unit concurrency)
mural_cc_test(NAME coordinator_store_test SRCS store_test.cc DEPS mural::coordinator LABELS unit concurrency)
mural_cc_test(NAME coordinator_test SRCS coordinator_test.cc DEPS mural::coordinator mural::worker LABELS system concurrency)
mural_cc_test(NAME coordinator_hardening_test SRCS coordinator_hardening_test.cc
  DEPS mural::coordinator LABELS system concurrency)
mural_cc_test(NAME coordinator_metrics_test SRCS metrics_test.cc DEPS mural::coordinator
  LABELS system concurrency)
mural_cc_test(NAME coordinator_rate_series_test SRCS rate_series_test.cc DEPS mural::coordinator
  LABELS unit)
# The dashboard's HTTP API on a real loopback listener: auth rules, CSRF, sessions, JSON.
mural_cc_test(NAME coordinator_dashboard_test SRCS dashboard_test.cc
  DEPS mural::coordinator_web PkgConfig::CppHttplib LABELS unit concurrency)
# The gRPC UserService's token roles (user, viewer, worker) over real gRPC on loopback.
mural_cc_test(NAME coordinator_service_test SRCS service_test.cc DEPS mural::coordinator_service
  LABELS unit concurrency)
