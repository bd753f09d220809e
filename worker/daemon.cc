// mural-worker: a worker node. Registers with the coordinator, leases as many tasks as it has
// threads, runs each with RunTrial (worker/pool_executor.h's RunRequest), renews the leases
// of what it is running, and reports the results; a result whose lease it lost is dropped.
// Results it finished are kept until the coordinator takes them (retrying with jittered
// exponential backoff while it is away). SIGTERM/SIGINT: stop leasing, finish what it
// holds, exit.
//
//   mural-worker --coordinator 127.0.0.1:7400 --token-file worker.token --threads 2
//   mural-worker --coordinator coord.example:7400 --token-file worker.token --tls-ca ca.pem
#include <unistd.h>

#include <atomic>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "absl/random/random.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "absl/synchronization/mutex.h"
#include "base/backoff.h"
#include "base/flags.h"
#include "base/grpc_tls.h"
#include "base/read_file.h"
#include "base/status_macros.h"
#include "base/stop_signal.h"
#include "grpcpp/grpcpp.h"
#include "mural/v1/cluster.grpc.pb.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "worker/pool_executor.h"
#include "worker/trial.h"

namespace {

std::atomic<bool>& stopping = mural::StopFlag();

class Worker {
 public:
  using Results = std::vector<mural::experiment::TrialResult>;  // a task's, one per trial
  static constexpr int kBatch = 8;  // tasks leased (and reported) together per thread

  Worker(std::shared_ptr<grpc::Channel> channel, std::string token)
      : stub_(mural::v1::WorkerService::NewStub(channel)), token_(std::move(token)) {}

  bool Register(const std::string& name, int cores) {
    name_ = name;
    cores_ = cores;
    return Register();
  }

  // Registers (again: after the coordinator restarted or forgot this worker, it answers
  // NOT_FOUND for the old id). false when refused for good, or told to stop.
  bool Register() {
    const std::string& name = name_;
    const int cores = cores_;
    for (int attempt = 0; !stopping; ++attempt) {
      grpc::ClientContext ctx;
      Prepare(ctx);
      mural::v1::RegisterWorkerRequest req;
      req.set_name(name);
      req.set_cores(cores);
      req.set_version("mural-worker 1");
      mural::v1::RegisterWorkerResponse resp;
      const grpc::Status s = stub_->RegisterWorker(&ctx, req, &resp);
      if (s.ok()) {
        absl::MutexLock lock(&mu_);
        id_ = resp.worker_id();
        return true;
      }
      if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
          s.error_code() == grpc::StatusCode::PERMISSION_DENIED) {
        std::cerr << "mural-worker: " << s.error_message() << "\n";
        return false;
      }
      Backoff(attempt);
    }
    return false;
  }

  // One trial thread: lease, run, report, until stopped.
  void Loop() {
    int idle = 0;
    while (!stopping) {
      grpc::ClientContext ctx;
      Prepare(ctx);
      mural::v1::LeaseTasksRequest req;
      req.set_worker_id(Id());
      req.set_max_tasks(kBatch);
      mural::v1::LeaseTasksResponse resp;
      const grpc::Status s = stub_->LeaseTasks(&ctx, req, &resp);
      if (s.error_code() == grpc::StatusCode::NOT_FOUND) {
        // A restarted coordinator (or one that forgot us): one thread registers again, the
        // others wait for the new id.
        ReRegister(req.worker_id());
        continue;
      }
      if (!s.ok()) {
        Backoff(idle++);  // the coordinator is away
        continue;
      }
      if (resp.tasks_size() == 0) continue;  // the coordinator already waited (long poll)
      idle = 0;
      lease_ms_ = resp.lease_ms();
      // The batch's results go to the reporter together (one call, one commit), and this
      // thread leases and runs the next batch while they are sent; an RL task's (leased
      // first, at most one per batch) as soon as it is done.
      std::vector<std::pair<mural::v1::Task, Results>> done;
      for (const mural::v1::Task& t : resp.tasks()) {
        std::optional<Results> result = Run(t);
        if (result && t.phase() == mural::experiment::Phase::PHASE_RL) {
          absl::MutexLock lock(&mu_);
          outbox_.push_back({t, *std::move(result)});  // its chain waits on it: send it now
        } else if (result) {
          done.push_back({t, *std::move(result)});
        } else {
          absl::MutexLock lock(&mu_);
          in_flight_.erase(t.task());  // cannot be run: its lease will lapse
          lost_.erase(t.task());
        }
      }
      absl::MutexLock lock(&mu_);
      for (auto& d : done) outbox_.push_back(std::move(d));
    }
    absl::MutexLock lock(&mu_);
    --running_loops_;
  }

  // Sends what the trial threads finished, everything waiting in one ReportResults call (one
  // round trip and one of the coordinator's commits), until they have stopped and it is sent.
  void ReportLoop() {
    while (true) {
      std::vector<std::pair<mural::v1::Task, Results>> batch;
      {
        absl::MutexLock lock(&mu_);
        auto ready = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
          return !outbox_.empty() || running_loops_ == 0;
        };
        mu_.Await(absl::Condition(&ready));
        if (outbox_.empty()) return;  // the trial threads are done, and so is this
        while (!outbox_.empty() && batch.size() < 256) {
          batch.push_back(std::move(outbox_.front()));
          outbox_.pop_front();
        }
      }
      Report(batch);
      absl::MutexLock lock(&mu_);
      for (const auto& [t, r] : batch) {
        in_flight_.erase(t.task());
        lost_.erase(t.task());
      }
    }
  }

  void SetLoops(int n) {
    absl::MutexLock lock(&mu_);
    running_loops_ = n;
  }

  // Renews the leases of the tasks in flight, a few times per lease.
  void RenewLoop() {
    while (!stopping || InFlight() > 0) {
      // A quarter lease between renewals, in short naps so SIGTERM is not kept waiting.
      const int64_t period = std::max<int64_t>(100, lease_ms_ / 4);
      for (int64_t slept = 0; slept < period && !(stopping && InFlight() == 0); slept += 50) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      std::vector<std::pair<int64_t, Held>> held;
      {
        absl::MutexLock lock(&mu_);
        for (const auto& [task, lease] : in_flight_) held.push_back({task, lease});
      }
      for (const auto& [task, lease] : held) {
        grpc::ClientContext ctx;
        Prepare(ctx);
        mural::v1::RenewLeaseRequest req;
        req.set_worker_id(lease.worker);
        req.set_task(task);
        req.set_token(lease.token);
        req.set_attempt(lease.attempt);
        mural::v1::RenewLeaseResponse resp;
        const grpc::StatusCode code = stub_->RenewLease(&ctx, req, &resp).error_code();
        // Not ours any more: expired, given to another, or the coordinator forgot us.
        if (code == grpc::StatusCode::FAILED_PRECONDITION || code == grpc::StatusCode::NOT_FOUND) {
          absl::MutexLock lock(&mu_);
          lost_.insert(task);
        }
      }
    }
  }

 private:
  void Prepare(grpc::ClientContext& ctx) {
    ctx.AddMetadata("authorization", "Bearer " + token_);
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  }

  void Backoff(int attempt) {
    // Jittered and capped (base/backoff.h): back within ~1.5 s of the coordinator's return.
    // Retry timing is not part of any result, so this randomness needs no seed.
    static thread_local absl::BitGen gen;
    absl::SleepFor(mural::Backoff(attempt, gen));
  }

  std::string Id() {
    absl::MutexLock lock(&mu_);
    return id_;
  }

  // The id `stale` was refused: the first thread to notice registers again.
  void ReRegister(const std::string& stale) {
    absl::MutexLock lock(&register_mu_);
    if (Id() != stale) return;  // another thread already did
    std::cerr << "mural-worker: the coordinator does not know " << stale << ": registering again\n";
    if (!Register()) stopping = true;  // refused for good: nothing more to do
  }

  size_t InFlight() {
    absl::MutexLock lock(&mu_);
    return in_flight_.size();
  }

  // A plan version a task names: cached by hash; else made from the newest base of its
  // chain's recent deltas that is cached (an RL round's counts, instead of the whole plan);
  // else fetched.
  absl::StatusOr<std::shared_ptr<const mural::plans::Plan>> PlanFor(const mural::v1::Task& t,
                                                                    int member) {
    const std::string& hash = t.plan_hashes(member);
    std::vector<const mural::v1::PlanDelta*> chain;  // this member's deltas, oldest first
    for (const mural::v1::PlanDelta& d : t.plan_deltas()) {
      if (d.member() == member) chain.push_back(&d);
    }
    std::shared_ptr<const mural::plans::Plan> base;
    size_t from = chain.size();
    {
      absl::MutexLock lock(&mu_);
      if (auto it = plans_.find(hash); it != plans_.end()) return it->second;
      for (size_t j = chain.size(); j-- > 0;) {
        if (auto it = plans_.find(chain[j]->base_hash()); it != plans_.end()) {
          base = it->second;
          from = j;
          break;
        }
      }
    }
    if (base && chain.back()->result_hash() == hash) {
      auto made = std::make_shared<mural::plans::Plan>(*base);
      bool ok = true;
      for (size_t j = from; j < chain.size() && ok; ++j) {
        for (const mural::v1::AgentResult& a : chain[j]->applied()) {
          absl::StatusOr<mural::experiment::AgentResult> r = mural::experiment::FromProto(a);
          if (!r.ok()) {
            ok = false;  // fetch it whole instead
            break;
          }
          mural::experiment::ApplyReinforcement(*r, made.get());
        }
      }
      if (ok) {
        Cache(hash, made);
        return made;
      }
    }
    for (int attempt = 0;; ++attempt) {
      grpc::ClientContext ctx;
      Prepare(ctx);
      mural::v1::GetPlanRequest req;
      req.set_hash(hash);
      mural::v1::GetPlanResponse resp;
      const grpc::Status s = stub_->GetPlan(&ctx, req, &resp);
      if (s.ok()) {
        absl::StatusOr<mural::plans::Plan> p = mural::plans::ParsePlan(resp.text(), hash);
        if (!p.ok()) return p.status();
        auto shared = std::make_shared<const mural::plans::Plan>(*std::move(p));
        Cache(hash, shared);
        return shared;
      }
      if (s.error_code() != grpc::StatusCode::UNAVAILABLE || stopping) {
        return absl::UnavailableError(s.error_message());
      }
      Backoff(attempt);
    }
  }

  // RL makes a plan version per round and chain: keep the newest 64 (the running ones and
  // the bases of the next deltas), dropping the oldest.
  void Cache(const std::string& hash, std::shared_ptr<const mural::plans::Plan> plan) {
    absl::MutexLock lock(&mu_);
    if (!plans_.emplace(hash, std::move(plan)).second) return;
    plan_order_.push_back(hash);
    while (plan_order_.size() > 64) {
      plans_.erase(plan_order_.front());
      plan_order_.pop_front();
    }
  }

  // Runs a task (its lease renewed meanwhile); nullopt when it cannot be run.
  std::optional<Results> Run(const mural::v1::Task& t) {
    {
      absl::MutexLock lock(&mu_);
      in_flight_[t.task()] = {t.attempt(), t.token(), id_};
    }
    std::vector<std::shared_ptr<const mural::plans::Plan>> held;
    absl::Status problem;
    for (int m = 0; m < t.plan_hashes_size(); ++m) {
      absl::StatusOr<std::shared_ptr<const mural::plans::Plan>> p = PlanFor(t, m);
      if (!p.ok()) {
        problem = p.status();
        break;
      }
      held.push_back(*p);
    }
    const mural::experiment::Phase phase = t.phase();
    if (problem.ok() && held.empty()) problem = absl::InvalidArgumentError("a task without plans");
    if (problem.ok() && !mural::worker::ModeFor(phase)) {
      problem = absl::InvalidArgumentError(absl::StrCat("a task of no known phase (", phase, ")"));
    }
    absl::StatusOr<std::shared_ptr<const mural::experiment::Experiment>> e =
        problem.ok() ? ExperimentFor(t, *held[0]) : problem;
    if (!e.ok()) {
      std::cerr << "mural-worker: task " << t.task() << ": " << e.status().message() << "\n";
      return std::nullopt;
    }
    std::vector<const mural::plans::Plan*> plans;
    for (const auto& p : held) plans.push_back(p.get());
    if (t.count() > 1 && phase == mural::experiment::Phase::PHASE_RL) {
      // A piece of an RL chain: its rounds one after the other, reinforcing as the driver.
      absl::StatusOr<Results> results = mural::experiment::RunChainRounds(
          {t.opponents(), static_cast<int>(t.index()), static_cast<int>(t.index() + t.count()),
           std::max(1, t.round_size()), plans},
          [&](const std::vector<mural::experiment::TrialRequest>& round,
              size_t) -> absl::StatusOr<Results> {
            Results out;
            for (const mural::experiment::TrialRequest& q : round) {
              MURAL_ASSIGN_OR_RETURN(mural::experiment::TrialResult r,
                                     mural::worker::RunRequest(**e, q));
              out.push_back(std::move(r));
            }
            return absl::StatusOr<Results>(std::move(out));
          });
      if (!results.ok()) {
        std::cerr << "mural-worker: task " << t.task() << ": " << results.status().message()
                  << "\n";
        return std::nullopt;
      }
      return *std::move(results);
    }
    Results out;  // the task's trials, one after the other, on the same plans
    for (int j = 0; j < std::max(1, t.count()); ++j) {
      mural::experiment::TrialRequest q;
      q.phase = phase;
      q.opponents = t.opponents();
      q.index = static_cast<int>(t.index()) + j;
      q.plans = plans;
      absl::StatusOr<mural::experiment::TrialResult> r = mural::worker::RunRequest(**e, q);
      if (!r.ok()) {
        std::cerr << "mural-worker: task " << t.task() << ": " << r.status().message() << "\n";
        return std::nullopt;
      }
      out.push_back(*std::move(r));
    }
    return out;
  }

  // A job's experiment, parsed once per job rather than per task (the spec is checked
  // against the task's first plan: every version of a job's plan has the same roles).
  absl::StatusOr<std::shared_ptr<const mural::experiment::Experiment>> ExperimentFor(
      const mural::v1::Task& t, const mural::plans::Plan& plan) {
    {
      absl::MutexLock lock(&mu_);
      auto it = experiments_.find(t.job());
      if (it != experiments_.end() && it->second.first == t.spec()) return it->second.second;
    }
    absl::StatusOr<mural::experiment::Experiment> e = mural::experiment::ExperimentFromText(
        t.spec(), mural::plans::PrintPlan(plan), absl::StrCat("job ", t.job()));
    if (!e.ok()) return e.status();
    auto shared = std::make_shared<const mural::experiment::Experiment>(*std::move(e));
    absl::MutexLock lock(&mu_);
    if (experiments_.size() >= 16) experiments_.clear();
    experiments_[t.job()] = {t.spec(), shared};
    return shared;
  }

  // Reports a batch's results, retrying (with the same tokens) while the coordinator is away;
  // a result whose lease was lost, or that the coordinator refused, is dropped.
  void Report(const std::vector<std::pair<mural::v1::Task, Results>>& batch) {
    std::string worker;
    {
      absl::MutexLock lock(&mu_);
      auto held = in_flight_.find(batch.front().first.task());
      worker = held != in_flight_.end() ? held->second.worker : id_;
    }
    std::map<int64_t, mural::v1::ReportResultsRequest::Report> unsent;
    for (const auto& [t, results] : batch) {
      mural::v1::ReportResultsRequest::Report& r = unsent[t.task()];
      r.set_task(t.task());
      r.set_token(t.token());
      r.set_attempt(t.attempt());
      if (results.size() == 1) {
        *r.mutable_result() = mural::experiment::ToProto(results[0]);
      } else {
        for (const auto& one : results) *r.add_results() = mural::experiment::ToProto(one);
      }
    }
    for (int attempt = 0; !unsent.empty(); ++attempt) {
      mural::v1::ReportResultsRequest req;
      {
        absl::MutexLock lock(&mu_);
        // The id the leases were granted to; after a re-registration they are lost anyway.
        req.set_worker_id(worker);
        for (auto it = unsent.begin(); it != unsent.end();) {
          if (lost_.count(it->first)) {
            it = unsent.erase(it);  // another lease has it now
          } else {
            *req.add_reports() = it++->second;
          }
        }
      }
      if (req.reports().empty()) return;
      grpc::ClientContext ctx;
      Prepare(ctx);
      mural::v1::ReportResultsResponse resp;
      const grpc::Status s = stub_->ReportResults(&ctx, req, &resp);
      if (s.ok()) {
        // Taken (accepted, a repeat) or refused for good (stale lease, malformed, unknown).
        for (const auto& o : resp.outcomes()) {
          if (o.code() != grpc::StatusCode::UNAVAILABLE) unsent.erase(o.task());
        }
        if (unsent.empty()) return;
      } else if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
                 s.error_code() == grpc::StatusCode::PERMISSION_DENIED ||
                 s.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
        std::cerr << "mural-worker: results refused: " << s.error_message() << "\n";
        return;
      }
      if (stopping && attempt >= 3) {
        // Told to stop and the coordinator is away: give the results up. Their leases lapse
        // and the trials run again elsewhere; nothing unacknowledged was counted.
        std::cerr << "mural-worker: stopping with " << unsent.size()
                  << " results the coordinator did not take\n";
        return;
      }
      Backoff(attempt);  // the coordinator is away: keep the results and retry
    }
  }

  std::unique_ptr<mural::v1::WorkerService::Stub> stub_;
  std::string token_;
  std::string name_;
  int cores_ = 0;
  std::atomic<int64_t> lease_ms_{20000};
  absl::Mutex register_mu_;  // one re-registration at a time
  absl::Mutex mu_;
  std::string id_ ABSL_GUARDED_BY(mu_);
  struct Held {  // a lease, as the coordinator wants it quoted
    int attempt = 0;
    uint64_t token = 0;
    std::string worker;
  };
  std::map<int64_t, Held> in_flight_ ABSL_GUARDED_BY(mu_);  // leased, not yet reported
  std::deque<std::pair<mural::v1::Task, Results>> outbox_
      ABSL_GUARDED_BY(mu_);  // finished, to report
  int running_loops_ ABSL_GUARDED_BY(mu_) = 0;
  std::set<int64_t> lost_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::shared_ptr<const mural::plans::Plan>> plans_ ABSL_GUARDED_BY(mu_);
  std::deque<std::string> plan_order_ ABSL_GUARDED_BY(mu_);  // plans_ keys, oldest first
  // job -> (spec text, experiment)
  std::map<int64_t, std::pair<std::string, std::shared_ptr<const mural::experiment::Experiment>>>
      experiments_ ABSL_GUARDED_BY(mu_);
};

// The daemon's flags, with their defaults.
struct Flags {
  std::string coordinator = "127.0.0.1:7400";
  std::string token_file;
  std::optional<int> threads;  // not given: the machine's cores
  std::string name;
  std::string tls_ca, tls_cert, tls_key;
};

void DefineFlags(CLI::App& app, Flags& f) {
  app.add_option("--coordinator", f.coordinator, "the coordinator's address")
      ->type_name("HOST:PORT")
      ->capture_default_str();
  app.add_option("--token-file", f.token_file, "file whose first line is the worker token")
      ->required()
      ->type_name("FILE");
  // The coordinator takes claims of up to 4096 cores.
  mural::flags::AddInteger(app, "--threads", f.threads,
                           "trial threads (default: the machine's cores)")
      ->check(mural::flags::InRange(1, 4096));
  app.add_option("--name", f.name, "this worker's name (default: the host name)");
  app.add_option("--tls-ca", f.tls_ca, "PEM CA of the coordinator's certificate: connect with TLS")
      ->type_name("FILE");
  app.add_option("--tls-cert", f.tls_cert,
                 "PEM client certificate (a coordinator with --client-ca)")
      ->type_name("FILE");
  app.add_option("--tls-key", f.tls_key, "PEM private key of --tls-cert")->type_name("FILE");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("A MuRAL Cluster worker (see docs/coordinator.md).", "mural-worker");
  mural::flags::Configure(app);
  Flags f;
  DefineFlags(app, f);
  if (std::optional<int> code = mural::flags::Parse(app, argc, argv)) return *code;
  absl::StatusOr<std::string> token_line = mural::ReadFirstLine(f.token_file);
  if (!token_line.ok() || token_line->empty()) {
    std::cerr << "mural-worker: --token-file FILE with the worker token is required\n";
    return 2;
  }
  std::string token = *std::move(token_line);
  const int threads =
      f.threads.value_or(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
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
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      mural::ChannelCredentialsFor({.ca = f.tls_ca, .cert = f.tls_cert, .key = f.tls_key});
  if (!credentials.ok()) {
    std::cerr << "mural-worker: " << credentials.status().message() << "\n";
    return 2;
  }
  Worker worker(grpc::CreateCustomChannel(f.coordinator, *credentials, args), token);
  mural::InstallStopSignals();
  if (!worker.Register(name, threads)) return stopping ? 0 : 1;
  std::cout << "mural-worker: registered with " << f.coordinator << ", " << threads << " threads"
            << std::endl;
  std::vector<std::thread> pool;
  worker.SetLoops(threads);
  for (int i = 0; i < threads; ++i) pool.emplace_back([&] { worker.Loop(); });
  std::thread reporter([&] { worker.ReportLoop(); });
  std::thread renewer([&] { worker.RenewLoop(); });
  for (std::thread& t : pool) t.join();
  reporter.join();
  renewer.join();
  std::cout << "mural-worker: stopped" << std::endl;
  return 0;
}
