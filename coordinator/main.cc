// mural-coordinator: the cluster's coordinator. Serves UserService and WorkerService (and the
// standard health service and server reflection) on --listen, keeps its state in --db.
//
//   mural-coordinator --listen 127.0.0.1:7400 --db state.db
//       --user-token-file user.token --worker-token-file worker.token
//
//   mural-coordinator --listen 0.0.0.0:7400 --db state.db ... --tls-cert server.pem
//       --tls-key server.key [--client-ca clients-ca.pem]
//
// Prints "mural-coordinator: listening on ADDR" on stdout once serving (with port 0: the port
// it got), whatever --log-level says; its log (base/log.h) goes to stderr.
// --health-listen HOST:PORT adds a plaintext port with the health service alone (no user or
// worker service, no token, no TLS), for probes such as Kubernetes' gRPC probes, which
// cannot present either; it prints "mural-coordinator: health on ADDR" after the line above.
// The health service is open to all (probes carry no token); server reflection is served
// only with --reflection. Job limits and the worker registry's bounds are flags (--help).
// TLS when --tls-cert/--tls-key are given; with --client-ca every client must also present
// a certificate that CA signed. A non-loopback address without TLS is refused unless
// --allow-insecure: tokens must not cross a network in clear. SIGINT/SIGTERM stop it;
// unfinished jobs resume on the next start.
// --http-listen HOST:PORT (default 127.0.0.1:7401; "off": none) serves HTTP beside gRPC:
// Prometheus metrics at /metrics (no token; docs/monitoring.md), the dashboard at / and
// its JSON API at /api/v1/ (the user or viewer token; coordinator/dashboard.h), HTTPS with the same
// --tls-cert/--tls-key, and the same loopback rule as --listen. It prints
// "mural-coordinator: http on ADDR" (with port 0: the port it got) after the lines above.

#include <atomic>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "base/flags.h"
#include "base/grpc_tls.h"
#include "base/http_server.h"
#include "base/log.h"
#include "base/metrics.h"
#include "base/read_file.h"
#include "base/status_macros.h"
#include "base/stop_signal.h"
#include "coordinator/dashboard.h"
#include "coordinator/metrics.h"
#include "coordinator/rpc_metrics.h"
#include "coordinator/service.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/grpcpp.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/impl/server_builder_option.h"
#include "grpcpp/impl/server_builder_plugin.h"

namespace {

absl::StatusOr<std::string> ReadToken(const std::string& path) {
  MURAL_ASSIGN_OR_RETURN(const std::string token, mural::ReadFirstLine(path));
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

// The daemon's flags. Job limits and the worker registry's bounds go straight into the
// coordinator's options, whose defaults are the flags' defaults.
struct Flags {
  std::string listen = "127.0.0.1:7400";
  std::string health_listen;                   // "": no separate health port
  std::string http_listen = "127.0.0.1:7401";  // "off": no HTTP
  std::string db, user_token_file, worker_token_file;
  std::string backup;             // copy db here and exit
  std::string viewer_token_file;  // "": no viewer role
  std::string tls_cert, tls_key, client_ca;
  bool allow_insecure = false;
  bool reflection = false;
  int lease_seconds = 20;
  int worker_expiry_seconds = 120;
  spdlog::level::level_enum log_level = spdlog::level::info;
  mural::coordinator::Coordinator::Options options;
};

void DefineFlags(CLI::App& app, Flags& f) {
  using mural::flags::AddInteger;
  using mural::flags::AtLeast;
  mural::coordinator::Coordinator::Options& o = f.options;
  mural::experiment::Limits& l = o.limits;
  app.add_option("--listen", f.listen,
                 "where to serve (beyond loopback only with TLS or --allow-insecure)")
      ->type_name("HOST:PORT")
      ->capture_default_str();
  app.add_option("--health-listen", f.health_listen,
                 "also serve the gRPC health service alone here, in plaintext (for probes)")
      ->type_name("HOST:PORT");
  app.add_option("--http-listen", f.http_listen,
                 "serve HTTP here: /metrics for Prometheus, the dashboard at / (beyond loopback "
                 "only with TLS or --allow-insecure; off: none)")
      ->type_name("HOST:PORT")
      ->check(mural::flags::HostPortOr("off"))
      ->capture_default_str();
  app.add_option("--db", f.db, "SQLite file holding jobs and results")
      ->required()
      ->type_name("FILE");
  app.add_option("--user-token-file", f.user_token_file,
                 "file whose first line is the user token (required to serve)")
      ->type_name("FILE");
  app.add_option("--worker-token-file", f.worker_token_file,
                 "file whose first line is the worker token (required to serve)")
      ->type_name("FILE");
  app.add_option("--backup", f.backup,
                 "copy --db to this new file with SQLite's online backup (safe while a "
                 "coordinator runs on it), print what it holds, and exit")
      ->type_name("FILE");
  app.add_option("--viewer-token-file", f.viewer_token_file,
                 "file whose first line is the viewer token: read-only access to jobs, workers, "
                 "reports and downloads (gRPC and the dashboard); none if not given")
      ->type_name("FILE");
  AddInteger(app, "--lease-seconds", f.lease_seconds, "task lease length", true)->check(AtLeast(1));
  AddInteger(app, "--max-attempts", o.max_attempts, "leases a task may lose before its job fails",
             true)
      ->check(AtLeast(1));
  AddInteger(app, "--task-trials", o.task_trials,
             "training, retrieval or search trials in one task", true)
      ->check(AtLeast(1));
  AddInteger(app, "--rl-task-trials", o.rl_task_trials,
             "trials of an RL chain in one task (whole rounds)", true)
      ->check(AtLeast(1));
  app.add_option("--tls-cert", f.tls_cert, "PEM certificate chain: serve TLS (with --tls-key)")
      ->type_name("FILE");
  app.add_option("--tls-key", f.tls_key, "PEM private key of --tls-cert")->type_name("FILE");
  app.add_option("--client-ca", f.client_ca, "PEM CA: clients must present a certificate it signed")
      ->type_name("FILE");
  app.add_flag("--allow-insecure", f.allow_insecure, "serve plaintext on a non-loopback address");
  app.add_flag("--reflection", f.reflection,
               "serve gRPC server reflection (to anyone who can connect)");
  AddInteger(app, "--max-trials-per-phase", l.max_trials_per_phase,
             "a job's trials of one phase, all opponent counts, after --scale", true)
      ->check(AtLeast<int64_t>(1));
  AddInteger(app, "--max-trials", l.max_trials, "a job's trials of all phases", true)
      ->check(AtLeast<int64_t>(1));
  AddInteger(app, "--max-cycle-limit", l.max_cycle_limit, "the largest cycle_limit a spec may set",
             true)
      ->check(AtLeast(1));
  AddInteger(app, "--max-spec-bytes", l.max_spec_bytes, "the largest spec a job may send", true)
      ->check(AtLeast<size_t>(1));
  AddInteger(app, "--max-plan-bytes", l.max_plan_bytes, "the largest plan a job may send", true)
      ->check(AtLeast<size_t>(1));
  AddInteger(app, "--worker-expiry-seconds", f.worker_expiry_seconds,
             "forget a worker not heard from for this long (at least twice --lease-seconds)", true)
      ->check(AtLeast(1));
  AddInteger(app, "--max-workers", o.max_workers, "workers registered at once", true)
      ->check(AtLeast(1));
  AddInteger(app, "--max-counted-cores", o.max_counted_cores,
             "the most cores a worker's claim weighs in the lease split", true)
      ->check(AtLeast(1));
  mural::log::AddLevelFlag(app, f.log_level);
}

// Plaintext beyond loopback only with --allow-insecure (said why when not).
bool MayListen(const Flags& f, const mural::TlsFiles& tls, const std::string& address,
               const char* flag) {
  if (tls.any() || mural::IsLoopbackAddress(address) || f.allow_insecure) return true;
  spdlog::error(
      "{} {} is not a loopback address: give --tls-cert and --tls-key (tokens must not cross a "
      "network in clear), or --allow-insecure",
      flag, address);
  return false;
}

// The server's credentials from the TLS flags, with a warning for an expired certificate;
// nullptr (having said why) when they are unusable or plaintext would leave loopback.
std::shared_ptr<grpc::ServerCredentials> Credentials(const Flags& f, const mural::TlsFiles& tls) {
  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials =
      mural::ServerCredentialsFor(tls);
  if (!credentials.ok()) {
    spdlog::error("cannot serve TLS: {}", credentials.status().message());
    return nullptr;
  }
  if (!tls.cert.empty()) {
    if (absl::StatusOr<absl::Time> expiry = mural::CertificateNotAfter(tls.cert);
        expiry.ok() && *expiry < absl::Now()) {
      spdlog::warn("{} expired on {}: clients will refuse it", tls.cert,
                   absl::FormatTime("%Y-%m-%d %H:%M:%S UTC", *expiry, absl::UTCTimeZone()));
    }
  }
  if (!MayListen(f, tls, f.listen, "--listen")) return nullptr;
  return *credentials;
}

// The tokens, read from their files (the viewer's only if given); they must differ.
std::optional<mural::coordinator::Tokens> LoadTokens(const Flags& f) {
  mural::coordinator::Tokens tokens;
  for (auto [path, out] :
       {std::pair{f.user_token_file, &tokens.user}, std::pair{f.worker_token_file, &tokens.worker},
        std::pair{f.viewer_token_file, &tokens.viewer}}) {
    if (path.empty()) continue;
    absl::StatusOr<std::string> t = ReadToken(path);
    if (!t.ok()) {
      spdlog::error("{}", t.status().message());
      return std::nullopt;
    }
    *out = *t;
  }
  if (tokens.user == tokens.worker || tokens.viewer == tokens.user ||
      tokens.viewer == tokens.worker) {
    spdlog::error("the user, worker and viewer tokens must differ");
    return std::nullopt;
  }
  return tokens;
}

// The gRPC server with both services, health on, reflection only when asked; `port` gets
// the port it listens on.
std::unique_ptr<grpc::Server> StartServer(const Flags& f,
                                          const std::shared_ptr<grpc::ServerCredentials>& creds,
                                          grpc::Service* users, grpc::Service* workers,
                                          mural::coordinator::CoordinatorMetrics* metrics,
                                          int* port) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  if (!f.reflection) builder.SetOption(std::make_unique<WithoutReflection>());
  builder.AddListeningPort(f.listen, creds, port);
  builder.RegisterService(users);
  builder.RegisterService(workers);
  // Threads that handled a call stay for the next one rather than exit (gRPC keeps two
  // polling by default): a thousand workers' calls otherwise cost a thread creation each.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS, 64);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(mural::coordinator::RpcMetricsInterceptor(&metrics->rpc_seconds()));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  builder.SetMaxReceiveMessageSize(128 << 20);
  builder.SetMaxSendMessageSize(128 << 20);
  // Keepalive: agree with the clients' 30 s pings; tolerate them without calls in flight.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 30000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 20000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  return builder.BuildAndStart();
}

// What this start runs with, for an operator reading the log after the fact.
void LogSettings(const Flags& f, const mural::TlsFiles& tls) {
  const mural::coordinator::Coordinator::Options& o = f.options;
  const mural::experiment::Limits& l = o.limits;
  spdlog::debug(
      "leases of {} s, {} per task; tasks of {} trials, {} in RL; workers forgotten after {} s, "
      "at most {}, counted up to {} cores",
      f.lease_seconds, o.max_attempts, o.task_trials, o.rl_task_trials, f.worker_expiry_seconds,
      o.max_workers, o.max_counted_cores);
  spdlog::debug(
      "job limits: {} trials per phase, {} in all, cycle limit {}, spec {} bytes, plan {} bytes",
      l.max_trials_per_phase, l.max_trials, l.max_cycle_limit, l.max_spec_bytes, l.max_plan_bytes);
  spdlog::debug("{}; reflection {}",
                !tls.any()       ? "plaintext"
                : tls.ca.empty() ? "TLS"
                                 : "TLS, client certificates required",
                f.reflection ? "on" : "off");
}
// The plaintext server of --health-listen: grpc.health.v1 only (the default health service,
// enabled before any server is built), nothing a token guards, so no TLS is needed.
// gRPC refuses to build a server without a service of its own unless it has a polled
// completion queue: one is added and polled, though nothing is ever queued on it.
class HealthServer {
 public:
  // Listening, with the port it got; nullptr when it cannot listen on `address`.
  static std::unique_ptr<HealthServer> Start(const std::string& address, int* port) {
    auto h = std::unique_ptr<HealthServer>(new HealthServer);
    grpc::ServerBuilder builder;
    builder.SetOption(std::make_unique<WithoutReflection>());
    builder.AddListeningPort(address, grpc::InsecureServerCredentials(), port);
    h->cq_ = builder.AddCompletionQueue();
    h->server_ = builder.BuildAndStart();
    if (!h->server_ || *port == 0) return nullptr;  // ~HealthServer shuts the queue down
    h->poller_ = std::thread(Drain, h->cq_.get());
    return h;
  }
  ~HealthServer() {
    if (server_) server_->Shutdown();
    cq_->Shutdown();
    if (poller_.joinable()) {
      poller_.join();
    } else {
      Drain(cq_.get());
    }
  }
  // Probes see NOT_SERVING from now on.
  void NotServing() { server_->GetHealthCheckService()->Shutdown(); }

 private:
  HealthServer() = default;
  // Returns once the queue is shut down and empty.
  static void Drain(grpc::ServerCompletionQueue* cq) {
    void* tag;
    bool ok;
    while (cq->Next(&tag, &ok)) {
    }
  }
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<grpc::ServerCompletionQueue> cq_;
  std::thread poller_;
};

// The HTTP listener of --http-listen with /metrics and the dashboard; nullptr (having said
// why) when it cannot listen. HTTPS when the coordinator serves TLS.
std::unique_ptr<mural::HttpServer> StartHttp(const Flags& f, const mural::TlsFiles& tls,
                                             mural::metrics::Registry& registry,
                                             mural::coordinator::Dashboard& dashboard) {
  auto http = std::make_unique<mural::HttpServer>();
  dashboard.Install(*http);
  http->Get("/metrics", [&registry](const mural::HttpServer::Request&) {
    return mural::HttpServer::Response{.status = 200,
                                       .content_type = std::string(mural::metrics::kContentType),
                                       .body = registry.Expose()};
  });
  if (absl::Status s =
          http->Start({.address = f.http_listen, .tls_cert = tls.cert, .tls_key = tls.key});
      !s.ok()) {
    spdlog::error("--http-listen: {}", s.message());
    return nullptr;
  }
  return http;
}

// --backup: one consistent copy of the database, then exit (no server, no new epoch).
int Backup(const Flags& f) {
  absl::StatusOr<mural::coordinator::Store::BackupSummary> copied =
      mural::coordinator::Store::Backup(f.db, f.backup);
  if (!copied.ok()) {
    std::cerr << "mural-coordinator: --backup: " << copied.status().message() << std::endl;
    return mural::flags::kExitFailure;
  }
  std::cout << "mural-coordinator: backed up " << f.db << " to " << f.backup << " (" << copied->jobs
            << " jobs, " << copied->trials << " trial results); integrity ok" << std::endl;
  return mural::flags::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The MuRAL Cluster coordinator (see docs/coordinator.md).", "mural-coordinator");
  mural::flags::Configure(app);
  Flags f;
  DefineFlags(app, f);
  if (std::optional<int> code = mural::flags::Parse(app, argc, argv)) return *code;
  if (!f.backup.empty()) return Backup(f);
  for (const auto& [flag, value] : {std::pair{"--user-token-file", &f.user_token_file},
                                    std::pair{"--worker-token-file", &f.worker_token_file}}) {
    if (value->empty()) return mural::flags::UsageError(app, std::string(flag) + " is required");
  }
  mural::coordinator::Coordinator::Options& options = f.options;
  options.lease = absl::Seconds(f.lease_seconds);
  options.worker_expiry = absl::Seconds(f.worker_expiry_seconds);
  // The lease split counts a worker as leasing for two leases: it must not be forgotten first.
  if (options.worker_expiry < 2 * options.lease) {
    return mural::flags::UsageError(
        app, "--worker-expiry-seconds must be at least twice --lease-seconds");
  }
  mural::log::Init("mural-coordinator", f.log_level);
  // Abseil's lock-order graph (on in Debian's build) costs every lock a lookup; the tests
  // keep it, the daemon's locks were checked there.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  const std::string& listen = f.listen;
  const mural::TlsFiles tls{.ca = f.client_ca, .cert = f.tls_cert, .key = f.tls_key};
  const std::shared_ptr<grpc::ServerCredentials> credentials = Credentials(f, tls);
  if (!credentials) return 2;
  const bool http_on = f.http_listen != "off";
  if (http_on && !MayListen(f, tls, f.http_listen, "--http-listen")) return 2;
  const std::optional<mural::coordinator::Tokens> tokens = LoadTokens(f);
  if (!tokens) return 2;
  LogSettings(f, tls);
  absl::StatusOr<std::unique_ptr<mural::coordinator::Store>> store =
      mural::coordinator::Store::Open(f.db);
  if (!store.ok()) {
    spdlog::error("{}", store.status().message());
    return 1;
  }
  spdlog::info("database {} (start epoch {}): resuming its unfinished jobs", f.db,
               (*store)->epoch());
  // The metrics outlive the coordinator, whose hot paths count into them.
  mural::metrics::Registry registry;
  mural::coordinator::CoordinatorMetrics metrics(registry);
  mural::metrics::AddProcessMetrics(registry);
  options.metrics = &metrics;
  auto coordinator = std::make_unique<mural::coordinator::Coordinator>(store->get(), options);
  metrics.Watch(coordinator.get());
  if (absl::Status s = coordinator->ResumeJobs(); !s.ok()) {
    spdlog::error("{}", s.message());
    return 1;
  }
  mural::coordinator::UserServiceImpl users(coordinator.get(), *tokens);
  mural::coordinator::WorkerServiceImpl workers(coordinator.get(), *tokens, &metrics);

  int port = 0;
  std::unique_ptr<grpc::Server> server =
      StartServer(f, credentials, &users, &workers, &metrics, &port);
  if (!server || port == 0) {
    spdlog::error("cannot listen on {} (the port is taken, or the address is not this machine's)",
                  listen);
    return 1;
  }
  // The dashboard outlives the listener whose threads call it.
  mural::coordinator::Dashboard dashboard(coordinator.get(),
                                          {.tokens = *tokens, .https = !tls.cert.empty()});
  std::unique_ptr<mural::HttpServer> http;
  if (http_on && !(http = StartHttp(f, tls, registry, dashboard))) {
    server->Shutdown();
    return 1;
  }
  mural::InstallStopSignals();
  // The ready line supervisors wait for: stdout, not the log, so no level hides it.
  const std::string host = listen.substr(0, listen.rfind(':'));
  std::cout << "mural-coordinator: listening on " << host << ":" << port
            << (tls.any() ? " (TLS)" : "") << std::endl;
  std::unique_ptr<HealthServer> health;
  if (!f.health_listen.empty()) {
    int health_port = 0;
    health = HealthServer::Start(f.health_listen, &health_port);
    if (!health) {
      spdlog::error("cannot listen on {} (--health-listen)", f.health_listen);
      server->Shutdown();
      return 1;
    }
    std::cout << "mural-coordinator: health on "
              << f.health_listen.substr(0, f.health_listen.rfind(':')) << ":" << health_port
              << std::endl;
  }
  if (http) {
    std::cout << "mural-coordinator: http on " << f.http_listen.substr(0, f.http_listen.rfind(':'))
              << ":" << http->port() << (tls.any() ? " (TLS)" : "") << std::endl;
  }

  while (!mural::StopRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  spdlog::info("stopping: unfinished jobs resume on the next start");
  // Probes see NOT_SERVING while the main server drains.
  if (health) health->NotServing();
  server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  health.reset();
  http.reset();         // its scrapes read the coordinator
  coordinator.reset();  // joins the job threads; their jobs resume on the next start
  std::cout << "mural-coordinator: stopped" << std::endl;
  return 0;
}
