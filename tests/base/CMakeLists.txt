mural_cc_test(NAME base_test SRCS base_test.cc DEPS mural::base LABELS unit)
mural_cc_test(NAME base_tsan_mutex_test SRCS tsan_mutex_test.cc DEPS absl::synchronization LABELS unit concurrency)
