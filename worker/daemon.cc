// mural-worker: a worker node, the flags and the channel around a WorkerClient
// (worker/client.h: register, lease, run, renew, report). SIGTERM/SIGINT: stop leasing,
// finish what it holds, exit.
//
//   mural-worker --coordinator 127.0.0.1:7400 --token-file worker.token --threads 2
//   mural-worker --coordinator coord.example:7400 --token-file worker.token --tls-ca ca.pem
#include <unistd.h>

#include <iostream>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "base/dashed_flags.h"
#include "base/flags_help.h"
#include "base/grpc_tls.h"
#include "base/read_file.h"
#include "base/stop_signal.h"
#include "grpcpp/grpcpp.h"
#include "mural/v1/cluster.grpc.pb.h"
#include "worker/client.h"

ABSL_FLAG(std::string, coordinator, "127.0.0.1:7400", "the coordinator's HOST:PORT");
ABSL_FLAG(std::string, token_file, "", "file whose first line is the worker token (required)");
ABSL_FLAG(int, threads, 0, "trial threads (default: the machine's cores)");
ABSL_FLAG(std::string, name, "", "this worker's name (default: the host name)");
ABSL_FLAG(std::string, tls_ca, "", "PEM CA of the coordinator's certificate: connect with TLS");
ABSL_FLAG(std::string, tls_cert, "", "PEM client certificate (a coordinator with --client-ca)");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls-cert");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("a MuRAL Cluster worker (see docs/coordinator.md)");
  mural::DashesToUnderscores(argc, argv);
  mural::ExitOnHelp(argc, argv);
  absl::ParseCommandLine(argc, argv);
  absl::StatusOr<std::string> token_line = mural::ReadFirstLine(absl::GetFlag(FLAGS_token_file));
  if (!token_line.ok() || token_line->empty()) {
    std::cerr << "mural-worker: --token-file FILE with the worker token is required\n";
    return 2;
  }
  std::string token = *std::move(token_line);
  int threads = absl::GetFlag(FLAGS_threads);
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string name = absl::GetFlag(FLAGS_name);
  if (name.empty()) {
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    name = host;
  }
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 30000);
  args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
  args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  args.SetMaxReceiveMessageSize(128 << 20);
  args.SetMaxSendMessageSize(128 << 20);
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      mural::ChannelCredentialsFor({.ca = absl::GetFlag(FLAGS_tls_ca),
                                    .cert = absl::GetFlag(FLAGS_tls_cert),
                                    .key = absl::GetFlag(FLAGS_tls_key)});
  if (!credentials.ok()) {
    std::cerr << "mural-worker: " << credentials.status().message() << "\n";
    return 2;
  }
  mural::worker::WorkerClient worker(mural::v1::WorkerService::NewStub(grpc::CreateCustomChannel(
                                         absl::GetFlag(FLAGS_coordinator), *credentials, args)),
                                     {.token = token, .name = name, .threads = threads});
  mural::InstallStopSignals();
  if (!worker.Register()) return mural::StopRequested() ? 0 : 1;
  std::cout << "mural-worker: registered with " << absl::GetFlag(FLAGS_coordinator) << ", "
            << threads << " threads" << std::endl;
  worker.Serve();
  std::cout << "mural-worker: stopped" << std::endl;
  return 0;
}
