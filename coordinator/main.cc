// mural-coordinator: the cluster's coordinator. Serves UserService and WorkerService (and the
// standard health service and server reflection) on --listen, keeps its state in --db.
//
//   mural-coordinator --listen 127.0.0.1:7400 --db state.db
//       --user-token-file user.token --worker-token-file worker.token
//
//   mural-coordinator --listen 0.0.0.0:7400 --db state.db ... --tls-cert server.pem
//       --tls-key server.key [--client-ca clients-ca.pem]
//
// Prints "mural-coordinator: listening on ADDR" once serving (with port 0: the port it got).
// The health service is open to all (probes carry no token); server reflection is served
// only with --reflection. Job limits and the worker registry's bounds are flags (--help).
// TLS when --tls-cert/--tls-key are given; with --client-ca every client must also present
// a certificate that CA signed. A non-loopback address without TLS is refused unless
// --allow-insecure: tokens must not cross a network in clear. SIGINT/SIGTERM stop it;
// unfinished jobs resume on the next start.

#include <atomic>
#include <cstring>
#include <fstream>
#include <iostream>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "base/dashed_flags.h"
#include "base/flags_help.h"
#include "base/grpc_tls.h"
#include "base/read_file.h"
#include "base/stop_signal.h"
#include "coordinator/service.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"

ABSL_FLAG(std::string, listen, "127.0.0.1:7400",
          "HOST:PORT to serve on (beyond loopback only with TLS or --allow-insecure)");
ABSL_FLAG(std::string, db, "", "SQLite file holding jobs and results (required)");
ABSL_FLAG(std::string, user_token_file, "", "file whose first line is the user token");
ABSL_FLAG(std::string, worker_token_file, "", "file whose first line is the worker token");
ABSL_FLAG(int, lease_seconds, 20, "task lease length");
ABSL_FLAG(int, max_attempts, 5, "leases a task may lose before its job fails");
ABSL_FLAG(int, task_trials, 8, "training, retrieval or search trials in one task");
ABSL_FLAG(int, rl_task_trials, 200, "trials of an RL chain in one task (whole rounds)");
ABSL_FLAG(std::string, tls_cert, "", "PEM certificate chain: serve TLS (with --tls-key)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls-cert");
ABSL_FLAG(std::string, client_ca, "", "PEM CA: clients must present a certificate it signed");
ABSL_FLAG(bool, allow_insecure, false, "serve plaintext on a non-loopback address");
ABSL_FLAG(bool, reflection, false, "serve gRPC server reflection (to anyone who can connect)");
ABSL_FLAG(int64_t, max_trials_per_phase, mural::experiment::Limits().max_trials_per_phase,
          "a job's trials of one phase, all opponent counts, after --scale");
ABSL_FLAG(int64_t, max_trials, mural::experiment::Limits().max_trials,
          "a job's trials of all phases");
ABSL_FLAG(int, max_cycle_limit, mural::experiment::Limits().max_cycle_limit,
          "the largest cycle_limit a spec may set");
ABSL_FLAG(int64_t, max_spec_bytes, mural::experiment::Limits().max_spec_bytes,
          "the largest spec a job may send");
ABSL_FLAG(int64_t, max_plan_bytes, mural::experiment::Limits().max_plan_bytes,
          "the largest plan a job may send");
ABSL_FLAG(int, worker_expiry_seconds, 120, "forget a worker not heard from for this long");
ABSL_FLAG(int, max_workers, 10000, "workers registered at once");
ABSL_FLAG(int, max_counted_cores, 256, "the most cores a worker's claim weighs in the lease split");

namespace {

absl::StatusOr<std::string> ReadToken(const std::string& path) {
  absl::StatusOr<std::string> line = mural::ReadFirstLine(path);
  if (!line.ok()) return line.status();
  const std::string token = *std::move(line);
  if (token.size() < 16) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": a token needs at least 16 characters"));
  }
  return token;
}

// Linking gRPC's reflection library registers its plugin with every ServerBuilder (a static
// initializer): without --reflection this option takes it out again.
class WithoutReflection : public grpc::ServerBuilderOption {
 public:
  void UpdateArguments(grpc::ChannelArguments*) override {}
  void UpdatePlugins(std::vector<std::unique_ptr<grpc::ServerBuilderPlugin>>* plugins) override {
    std::erase_if(*plugins, [](const std::unique_ptr<grpc::ServerBuilderPlugin>& p) {
      return p->name() == "proto_server_reflection";
    });
  }
};

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("the MuRAL Cluster coordinator (see docs/coordinator.md)");
  mural::DashesToUnderscores(argc, argv);
  mural::ExitOnHelp(argc, argv);
  absl::ParseCommandLine(argc, argv);
  const std::string listen = absl::GetFlag(FLAGS_listen);
  const mural::TlsFiles tls{.ca = absl::GetFlag(FLAGS_client_ca),
                            .cert = absl::GetFlag(FLAGS_tls_cert),
                            .key = absl::GetFlag(FLAGS_tls_key)};
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      mural::ServerCredentialsFor(tls);
  if (!credentials.ok()) {
    std::cerr << "mural-coordinator: cannot serve TLS: " << credentials.status().message() << "\n";
    return 2;
  }
  if (!tls.cert.empty()) {
    if (absl::StatusOr<absl::Time> expiry = mural::CertificateNotAfter(tls.cert);
        expiry.ok() && *expiry < absl::Now()) {
      std::cerr << "mural-coordinator: warning: " << tls.cert << " expired on "
                << absl::FormatTime("%Y-%m-%d %H:%M:%S UTC", *expiry, absl::UTCTimeZone())
                << ": clients will refuse it\n";
    }
  }
  if (!tls.any() && !mural::IsLoopbackAddress(listen) && !absl::GetFlag(FLAGS_allow_insecure)) {
    std::cerr << "mural-coordinator: " << listen
              << " is not a loopback address: give --tls-cert and --tls-key (tokens must not "
                 "cross a network in clear), or --allow-insecure\n";
    return 2;
  }
  if (absl::GetFlag(FLAGS_db).empty() || absl::GetFlag(FLAGS_user_token_file).empty() ||
      absl::GetFlag(FLAGS_worker_token_file).empty()) {
    std::cerr
        << "mural-coordinator: --db, --user-token-file and --worker-token-file are required\n";
    return 2;
  }
  mural::coordinator::Tokens tokens;
  for (auto [path, out] : {std::pair{absl::GetFlag(FLAGS_user_token_file), &tokens.user},
                           std::pair{absl::GetFlag(FLAGS_worker_token_file), &tokens.worker}}) {
    absl::StatusOr<std::string> t = ReadToken(path);
    if (!t.ok()) {
      std::cerr << "mural-coordinator: " << t.status().message() << "\n";
      return 2;
    }
    *out = *t;
  }
  if (tokens.user == tokens.worker) {
    std::cerr << "mural-coordinator: the user and worker tokens must differ\n";
    return 2;
  }
  absl::StatusOr<std::unique_ptr<mural::coordinator::Store>> store =
      mural::coordinator::Store::Open(absl::GetFlag(FLAGS_db));
  if (!store.ok()) {
    std::cerr << "mural-coordinator: " << store.status().message() << "\n";
    return 1;
  }
  mural::coordinator::Coordinator::Options options;
  options.lease = absl::Seconds(absl::GetFlag(FLAGS_lease_seconds));
  options.max_attempts = absl::GetFlag(FLAGS_max_attempts);
  options.rl_task_trials = absl::GetFlag(FLAGS_rl_task_trials);
  options.task_trials = absl::GetFlag(FLAGS_task_trials);
  options.limits.max_trials_per_phase = absl::GetFlag(FLAGS_max_trials_per_phase);
  options.limits.max_trials = absl::GetFlag(FLAGS_max_trials);
  options.limits.max_cycle_limit = absl::GetFlag(FLAGS_max_cycle_limit);
  options.limits.max_spec_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_max_spec_bytes));
  options.limits.max_plan_bytes = static_cast<size_t>(absl::GetFlag(FLAGS_max_plan_bytes));
  options.worker_expiry = absl::Seconds(absl::GetFlag(FLAGS_worker_expiry_seconds));
  options.max_workers = absl::GetFlag(FLAGS_max_workers);
  options.max_counted_cores = absl::GetFlag(FLAGS_max_counted_cores);
  if (options.rl_task_trials < 1 || options.task_trials < 1 || options.max_attempts < 1 ||
      absl::GetFlag(FLAGS_lease_seconds) < 1 || options.limits.max_trials_per_phase < 1 ||
      options.limits.max_trials < 1 || options.limits.max_cycle_limit < 1 ||
      absl::GetFlag(FLAGS_max_spec_bytes) < 1 || absl::GetFlag(FLAGS_max_plan_bytes) < 1 ||
      absl::GetFlag(FLAGS_worker_expiry_seconds) < 1 || options.max_workers < 1 ||
      options.max_counted_cores < 1) {
    std::cerr << "mural-coordinator: --task-trials, --rl-task-trials, --max-attempts, "
                 "--lease-seconds and every --max-* and --worker-expiry-seconds must be at "
                 "least 1\n";
    return 2;
  }
  // The lease split counts a worker as leasing for two leases: it must not be forgotten first.
  if (options.worker_expiry < 2 * options.lease) {
    std::cerr << "mural-coordinator: --worker-expiry-seconds must be at least twice "
                 "--lease-seconds\n";
    return 2;
  }
  auto coordinator = std::make_unique<mural::coordinator::Coordinator>(store->get(), options);
  if (absl::Status s = coordinator->ResumeJobs(); !s.ok()) {
    std::cerr << "mural-coordinator: " << s.message() << "\n";
    return 1;
  }
  mural::coordinator::UserServiceImpl users(coordinator.get(), tokens);
  mural::coordinator::WorkerServiceImpl workers(coordinator.get(), tokens);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  if (!absl::GetFlag(FLAGS_reflection)) builder.SetOption(std::make_unique<WithoutReflection>());
  int port = 0;
  builder.AddListeningPort(listen, *credentials, &port);
  builder.RegisterService(&users);
  builder.RegisterService(&workers);
  builder.SetMaxReceiveMessageSize(128 << 20);
  builder.SetMaxSendMessageSize(128 << 20);
  // Keepalive: agree with the clients' 30 s pings; tolerate them without calls in flight.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 30000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 20000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) {
    std::cerr << "mural-coordinator: cannot listen on " << listen
              << " (the port is taken, or the address is not this machine's)\n";
    return 1;
  }
  mural::InstallStopSignals();
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::cout << "mural-coordinator: listening on " << host << ":" << port
            << (tls.any() ? " (TLS)" : "") << std::endl;

  while (!mural::StopRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  coordinator.reset();  // joins the job threads; their jobs resume on the next start
  std::cout << "mural-coordinator: stopped" << std::endl;
  return 0;
}
