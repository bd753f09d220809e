# Player agents: world model (agent/world), reactive action modules (agent/skills), and the
# UDP connection to a Soccer Server -> mural_agent. Sees the world through sim/protocol only.
mural_cc_library(NAME agent
  SRCS
    world/localization.cc
    world/velocity.cc
    world/world_model.cc
    skills/skills.cc
    skills/more_skills.cc
    learning/geometry.cc
    learning/similarity.cc
    learning/selection.cc
    learning/search.cc
    learning/matching.cc
    learning/plan_agent.cc
    udp_socket.cc
    connection.cc
    trainer.cc
  PUBLIC_DEPS mural::protocol mural::plans Eigen3::Eigen absl::status absl::statusor absl::strings
)
