// mural-worker: a worker node, the flags and the channel around a WorkerClient
// (worker/client.h: register, lease, run, renew, report). SIGTERM/SIGINT: stop leasing,
// finish what it holds, exit. Prints "mural-worker: registered with ADDR, N threads" on stdout
// once registered, whatever --log-level says; its log (base/log.h) goes to stderr.
//
//   mural-worker --coordinator 127.0.0.1:7400 --token-file worker.token --threads 2
//   mural-worker --coordinator coord.example:7400 --token-file worker.token --tls-ca ca.pem
//   mural-worker ... --threads auto     # one thread per core of the container's CPU limit
//   mural-worker ... --metrics-listen 127.0.0.1:9401  # Prometheus metrics at /metrics
// With --metrics-listen it prints "mural-worker: metrics on ADDR" (with port 0: the port it
// got) before registering. That listener is plaintext HTTP on any address given: /metrics
// only, no token, nothing but counts (docs/monitoring.md).
#include <unistd.h>

#include <iostream>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "arena/soccer_server.h"
#include "base/cpu_quota.h"
#include "base/flags.h"
#include "base/grpc_tls.h"
#include "base/http_server.h"
#include "base/log.h"
#include "base/metrics.h"
#include "base/quote.h"
#include "base/read_file.h"
#include "base/stop_signal.h"
#include "experiment/states.h"
#include "grpcpp/grpcpp.h"
#include "mural/v1/cluster.grpc.pb.h"
#include "worker/client.h"
#include "worker/pool_executor.h"

namespace {

struct Flags {
  std::string coordinator = "127.0.0.1:7400";
  std::string token_file;
  std::string threads;  // "": the machine's cores; "auto": the cgroup's CPU limit
  std::string name;
  std::string tls_ca, tls_cert, tls_key;
  std::string metrics_listen;      // "": no metrics
  std::string soccer_server;       // "": trials in-process
  int exit_when_idle_seconds = 0;  // 0: never
  spdlog::level::level_enum log_level = spdlog::level::info;
};

void DefineFlags(CLI::App& app, Flags& f) {
  app.add_option("--coordinator", f.coordinator, "the coordinator's address")
      ->type_name("HOST:PORT")
      ->capture_default_str();
  app.add_option("--token-file", f.token_file, "file whose first line is the worker token")
      ->required()
      ->type_name("FILE");
  // The coordinator takes claims of up to 4096 cores.
  app.add_option("--threads", f.threads,
                 "trial threads; auto: the cores of the CPU limit of this container's cgroup "
                 "(default: the machine's cores)")
      ->type_name("INT")
      ->check(mural::flags::InRangeOr(1, 4096, "auto"));
  app.add_option("--name", f.name, "this worker's name (default: the host name)");
  app.add_option("--soccer-server", f.soccer_server,
                 "run each trial over UDP on a Soccer Server started for it from this command "
                 "line (synch mode), e.g. 'mural sim serve --synch --port {port} --seed {seed}' or "
                 "an rcssserver command: {port} (required) a free player port, {trainer_port} and "
                 "{coach_port} the next two, {seed} the trial's scenario seed (default: the "
                 "in-process simulator)")
      ->type_name("CMD");
  app.add_option("--tls-ca", f.tls_ca, "PEM CA of the coordinator's certificate: connect with TLS")
      ->type_name("FILE");
  app.add_option("--tls-cert", f.tls_cert,
                 "PEM client certificate (a coordinator with --client-ca)")
      ->type_name("FILE");
  app.add_option("--tls-key", f.tls_key, "PEM private key of --tls-cert")->type_name("FILE");
  app.add_option("--metrics-listen", f.metrics_listen,
                 "serve Prometheus metrics at /metrics here (plaintext HTTP; off: none, the "
                 "default)")
      ->type_name("HOST:PORT")
      ->check(mural::flags::HostPortOr("off"));
  mural::flags::AddInteger(app, "--exit-when-idle", f.exit_when_idle_seconds,
                           "exit 0 once the coordinator had no task for this many seconds and "
                           "nothing is held (0: never; for one-shot runs)",
                           true)
      ->type_name("SECONDS")
      ->check(mural::flags::InRange(0, 86400 * 365));
  mural::log::AddLevelFlag(app, f.log_level);
}

// The worker's metrics (docs/monitoring.md): trials, cycles and trial times counted by the
// trial threads (WorkerClient::Options::on_trial), the client's own counts read at every
// scrape, and the process's. `worker` is set once the client exists.
class WorkerMetrics {
 public:
  explicit WorkerMetrics(int threads)
      : trials_(registry_.AddCounter("mural_worker_trials_total",
                                     "Trials this worker ran, by phase and opponent count.",
                                     {"phase", "opponents"})),
        cycles_(registry_.AddCounter("mural_worker_simulated_cycles_total",
                                     "Simulator cycles of the trials this worker ran.", {"phase"})),
        seconds_(registry_.AddHistogram("mural_worker_trial_duration_seconds",
                                        "Wall time of one trial on a trial thread.", {"phase"},
                                        mural::metrics::ExponentialBuckets(0.001, 2, 16))),
        leased_(registry_.AddCounter("mural_worker_tasks_leased_total", "Tasks leased.").With({})),
        accepted_(registry_
                      .AddCounter("mural_worker_reports_accepted_total",
                                  "Task reports the coordinator took as new.")
                      .With({})),
        lost_(registry_
                  .AddCounter("mural_worker_lease_losses_total",
                              "Tasks dropped because their lease was not this worker's any more.")
                  .With({})),
        retries_(registry_
                     .AddCounter("mural_worker_report_retries_total",
                                 "ReportResults calls repeated while the coordinator was away.")
                     .With({})) {
    registry_.AddGauge("mural_worker_threads", "Trial threads.").With({}).Set(threads);
    mural::metrics::AddProcessMetrics(registry_);
    registry_.OnCollect([this] {
      mural::worker::WorkerClient* w = worker_.load();
      if (!w) return;
      const mural::worker::WorkerClient::Counters c = w->counters();
      leased_.Set(static_cast<double>(c.tasks_leased));
      accepted_.Set(static_cast<double>(c.results_accepted));
      lost_.Set(static_cast<double>(c.leases_lost));
      retries_.Set(static_cast<double>(c.report_retries));
    });
  }
  void Trial(const mural::experiment::TrialRequest& q, const mural::experiment::TrialResult& r,
             double seconds) {
    const std::string phase = mural::experiment::PhaseName(q.phase);
    trials_.With({phase, absl::StrCat(q.opponents)}).Add();
    cycles_.With({phase}).Add(r.cycles);
    seconds_.With({phase}).Observe(seconds);
  }
  void Watch(mural::worker::WorkerClient* w) { worker_.store(w); }
  mural::metrics::Registry& registry() { return registry_; }

 private:
  mural::metrics::Registry registry_;
  mural::metrics::Family<mural::metrics::Counter>& trials_;
  mural::metrics::Family<mural::metrics::Counter>& cycles_;
  mural::metrics::Family<mural::metrics::Histogram>& seconds_;
  mural::metrics::Counter &leased_, &accepted_, &lost_, &retries_;
  std::atomic<mural::worker::WorkerClient*> worker_{nullptr};
};

// What the worker did, said when it stops.
void LogCounters(mural::worker::WorkerClient& worker) {
  const mural::worker::WorkerClient::Counters c = worker.counters();
  spdlog::info(
      "exiting: {} tasks leased, {} results accepted, {} leases lost, {} report retries, {} "
      "plans fetched, {} made from deltas, {} job specs fetched",
      c.tasks_leased, c.results_accepted, c.leases_lost, c.report_retries, c.plans_fetched,
      c.plans_from_deltas, c.specs_fetched);
}

// --threads as a count: the machine's cores when not given, the cgroup's limit for "auto"
// (never more than the machine's cores), else the number given.
absl::StatusOr<int> Threads(const std::string& flag) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (flag.empty()) return cores;
  if (flag == "auto") return mural::CgroupCores("/sys/fs/cgroup", cores);
  return *mural::flags::ParseInteger<int>(flag);  // checked by the flag's validator
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("A MuRAL Cluster worker (see docs/coordinator.md).", "mural-worker");
  mural::flags::Configure(app);
  Flags f;
  DefineFlags(app, f);
  if (std::optional<int> code = mural::flags::Parse(app, argc, argv)) return *code;
  mural::log::Init("mural-worker", f.log_level);
  absl::StatusOr<std::string> token_line = mural::ReadFirstLine(f.token_file);
  if (!token_line.ok() || token_line->empty()) {
    spdlog::error("--token-file FILE with the worker token is required");
    return 2;
  }
  std::string token = *std::move(token_line);
  const absl::StatusOr<int> counted = Threads(f.threads);
  if (!counted.ok()) {
    spdlog::error("--threads {}: {}", f.threads, counted.status().message());
    return 2;
  }
  const int threads = *counted;
  if (!f.soccer_server.empty()) {
    if (absl::StatusOr<std::string> c = mural::arena::FillServerCommand(f.soccer_server, 0, 1);
        !c.ok()) {
      spdlog::error("--soccer-server: {}", c.status().message());
      return 2;
    }
  }
  std::string name = f.name;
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
  const mural::TlsFiles tls{.ca = f.tls_ca, .cert = f.tls_cert, .key = f.tls_key};
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      mural::ChannelCredentialsFor(tls);
  if (!credentials.ok()) {
    spdlog::error("{}", credentials.status().message());
    return 2;
  }
  WorkerMetrics metrics(threads);
  mural::HttpServer http;
  if (!f.metrics_listen.empty() && f.metrics_listen != "off") {
    http.Get("/metrics", [&metrics](const mural::HttpServer::Request&) {
      return mural::HttpServer::Response{.status = 200,
                                         .content_type = std::string(mural::metrics::kContentType),
                                         .body = metrics.registry().Expose()};
    });
    if (absl::Status s = http.Start({.address = f.metrics_listen}); !s.ok()) {
      spdlog::error("--metrics-listen: {}", s.message());
      return s.code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
    }
    std::cout << "mural-worker: metrics on "
              << f.metrics_listen.substr(0, f.metrics_listen.rfind(':')) << ":" << http.port()
              << std::endl;
  }
  mural::worker::WorkerClient worker(
      mural::v1::WorkerService::NewStub(
          grpc::CreateCustomChannel(f.coordinator, *credentials, args)),
      {.token = token,
       .name = name,
       .threads = threads,
       .soccer_server = f.soccer_server,
       .exit_when_idle = absl::Seconds(f.exit_when_idle_seconds),
       .on_trial = [&metrics](const mural::experiment::TrialRequest& q,
                              const mural::experiment::TrialResult& r,
                              double seconds) { metrics.Trial(q, r, seconds); }});
  metrics.Watch(&worker);
  // Scrapes read the client: the listener stops before the client goes, on every return.
  struct StopFirst {
    mural::HttpServer& http;
    ~StopFirst() { http.Stop(); }
  } stop_http{http};
  mural::InstallStopSignals();
  spdlog::info("registering with {} ({}) as {} with {} threads, trials {}", f.coordinator,
               tls.any() ? "TLS" : "plaintext", mural::QuoteInput(name), threads,
               mural::worker::BackendName(f.soccer_server));
  if (!worker.Register()) return mural::StopRequested() ? 0 : 1;
  // The ready line: stdout, not the log, so no level hides it.
  std::cout << "mural-worker: registered with " << f.coordinator << ", " << threads << " threads"
            << std::endl;
  worker.Serve();
  LogCounters(worker);
  std::cout << "mural-worker: stopped" << std::endl;
  return 0;
}
