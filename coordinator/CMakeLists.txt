# The coordinator (DESIGN §4.6). Never links the simulator or the agents.
# -> mural_coordinator: the lease state machine, the SQLite store, jobs and their driver.
mural_cc_library(NAME coordinator
  SRCS lease_table.cc store.cc coordinator.cc remote_executor.cc metrics.cc
  PUBLIC_DEPS mural::base mural::metrics mural::experiment mural::proto SQLite::SQLite3 absl::status absl::statusor
    absl::strings absl::time absl::synchronization
  DEPS mural::log
)

mural_cc_library(NAME coordinator_service
  SRCS service.cc rpc_metrics.cc
  PUBLIC_DEPS mural::coordinator mural::proto_grpc
  DEPS mural::log
)

# The daemon.
mural_cc_binary(NAME mural-coordinator SRCS main.cc
  DEPS mural::coordinator_service mural::base mural::flags mural::log mural::grpc_tls mural::http
    gRPC::grpc++_reflection)
if(MURAL_TCMALLOC)
  # --no-as-needed: nothing calls tcmalloc by name; it replaces malloc by being loaded.
  target_link_libraries(mural-coordinator PRIVATE -Wl,--no-as-needed PkgConfig::TCMALLOC -Wl,--as-needed)
endif()
