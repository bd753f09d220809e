mural_cc_test(NAME base_test SRCS base_test.cc DEPS mural::base LABELS unit)
