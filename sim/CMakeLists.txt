# The soccer simulator -> mural_sim (physics, sensors, trainer, trace replay);
# its wire protocol -> mural_protocol (sim/protocol), which agents link alone.
add_subdirectory(protocol)

mural_cc_library(NAME sim
  SRCS params.cc world.cc trace.cc game_log.cc udp_server.cc
  PUBLIC_DEPS mural::protocol Eigen3::Eigen absl::status absl::statusor absl::strings absl::time absl::flat_hash_set
  DEPS mural::base
)
