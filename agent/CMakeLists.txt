# Player agents: world model (agent/world), reactive action modules (agent/skills), and the
# UDP connection to a Soccer Server -> mural_agent. Sees the world through sim/protocol only.
mural_cc_library(NAME agent
  SRCS
    world/localization.cc
    world/velocity.cc
    world/world_model.cc
    skills/general_modules.cc
    skills/agenda.cc
    skills/goto_position.cc
    skills/goto_area.cc
    skills/goto_ball.cc
    skills/intercept_ball.cc
    skills/receive_pass.cc
    skills/pass_ball.cc
    skills/dribble_ball.cc
    skills/turn_ball.cc
    skills/follow_ball.cc
    skills/guard_goal.cc
    skills/locate_ball.cc
    skills/scan_field.cc
    skills/look_around.cc
    skills/watch_ball.cc
    skills/opponent_behaviour.cc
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
              absl::time
)
