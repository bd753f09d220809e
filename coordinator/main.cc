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
// TLS when --tls-cert/--tls-key are given; with --client-ca every client must also present
// a certificate that CA signed. A non-loopback address without TLS is refused unless
// --allow-insecure: tokens must not cross a network in clear. SIGINT/SIGTERM stop it;
// unfinished jobs resume on the next start.
#include <signal.h>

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
#include "base/grpc_tls.h"
#include "base/read_file.h"
#include "coordinator/service.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"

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

std::atomic<bool> stop_requested{false};
void OnSignal(int) { stop_requested = true; }

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("the MuRAL Cluster coordinator (see docs/coordinator.md)");
  mural::DashesToUnderscores(argc, argv);
  absl::ParseCommandLine(argc, argv);
  const std::string listen = absl::GetFlag(FLAGS_listen);
  const mural::TlsFiles tls{.ca = absl::GetFlag(FLAGS_client_ca),
                            .cert = absl::GetFlag(FLAGS_tls_cert),
                            .key = absl::GetFlag(FLAGS_tls_key)};
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      mural::ServerCredentialsFor(tls);
  if (!credentials.ok()) {
    std::cerr << "mural-coordinator: " << credentials.status().message() << "\n";
    return 2;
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
  if (options.rl_task_trials < 1 || options.task_trials < 1 || options.max_attempts < 1 ||
      absl::GetFlag(FLAGS_lease_seconds) < 1) {
    std::cerr << "mural-coordinator: --task-trials, --rl-task-trials, --max-attempts and "
                 "--lease-seconds must be at least 1\n";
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
    std::cerr << "mural-coordinator: cannot listen on " << listen << "\n";
    return 1;
  }
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::cout << "mural-coordinator: listening on " << host << ":" << port
            << (tls.any() ? " (TLS)" : "") << std::endl;

  signal(SIGINT, OnSignal);
  signal(SIGTERM, OnSignal);
  while (!stop_requested) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  coordinator.reset();  // joins the job threads; their jobs resume on the next start
  std::cout << "mural-coordinator: stopped" << std::endl;
  return 0;
}
