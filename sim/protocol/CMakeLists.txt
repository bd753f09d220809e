# The Soccer Server text protocol: message structs and codec -> mural_protocol.
# Agents link this without the simulator's physics.
mural_cc_library(NAME protocol
  SRCS sexpr.cc codec.cc commands.cc field.cc
  PUBLIC_DEPS absl::status absl::statusor absl::strings Eigen3::Eigen
)
