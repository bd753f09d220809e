mural_cc_test(NAME coordinator_lease_table_test SRCS lease_table_test.cc DEPS mural::coordinator LABELS unit concurrency)
mural_cc_test(NAME coordinator_store_test SRCS store_test.cc DEPS mural::coordinator LABELS unit concurrency)
mural_cc_test(NAME coordinator_test SRCS coordinator_test.cc DEPS mural::coordinator mural::worker LABELS system concurrency)
mural_cc_test(NAME coordinator_hardening_test SRCS coordinator_hardening_test.cc
  DEPS mural::coordinator LABELS system concurrency)
mural_cc_test(NAME coordinator_metrics_test SRCS metrics_test.cc DEPS mural::coordinator
  LABELS system concurrency)
