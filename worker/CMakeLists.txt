# Trials: the simulator and agents joined in one thread -> mural_worker.
mural_cc_library(NAME worker
  SRCS in_process_connection.cc field.cc skill_trials.cc trial.cc pool_executor.cc
  PUBLIC_DEPS mural::agent mural::sim mural::experiment
)

# The worker daemon.
mural_cc_binary(NAME mural-worker SRCS daemon.cc
  DEPS mural::worker mural::base mural::flags mural::proto_grpc mural::grpc_tls absl::synchronization)
