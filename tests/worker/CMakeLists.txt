mural_cc_test(NAME worker_trial_test SRCS trial_test.cc DEPS mural::worker LABELS sim)
