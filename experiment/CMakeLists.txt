# Experiment specs and scenarios, the phase driver with RL rounds, statistics and the report
# -> mural_experiment. Never links the simulator or the agents: the coordinator uses it too.
mural_cc_library(NAME experiment
  SRCS states.cc spec.cc trial_result.cc driver.cc limits.cc statistics.cc report.cc dissertation.cc
  PUBLIC_DEPS mural::plans mural::proto absl::status absl::statusor absl::strings
  DEPS mural::base mural::json Boost::headers
)
