# The `mural` command.
mural_cc_library(NAME cli_commands
  SRCS command.cc progress.cc local_job.cc plan_commands.cc sim_commands.cc bench_commands.cc agent_commands.cc trial_command.cc run_command.cc spec_commands.cc job_commands.cc cluster_command.cc
  PUBLIC_DEPS mural::plans mural::sim mural::arena mural::worker mural::proto_grpc mural::grpc_tls mural::flags
  DEPS mural::base mural::json mural::log absl::strings absl::str_format protobuf::libprotobuf
)
mural_cc_binary(NAME mural SRCS main.cc DEPS mural::cli_commands mural::flags)
