#include "worker/client.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "absl/random/random.h"
#include "absl/strings/str_cat.h"
#include "base/backoff.h"
#include "base/log.h"
#include "base/quote.h"
#include "base/status_macros.h"
#include "experiment/driver.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "worker/pool_executor.h"
#include "worker/trial.h"

namespace mural::worker {

WorkerClient::WorkerClient(std::unique_ptr<mural::v1::WorkerService::StubInterface> stub,
                           Options options)
    : stub_(std::move(stub)), options_(std::move(options)) {}

bool WorkerClient::Register() {
  for (int attempt = 0; !Stopping(); ++attempt) {
    grpc::ClientContext ctx;
    Prepare(ctx);
    mural::v1::RegisterWorkerRequest req;
    req.set_name(options_.name);
    req.set_cores(options_.threads);
    req.set_version("mural-worker 1");
    req.set_backend(BackendName(options_.soccer_server));
    mural::v1::RegisterWorkerResponse resp;
    const grpc::Status s = stub_->RegisterWorker(&ctx, req, &resp);
    if (s.ok()) {
      spdlog::info("registered as {}", resp.worker_id());
      absl::MutexLock lock(&mu_);
      id_ = resp.worker_id();
      return true;
    }
    if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
        s.error_code() == grpc::StatusCode::PERMISSION_DENIED) {
      spdlog::error("the coordinator refused to register this worker: {}", s.error_message());
      return false;
    }
    spdlog::debug("registering: {}; retrying", s.error_message());
    Backoff(attempt);
  }
  return false;
}

void WorkerClient::Serve() {
  {
    absl::MutexLock lock(&mu_);
    running_loops_ = options_.threads;
    last_task_ = absl::Now();
  }
  std::vector<std::thread> pool;
  for (int i = 0; i < options_.threads; ++i) pool.emplace_back([this] { Loop(); });
  std::thread reporter([this] { ReportLoop(); });
  std::thread renewer([this] { RenewLoop(); });
  for (std::thread& t : pool) t.join();
  reporter.join();
  renewer.join();
}

std::vector<mural::v1::Task> WorkerClient::LeaseBatch(int* idle) {
  grpc::ClientContext ctx;
  Prepare(ctx);
  mural::v1::LeaseTasksRequest req;
  req.set_worker_id(id());
  req.set_max_tasks(kBatch);
  mural::v1::LeaseTasksResponse resp;
  const grpc::Status s = stub_->LeaseTasks(&ctx, req, &resp);
  if (s.error_code() == grpc::StatusCode::NOT_FOUND) {
    // A restarted coordinator (or one that forgot us): one thread registers again, the
    // others wait for the new id.
    ReRegister(req.worker_id());
    return {};
  }
  if (!s.ok()) {
    spdlog::debug("leasing: {}; retrying", s.error_message());
    Backoff((*idle)++);  // the coordinator is away
    return {};
  }
  if (resp.tasks_size() > 0) {
    *idle = 0;
    lease_ms_ = resp.lease_ms();
  }
  absl::MutexLock lock(&mu_);
  counters_.tasks_leased += resp.tasks_size();
  // Every lease is held, and renewed, from now on: the tasks queued behind a long one (a
  // trial on a real Soccer Server takes seconds) would lapse while it runs.
  for (const mural::v1::Task& t : resp.tasks()) {
    in_flight_[t.task()] = {t.attempt(), t.token(), req.worker_id()};
  }
  const absl::Time now = absl::Now();
  if (resp.tasks_size() > 0) {
    last_task_ = now;
  } else if (options_.exit_when_idle > absl::ZeroDuration() &&
             now - last_task_ >= options_.exit_when_idle && in_flight_.empty() && outbox_.empty() &&
             !Stopping()) {
    spdlog::info("no task for {}: stopping (--exit-when-idle)",
                 absl::FormatDuration(now - last_task_));
    options_.stop->store(true);
  }
  return {resp.tasks().begin(), resp.tasks().end()};
}

// One trial thread: lease, run, hand to the reporter, until stopped.
void WorkerClient::Loop() {
  int idle = 0;
  while (!Stopping()) {
    // The batch's results go to the reporter together (one call, one commit), and this
    // thread leases and runs the next batch while they are sent; an RL task's (leased
    // first, at most one per batch) as soon as it is done. An empty batch: the coordinator
    // already waited (long poll), or is away (LeaseBatch backed off).
    std::vector<Done> done;
    for (const mural::v1::Task& t : LeaseBatch(&idle)) {
      absl::StatusOr<Results> result = RunTask(t);
      if (result.ok() && t.phase() == experiment::Phase::PHASE_RL) {
        absl::MutexLock lock(&mu_);
        outbox_.push_back({t, *std::move(result)});  // its chain waits on it: send it now
      } else if (result.ok()) {
        done.push_back({t, *std::move(result)});
      } else {
        Fail(t, result.status());  // the coordinator hears why, and may try elsewhere
      }
    }
    absl::MutexLock lock(&mu_);
    for (Done& d : done) outbox_.push_back(std::move(d));
  }
  absl::MutexLock lock(&mu_);
  --running_loops_;
}

// Sends what the trial threads finished, everything waiting in one ReportResults call (one
// round trip and one of the coordinator's commits), until they have stopped and it is sent.
void WorkerClient::ReportLoop() {
  while (true) {
    std::vector<Done> batch;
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
    for (const Done& d : batch) Forget(d.first.task());
  }
}

// Renews the leases of the tasks in flight, a few times per lease.
void WorkerClient::RenewLoop() {
  while (!Stopping() || InFlight() > 0) {
    // A quarter lease between renewals, in short naps so SIGTERM is not kept waiting.
    const int64_t period = std::max<int64_t>(100, lease_ms_ / 4);
    for (int64_t slept = 0; slept < period && !(Stopping() && InFlight() == 0); slept += 50) {
      options_.sleep(absl::Milliseconds(50));
    }
    RenewHeld();
  }
}

void WorkerClient::RenewHeld() {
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
    const grpc::Status s = stub_->RenewLease(&ctx, req, &resp);
    const grpc::StatusCode code = s.error_code();
    // Not ours any more: expired, given to another, or the coordinator forgot us.
    if (code == grpc::StatusCode::FAILED_PRECONDITION || code == grpc::StatusCode::NOT_FOUND) {
      absl::MutexLock lock(&mu_);
      if (lost_.insert(task).second) {
        spdlog::warn("task {}: lease lost ({}); its result will not be sent", task,
                     s.error_message());
      }
    }
  }
}

void WorkerClient::Fail(const mural::v1::Task& t, const absl::Status& why) {
  Held lease;
  {
    absl::MutexLock lock(&mu_);
    auto it = in_flight_.find(t.task());
    lease = it != in_flight_.end() ? it->second : Held{t.attempt(), t.token(), id_};
  }
  grpc::ClientContext ctx;
  Prepare(ctx);
  mural::v1::ReleaseTaskRequest req;
  req.set_worker_id(lease.worker);
  req.set_task(t.task());
  req.set_token(lease.token);
  req.set_attempt(lease.attempt);
  req.set_failure(BoundedMessage(why.message(), 1000));
  mural::v1::ReleaseTaskResponse resp;
  // Best effort: a coordinator that does not hear it lets the lease lapse instead.
  const grpc::Status s = stub_->ReleaseTask(&ctx, req, &resp);
  if (!s.ok())
    spdlog::debug("task {}: telling the coordinator why failed: {}", t.task(), s.error_message());
  Forget(t.task());
}

absl::StatusOr<WorkerClient::Results> WorkerClient::RunTask(const mural::v1::Task& t) {
  // Its lease is held (in_flight_) since LeaseBatch.
  std::vector<std::shared_ptr<const plans::Plan>> held;
  absl::Status problem;
  for (int m = 0; m < t.plan_hashes_size() && problem.ok(); ++m) {
    absl::StatusOr<std::shared_ptr<const plans::Plan>> p = PlanFor(t, m);
    if (p.ok()) held.push_back(*p);
    problem = p.status();
  }
  if (problem.ok() && held.empty()) problem = absl::InvalidArgumentError("a task without plans");
  if (problem.ok() && !ModeFor(t.phase())) {
    problem =
        absl::InvalidArgumentError(absl::StrCat("a task of no known phase (", t.phase(), ")"));
  }
  if (problem.ok() && t.refine_round() < 0) {
    problem = absl::InvalidArgumentError(
        absl::StrCat("a task of the refinement round ", t.refine_round(), " (rounds are >= 0)"));
  }
  const absl::StatusOr<Results> results = [&]() -> absl::StatusOr<Results> {
    MURAL_RETURN_IF_ERROR(problem);
    MURAL_ASSIGN_OR_RETURN(std::shared_ptr<const mural::v1::ExperimentSpec> spec,
                           SpecFor(t, *held[0]));
    std::vector<const plans::Plan*> plans;
    for (const auto& p : held) plans.push_back(p.get());
    return RunTrials(t, *spec, plans);
  }();
  if (!results.ok()) {
    spdlog::warn("task {}: cannot run it: {}", t.task(), results.status().message());
  }
  return results;
}

absl::StatusOr<WorkerClient::Results> WorkerClient::RunTrials(
    const mural::v1::Task& t, const mural::v1::ExperimentSpec& spec,
    const std::vector<const plans::Plan*>& plans) {
  if (t.count() > 1 && t.phase() == experiment::Phase::PHASE_RL) {
    // A piece of an RL chain: its rounds one after the other, reinforcing as the driver.
    MURAL_ASSIGN_OR_RETURN(
        experiment::ChainRun chain,
        experiment::RunChainRounds(
            {t.opponents(), static_cast<int>(t.index()), static_cast<int>(t.index() + t.count()),
             std::max(1, t.round_size()), plans, t.refine_round()},
            [&](const std::vector<experiment::TrialRequest>& round,
                size_t) -> absl::StatusOr<Results> {
              Results out;
              for (const experiment::TrialRequest& q : round) {
                MURAL_ASSIGN_OR_RETURN(experiment::TrialResult r, RunOne(spec, q));
                out.push_back(std::move(r));
              }
              return out;
            }));
    return std::move(chain.results);
  }
  Results out;  // the task's trials, one after the other, on the same plans
  for (int j = 0; j < std::max(1, t.count()); ++j) {
    const experiment::TrialRequest q{t.phase(), t.opponents(), static_cast<int>(t.index()) + j,
                                     plans, t.refine_round()};
    MURAL_ASSIGN_OR_RETURN(experiment::TrialResult r, RunOne(spec, q));
    out.push_back(std::move(r));
  }
  return out;
}

absl::StatusOr<experiment::TrialResult> WorkerClient::RunOne(const mural::v1::ExperimentSpec& spec,
                                                             const experiment::TrialRequest& q) {
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<experiment::TrialResult> r = RunRequest(spec, q, options_.soccer_server);
  if (r.ok() && options_.on_trial) {
    options_.on_trial(
        q, *r, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return r;
}

absl::StatusOr<std::shared_ptr<const plans::Plan>> WorkerClient::PlanFor(const mural::v1::Task& t,
                                                                         int member) {
  const std::string& hash = t.plan_hashes(member);
  {
    absl::MutexLock lock(&mu_);
    if (auto it = plans_.find(hash); it != plans_.end()) return it->second;
  }
  if (std::shared_ptr<const plans::Plan> made = FromDeltas(t, member)) return made;
  return Fetch(hash);
}

// An RL round's counts applied to the newest base of the member's chain this worker holds,
// instead of fetching the whole plan; null when it holds none (or a delta is malformed).
std::shared_ptr<const plans::Plan> WorkerClient::FromDeltas(const mural::v1::Task& t, int member) {
  std::vector<const mural::v1::PlanDelta*> chain;  // this member's deltas, oldest first
  for (const mural::v1::PlanDelta& d : t.plan_deltas()) {
    if (d.member() == member) chain.push_back(&d);
  }
  if (chain.empty() || chain.back()->result_hash() != t.plan_hashes(member)) return nullptr;
  std::shared_ptr<const plans::Plan> base;
  size_t from = chain.size();
  {
    absl::MutexLock lock(&mu_);
    for (size_t j = chain.size(); j-- > 0;) {
      if (auto it = plans_.find(chain[j]->base_hash()); it != plans_.end()) {
        base = it->second;
        from = j;
        break;
      }
    }
  }
  if (!base) return nullptr;
  auto made = std::make_shared<plans::Plan>(*base);
  for (size_t j = from; j < chain.size(); ++j) {
    for (const mural::v1::AgentResult& a : chain[j]->applied()) {
      absl::StatusOr<experiment::AgentResult> r = experiment::FromProto(a);
      if (!r.ok()) return nullptr;  // fetch it whole instead
      experiment::ApplyReinforcement(*r, made.get());
    }
  }
  Cache(t.plan_hashes(member), made);
  absl::MutexLock lock(&mu_);
  ++counters_.plans_from_deltas;
  return made;
}

absl::StatusOr<std::shared_ptr<const plans::Plan>> WorkerClient::Fetch(const std::string& hash) {
  for (int attempt = 0;; ++attempt) {
    grpc::ClientContext ctx;
    Prepare(ctx);
    mural::v1::GetPlanRequest req;
    req.set_hash(hash);
    mural::v1::GetPlanResponse resp;
    const grpc::Status s = stub_->GetPlan(&ctx, req, &resp);
    if (s.ok()) {
      MURAL_ASSIGN_OR_RETURN(plans::Plan p, plans::ParsePlan(resp.text(), hash));
      auto shared = std::make_shared<const plans::Plan>(std::move(p));
      Cache(hash, shared);
      absl::MutexLock lock(&mu_);
      ++counters_.plans_fetched;
      return shared;
    }
    if (s.error_code() != grpc::StatusCode::UNAVAILABLE || Stopping()) {
      return absl::UnavailableError(s.error_message());
    }
    Backoff(attempt);
  }
}

// RL makes a plan version per round and chain: keep the newest 64 (the running ones and
// the bases of the next deltas), dropping the oldest.
void WorkerClient::Cache(const std::string& hash, std::shared_ptr<const plans::Plan> plan) {
  absl::MutexLock lock(&mu_);
  if (!plans_.emplace(hash, std::move(plan)).second) return;
  plan_order_.push_back(hash);
  while (plan_order_.size() > 64) {
    plans_.erase(plan_order_.front());
    plan_order_.pop_front();
  }
}

// The spec is checked against the task's first plan once, on arrival: every version of a
// job's plan has the same roles. Its trial counts are the coordinator's business.
absl::StatusOr<std::shared_ptr<const mural::v1::ExperimentSpec>> WorkerClient::SpecFor(
    const mural::v1::Task& t, const plans::Plan& plan) {
  auto cached = [&]() -> std::shared_ptr<const mural::v1::ExperimentSpec> {
    absl::MutexLock lock(&mu_);
    auto it = specs_.find(t.job());
    return it != specs_.end() ? it->second : nullptr;
  };
  if (auto spec = cached()) return spec;  // every task but a job's first: no fetch lock
  absl::MutexLock fetching(&spec_mu_);    // threads that ask at once wait for the one fetch
  if (auto spec = cached()) return spec;
  mural::v1::GetJobSpecRequest req;
  req.set_job(t.job());
  mural::v1::GetJobSpecResponse resp;
  for (int attempt = 0;; ++attempt) {
    grpc::ClientContext ctx;
    Prepare(ctx);
    const grpc::Status s = stub_->GetJobSpec(&ctx, req, &resp);
    if (s.ok()) break;
    if (s.error_code() != grpc::StatusCode::UNAVAILABLE || Stopping()) {
      return absl::UnavailableError(absl::StrCat("job ", t.job(), ": ", s.error_message()));
    }
    Backoff(attempt);
  }
  MURAL_RETURN_IF_ERROR(
      experiment::ValidateSpec(resp.spec(), plan, absl::StrCat("job ", t.job(), " (spec)")));
  if (resp.spec().team_size() != t.plan_hashes_size()) {
    return absl::InvalidArgumentError(absl::StrCat("job ", t.job(), ": a task of ",
                                                   t.plan_hashes_size(), " plans for a team of ",
                                                   resp.spec().team_size()));
  }
  auto shared = std::make_shared<const mural::v1::ExperimentSpec>(std::move(*resp.mutable_spec()));
  absl::MutexLock lock(&mu_);
  ++counters_.specs_fetched;
  if (specs_.size() >= 16) specs_.clear();  // a worker serves a few jobs at a time
  specs_[t.job()] = shared;
  return shared;
}

namespace {

// A result the coordinator will not take. Routine (debug) when the lease went to another
// worker or the task's batch has ended; anything else is worth a look.
void LogRefused(const mural::v1::ReportResultsResponse::Outcome& o) {
  const bool routine =
      o.code() == grpc::StatusCode::FAILED_PRECONDITION || o.code() == grpc::StatusCode::NOT_FOUND;
  spdlog::log(routine ? spdlog::level::debug : spdlog::level::warn, "task {}: result refused: {}",
              o.task(), o.message());
}

}  // namespace

void WorkerClient::Report(const std::vector<Done>& batch) {
  if (batch.empty()) return;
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
      *r.mutable_result() = experiment::ToProto(results[0]);
    } else {
      for (const auto& one : results) *r.add_results() = experiment::ToProto(one);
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
          ++counters_.leases_lost;
          it = unsent.erase(it);  // another lease has it now
        } else {
          *req.add_reports() = it++->second;
        }
      }
    }
    if (req.reports().empty()) return;
    if (attempt > 0) {
      absl::MutexLock lock(&mu_);
      ++counters_.report_retries;
    }
    grpc::ClientContext ctx;
    Prepare(ctx);
    mural::v1::ReportResultsResponse resp;
    const grpc::Status s = stub_->ReportResults(&ctx, req, &resp);
    if (s.ok()) {
      // Taken (accepted, a repeat) or refused for good (stale lease, malformed, unknown).
      absl::MutexLock lock(&mu_);
      for (const auto& o : resp.outcomes()) {
        if (o.code() == grpc::StatusCode::UNAVAILABLE) continue;
        if (o.code() != grpc::StatusCode::OK) LogRefused(o);
        if (o.code() == grpc::StatusCode::OK && o.accepted()) ++counters_.results_accepted;
        if (o.code() == grpc::StatusCode::FAILED_PRECONDITION) ++counters_.leases_lost;
        unsent.erase(o.task());
      }
      if (unsent.empty()) return;
    } else if (s.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
               s.error_code() == grpc::StatusCode::PERMISSION_DENIED ||
               s.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
      spdlog::error("results of {} tasks refused: {}", unsent.size(), s.error_message());
      return;
    }
    if (Stopping() && attempt >= 3) {
      // Told to stop and the coordinator is away: give the results up. Their leases lapse
      // and the trials run again elsewhere; nothing unacknowledged was counted.
      spdlog::warn("stopping with {} results the coordinator did not take", unsent.size());
      return;
    }
    spdlog::debug("reporting the results of {} tasks: {}; retrying", unsent.size(),
                  s.ok() ? "not taken yet" : s.error_message());
    Backoff(attempt);  // the coordinator is away: keep the results and retry
  }
}

WorkerClient::Counters WorkerClient::counters() {
  absl::MutexLock lock(&mu_);
  return counters_;
}

std::string WorkerClient::id() {
  absl::MutexLock lock(&mu_);
  return id_;
}

void WorkerClient::Prepare(grpc::ClientContext& ctx) {
  ctx.AddMetadata("authorization", "Bearer " + options_.token);
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
}

void WorkerClient::Backoff(int attempt) {
  // Jittered and capped (base/backoff.h): back within ~1.5 s of the coordinator's return.
  // Retry timing is not part of any result, so this randomness needs no seed.
  static thread_local absl::BitGen gen;
  options_.sleep(mural::Backoff(attempt, gen));
}

// The id `stale` was refused: the first thread to notice registers again.
void WorkerClient::ReRegister(const std::string& stale) {
  absl::MutexLock lock(&register_mu_);
  if (id() != stale) return;  // another thread already did
  spdlog::warn("the coordinator does not know {}: registering again", stale);
  if (!Register()) options_.stop->store(true);  // refused for good: nothing more to do
}

size_t WorkerClient::InFlight() {
  absl::MutexLock lock(&mu_);
  return in_flight_.size();
}

void WorkerClient::Forget(int64_t task) {
  absl::MutexLock lock(&mu_);
  in_flight_.erase(task);
  lost_.erase(task);
}

}  // namespace mural::worker
