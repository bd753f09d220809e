# Plan trials on an arena's field, and the local pool that runs them -> mural_worker.
mural_cc_library(NAME worker
  SRCS trial.cc pool_executor.cc
  PUBLIC_DEPS mural::arena mural::agent mural::sim mural::experiment
  DEPS mural::base absl::synchronization
)

# The worker's side of the cluster protocol (register, lease, run, renew, report)
# -> mural_worker_client, and the daemon around it.
mural_cc_library(NAME worker_client
  SRCS client.cc
  PUBLIC_DEPS mural::worker mural::base mural::proto_grpc absl::synchronization absl::time
  DEPS mural::log
)
mural_cc_binary(NAME mural-worker SRCS daemon.cc
  DEPS mural::worker_client mural::base mural::flags mural::log mural::grpc_tls mural::metrics
    mural::http)
