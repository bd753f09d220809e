mural_cc_test(NAME agent_localization_test SRCS localization_test.cc DEPS mural::agent LABELS unit)
mural_cc_test(NAME agent_velocity_test SRCS velocity_test.cc DEPS mural::agent LABELS unit)
mural_cc_test(NAME agent_world_model_test SRCS world_model_test.cc DEPS mural::agent mural::sim mural::arena
  LABELS sim)
# One test file per skill of agent/skills/, in one binary; the skills play on a skill arena.
mural_cc_test(NAME agent_skills_test
  SRCS
    skills/goto_position_test.cc
    skills/goto_area_test.cc
    skills/goto_ball_test.cc
    skills/intercept_ball_test.cc
    skills/pass_ball_test.cc
    skills/dribble_ball_test.cc
    skills/turn_ball_test.cc
    skills/guard_goal_test.cc
    skills/locate_ball_test.cc
    skills/scan_field_test.cc
    skills/opponent_behaviour_test.cc
  DEPS mural::arena LABELS sim)
mural_cc_test(NAME agent_learning_test SRCS learning_test.cc DEPS mural::agent mural::plans LABELS unit)
# The trainer client over real UDP against a scripted server peer on loopback.
mural_cc_test(NAME agent_trainer_test SRCS trainer_test.cc DEPS mural::agent LABELS unit)
