# Experiment specs and scenarios (later: the phase driver, RL rounds, statistics, the report)
# -> mural_experiment. Never links the simulator or the agents: the coordinator uses it too.
mural_cc_library(NAME experiment
  SRCS spec.cc
  PUBLIC_DEPS mural::plans mural::proto absl::status absl::statusor absl::strings
)
