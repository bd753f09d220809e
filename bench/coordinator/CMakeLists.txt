mural_cc_binary(NAME coordinator_bench SRCS coordinator_bench.cc DEPS mural::experiment mural::proto_grpc mural::flags)
