# Small shared pieces with no MuRAL dependencies.
# -> mural_grpc_tls: gRPC credentials from PEM files, and what counts as loopback.
mural_cc_library(NAME grpc_tls
  SRCS grpc_tls.cc
  PUBLIC_DEPS gRPC::grpc++ absl::statusor absl::strings
)
