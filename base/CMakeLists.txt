# Small shared pieces with no MuRAL dependencies.
# -> mural_base: reading input files safely (read_file.h); status_macros.h and
#    dashed_flags.h are header-only.
mural_cc_library(NAME base
  SRCS read_file.cc
  PUBLIC_DEPS absl::status absl::statusor absl::strings
)

# -> mural_grpc_tls: gRPC credentials from PEM files, and what counts as loopback.
mural_cc_library(NAME grpc_tls
  SRCS grpc_tls.cc
  PUBLIC_DEPS mural::base gRPC::grpc++ absl::statusor absl::strings
)
