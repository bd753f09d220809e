mural_cc_binary(NAME coordinator_bench SRCS coordinator_bench.cc DEPS mural::coordinator_service mural::experiment mural::log)
