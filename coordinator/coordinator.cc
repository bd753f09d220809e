#include "coordinator/coordinator.h"

#include <algorithm>
#include <deque>

#include "absl/strings/str_cat.h"
#include "base/log.h"
#include "base/quote.h"
#include "base/status_macros.h"
#include "coordinator/job_run.h"
#include "coordinator/metrics.h"
#include "coordinator/remote_executor.h"
#include "experiment/report.h"
#include "experiment/spec.h"
#include "experiment/trial_result.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "google/protobuf/wire_format_lite.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "plans/stats.h"

namespace mural::coordinator {
namespace {

// A job's backend is kept among its stored outputs under this name.
constexpr char kBackendOutput[] = "backend";

// Workers from before backends say none: they run in-process.
std::string NormalizedBackend(const std::string& backend) {
  return backend.empty() ? "in-process" : backend;
}

}  // namespace

Coordinator::Coordinator(Store* store, Options options)
    : store_(store),
      options_(options),
      leases_({options.lease, options.max_attempts, options.straggler_after, RandomToken,
               CoordinatorMetrics::LeaseCounters(options.metrics)}),
      next_task_(store->epoch() << 32) {}

Coordinator::~Coordinator() {
  std::vector<std::thread> threads;
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    work_cv_.SignalAll();
    for (auto& [id, run] : runs_) threads.push_back(std::move(run->thread));
  }
  for (std::thread& t : threads) {
    if (t.joinable()) t.join();
  }
}

absl::StatusOr<experiment::Experiment> Coordinator::Enter(const JobRecord& r,
                                                          const std::string& source) {
  const experiment::Limits& limits = options_.limits;
  auto beyond = [](const absl::Status& s) {
    return absl::InvalidArgumentError(absl::StrCat("beyond the limits: ", s.message()));
  };
  if (absl::Status s = experiment::CheckTextLimits(r.spec, r.plan, limits); !s.ok()) {
    return beyond(s);
  }
  absl::StatusOr<experiment::Experiment> e = experiment::ExperimentFromText(r.spec, r.plan, source);
  if (!e.ok()) return absl::InvalidArgumentError(e.status().message());
  MURAL_ASSIGN_OR_RETURN(experiment::Experiment scaled, experiment::Scaled(*std::move(e), r.scale));
  if (absl::Status s = experiment::CheckLimits(scaled.spec, limits); !s.ok()) return beyond(s);
  return scaled;
}

absl::Status Coordinator::ResumeJobs() {
  MURAL_ASSIGN_OR_RETURN(const std::vector<JobRecord> jobs, store_->ListJobs());
  for (const JobRecord& r : jobs) {
    absl::StatusOr<std::string> backend = store_->GetOutput(r.id, kBackendOutput);
    if (backend.ok()) {
      absl::MutexLock lock(&mu_);
      job_backends_[r.id] = *backend;
    } else if (!absl::IsNotFound(backend.status())) {
      return backend.status();
    }
    if (experiment::IsTerminal(r.state)) continue;
    // A stored job that no longer parses, or is beyond today's limits, fails with the reason.
    absl::StatusOr<experiment::Experiment> e = Enter(r, absl::StrCat("job ", r.id));
    if (!e.ok()) {
      RecordState(r.id, JobState::JOB_STATE_FAILED, e.status().message());
      continue;
    }
    MURAL_ASSIGN_OR_RETURN(const int64_t stored, store_->ResultCount(r.id));
    StartRun(std::make_unique<JobRun>(r.id, *std::move(e), stored > 0, options_.clock->Now()),
             r.state);
  }
  return absl::OkStatus();
}

Coordinator::JobLive& Coordinator::LiveOf(JobRun* run) { return run->live_; }
const Coordinator::JobLive& Coordinator::LiveOf(const JobRun* run) const { return run->live_; }

void Coordinator::StartRun(std::unique_ptr<JobRun> run, JobState state) {
  absl::MutexLock lock(&mu_);
  LiveOf(run.get()).state = state;
  JobRun* raw = run.get();
  runs_[run->id] = std::move(run);
  raw->thread = std::thread([this, raw] { RunJob(raw); });
}

absl::StatusOr<mural::v1::Job> Coordinator::Submit(const std::string& spec, const std::string& plan,
                                                   double scale) {
  JobRecord record;
  record.spec = spec;
  record.plan = plan;
  record.scale = scale == 0 ? 1 : scale;  // unset on the wire
  MURAL_ASSIGN_OR_RETURN(experiment::Experiment e, Enter(record, "job"));
  MURAL_ASSIGN_OR_RETURN(const int64_t id, store_->CreateJob(record));
  MURAL_RETURN_IF_ERROR(store_->PutOutput(id, "skeletal.mpl", plans::PrintPlan(e.plan)));
  StartRun(std::make_unique<JobRun>(id, std::move(e), /*has_stored=*/false, options_.clock->Now()),
           JobState::JOB_STATE_SUBMITTED);
  record.id = id;
  absl::MutexLock lock(&mu_);
  return Describe(record);
}

void Coordinator::RunJob(JobRun* run) {
  RemoteExecutor executor(this, run);
  auto set_state = [&](JobState state, absl::string_view reason = "")
                       ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
                         JobLive& live = LiveOf(run);
                         // An ended job stays ended: a cancel that lands while the job
                         // thread starts was overwritten by "training" (DashboardTest).
                         if (live.state == state || experiment::IsTerminal(live.state)) return;
                         live.state = state;
                         RecordState(run->id, state, reason);
                       };
  {
    absl::MutexLock lock(&mu_);
    set_state(JobState::JOB_STATE_TRAINING);
  }
  absl::StatusOr<experiment::ExperimentRun> result = experiment::RunExperiment(
      run->e, executor,
      [&](experiment::Phase phase, int done, int total) {
        absl::MutexLock lock(&mu_);
        LiveOf(run).progress[phase] = {done, total};
        if (phase == experiment::Phase::PHASE_TRAIN) {
          set_state(done == total ? JobState::JOB_STATE_MERGING : JobState::JOB_STATE_TRAINING);
        } else {
          set_state(JobState::JOB_STATE_APPLICATION);
        }
      },
      [&](const plans::Plan& merged) {
        const plans::PlanStats stats = plans::ComputeStats(merged);
        absl::MutexLock lock(&mu_);
        std::vector<mural::v1::Job::CaseCount>& cases = LiveOf(run).cases;
        cases.clear();
        for (const plans::RoleStats& r : stats.rows) {
          mural::v1::Job::CaseCount& c = cases.emplace_back();
          c.set_step(r.step);
          c.set_role(r.role);
          c.set_count(r.cases);
        }
      },
      [&](int round, const std::map<int, int>& retrained) {
        // A refinement round starts (no batch in flight): its progress from nothing.
        absl::MutexLock lock(&mu_);
        JobLive& live = LiveOf(run);
        live.refine_round = round;
        live.round_training = retrained;
        std::erase_if(live.by_count, [](const auto& entry) {
          return entry.first.first != experiment::Phase::PHASE_SEARCH;
        });
        live.rl_curves.clear();
      });
  absl::MutexLock lock(&mu_);
  if (!result.ok()) {
    if (stopping_) return;              // resumed on the next start
    if (LiveOf(run).cancelled) return;  // Cancel stored the state
    set_state(JobState::JOB_STATE_FAILED, result.status().message());
    return;
  }
  const std::vector<std::pair<std::string, std::string>> files =
      experiment::RunFiles(run->e, *result);
  for (const auto& [name, text] : files) {
    if (absl::Status s = store_->PutOutput(run->id, name, text); !s.ok()) {
      set_state(JobState::JOB_STATE_FAILED, s.message());
      return;
    }
  }
  set_state(JobState::JOB_STATE_DONE);
}

void Coordinator::RecordState(int64_t job, JobState state, absl::string_view reason) {
  if (state == JobState::JOB_STATE_FAILED) {
    spdlog::warn("job {}: failed: {}", job, reason);
  } else {
    spdlog::info("job {}: {}", job, experiment::JobStateName(state));
  }
  // Not fatal: the job's state in memory is right, and a state the store missed is made
  // again when the job resumes (its results are stored; only the state row lags).
  if (absl::Status s = store_->SetJobState(job, state, std::string(reason)); !s.ok()) {
    spdlog::error("job {}: the store did not record the state {}: {}", job,
                  experiment::JobStateName(state), s.message());
  }
}

mural::v1::Job Coordinator::Describe(const JobRecord& r) {
  mural::v1::Job j;
  j.set_id(r.id);
  j.set_state(r.state);
  j.set_reason(r.reason);
  j.set_scale(r.scale);  // as submitted; a run's spec has it applied
  if (auto b = job_backends_.find(r.id); b != job_backends_.end()) j.set_backend(b->second);
  auto it = runs_.find(r.id);
  if (it == runs_.end()) {
    // A job that ended under an earlier process: its facts from the stored spec and plan
    // (small: the skeletal plan), so that `mural job download --what rl` still finds every
    // role and count. (It found none, and the Slurm test's resumed job failed so.)
    absl::StatusOr<mural::v1::ExperimentSpec> spec =
        experiment::ParseSpec(r.spec, absl::StrCat("job ", r.id, " (spec)"));
    if (spec.ok()) {
      j.set_name(spec->name());
      for (const auto& t : spec->team()) j.add_roles(t.role());
      for (int k : spec->opponent_counts()) j.add_opponent_counts(k);
      j.set_refine_rounds(spec->refine_rounds());
    }
    if (absl::StatusOr<plans::Plan> plan = plans::ParsePlan(r.plan, "plan"); plan.ok()) {
      j.set_plan(plan->name);
    }
  }
  if (it != runs_.end()) {
    const JobRun& run = *it->second;
    const JobLive& live = LiveOf(&run);
    j.set_name(run.e.spec.name());
    j.set_plan(run.e.plan.name);
    for (const auto& t : run.e.spec.team()) j.add_roles(t.role());
    for (int k : run.e.spec.opponent_counts()) j.add_opponent_counts(k);
    j.set_state(live.state);
    int64_t done = 0, total = 0;
    for (const experiment::Phase phase : experiment::kPhases) {
      auto p = live.progress.find(phase);
      if (p == live.progress.end()) continue;
      mural::v1::Job::PhaseProgress* pp = j.add_progress();
      pp->set_phase(phase);
      pp->set_done(p->second.first);
      pp->set_total(p->second.second);
    }
    const experiment::TrialCounts per_count = experiment::CountsOf(run.e.spec);
    using experiment::Phase;
    j.set_refine_round(live.refine_round);
    j.set_refine_rounds(run.e.spec.refine_rounds());
    for (const Phase phase : experiment::kPhases) {
      const int n = phase == Phase::PHASE_TRAIN ? per_count.training
                    : phase == Phase::PHASE_RL  ? per_count.rl
                                                : per_count.test;
      for (int k : run.e.spec.opponent_counts()) {
        // A refinement round trains on the round before's failed retrievals.
        int n_here = n;
        if (live.refine_round > 0 && phase == Phase::PHASE_TRAIN) {
          auto f = live.round_training.find(k);
          n_here = f == live.round_training.end() ? 0 : f->second;
        }
        total += n_here;
        auto it = live.by_count.find({phase, k});
        if (it == live.by_count.end()) continue;
        mural::v1::Job::CountProgress* c = j.add_counts();
        c->set_phase(phase);
        c->set_opponents(k);
        c->set_done(it->second.first);
        c->set_total(n_here);
        c->set_successes(it->second.second);
        done += it->second.first;
        if (auto curve = live.rl_curves.find(k);
            phase == Phase::PHASE_RL && curve != live.rl_curves.end()) {
          for (const RateSeries::Point& point : curve->second.points()) {
            mural::v1::Job::CountProgress::RatePoint* p = c->add_curve();
            p->set_done(point.done);
            p->set_successes(point.successes);
          }
        }
      }
    }
    for (const mural::v1::Job::CaseCount& c : live.cases) *j.add_cases() = c;
    const absl::Time now = options_.clock->Now();
    int active = 0;
    for (const auto& [id, w] : workers_) active += now - w.last_seen < 2 * options_.lease ? 1 : 0;
    j.set_active_workers(active);
    const double secs = absl::ToDoubleSeconds(now - run.started);
    const bool ended = experiment::IsTerminal(live.state);
    if (secs > 0 && live.run_here > 0) {
      j.set_trials_per_second(static_cast<double>(live.run_here) / secs);
      if (!ended) j.set_eta_seconds(static_cast<double>(total - done) / j.trials_per_second());
    }
  }
  return j;
}

absl::StatusOr<mural::v1::Job> Coordinator::GetJob(int64_t id) {
  absl::MutexLock lock(&mu_);
  MURAL_ASSIGN_OR_RETURN(const JobRecord r, store_->GetJob(id));
  return Describe(r);
}

absl::StatusOr<std::vector<mural::v1::Job>> Coordinator::ListJobs() {
  absl::MutexLock lock(&mu_);
  MURAL_ASSIGN_OR_RETURN(const std::vector<JobRecord> jobs, store_->ListJobs());
  std::vector<mural::v1::Job> out;
  for (const JobRecord& r : jobs) out.push_back(Describe(r));
  return out;
}

absl::StatusOr<std::string> Coordinator::Output(int64_t job, const std::string& name) {
  absl::MutexLock lock(&mu_);
  MURAL_RETURN_IF_ERROR(store_->GetJob(job).status());  // NOT_FOUND names the job
  return store_->GetOutput(job, name);
}

absl::StatusOr<std::string> Coordinator::Register(const std::string& name, int cores,
                                                  const std::string& backend) {
  absl::MutexLock lock(&mu_);
  const absl::Time now = options_.clock->Now();
  ExpireWorkers(now, /*force=*/true);
  if (static_cast<int>(workers_.size()) >= options_.max_workers) {
    return absl::ResourceExhaustedError(absl::StrCat("the registry holds ", workers_.size(),
                                                     " workers, its limit; try again later"));
  }
  // The epoch keeps ids apart across restarts: a worker id from before one is unknown here.
  const std::string id =
      absl::StrCat(name.empty() ? "worker" : name, "#", store_->epoch(), ".", next_worker_++);
  workers_[id] = WorkerRecord{name, cores, NormalizedBackend(backend), now};
  return id;
}

absl::Status Coordinator::Known(const std::string& worker) {
  if (workers_.count(worker)) return absl::OkStatus();
  return absl::NotFoundError(
      absl::StrCat("unknown worker ", QuoteInput(worker), ": register again"));
}

void Coordinator::Seen(const std::string& worker, int leased, int accepted) {
  auto it = workers_.find(worker);
  if (it == workers_.end()) return;
  it->second.last_seen = options_.clock->Now();
  it->second.leased += leased;
  it->second.accepted += accepted;
}

void Coordinator::ExpireWorkers(absl::Time now, bool force) {
  if (!force && now - workers_expired_ < absl::Seconds(1)) return;
  workers_expired_ = now;
  if (std::erase_if(workers_, [&](const auto& w) {
        return now - w.second.last_seen > options_.worker_expiry;
      }) > 0) {
    leasing_threads_at_ = absl::InfinitePast();  // FairShare counts again
  }
}

std::vector<mural::v1::WorkerInfo> Coordinator::Workers() {
  absl::MutexLock lock(&mu_);
  const absl::Time now = options_.clock->Now();
  ExpireWorkers(now, /*force=*/true);
  std::vector<mural::v1::WorkerInfo> out;
  for (const auto& [id, w] : workers_) {
    mural::v1::WorkerInfo& info = out.emplace_back();
    info.set_id(id);
    info.set_name(w.name);
    info.set_cores(w.cores);
    info.set_active(now - w.last_seen < 2 * options_.lease);
    info.set_last_seen_ms(absl::ToInt64Milliseconds(now - w.last_seen));
    info.set_tasks_leased(w.leased);
    info.set_results_accepted(w.accepted);
    info.set_backend(w.backend);
  }
  return out;
}

absl::StatusOr<mural::v1::Job> Coordinator::Cancel(int64_t id) {
  absl::MutexLock lock(&mu_);
  MURAL_ASSIGN_OR_RETURN(JobRecord r, store_->GetJob(id));
  auto it = runs_.find(id);
  const JobState state = it != runs_.end() ? LiveOf(it->second.get()).state : r.state;
  if (experiment::IsTerminal(state)) {
    return absl::FailedPreconditionError(
        absl::StrCat("job ", id, " has already ended: ", experiment::JobStateName(state)));
  }
  const JobState cancelled = JobState::JOB_STATE_CANCELLED;
  MURAL_RETURN_IF_ERROR(store_->SetJobState(id, cancelled, "cancelled by a user"));
  r.state = cancelled;
  r.reason = "cancelled by a user";
  if (it != runs_.end()) {
    LiveOf(it->second.get()).cancelled = true;
    LiveOf(it->second.get()).state = cancelled;
  }
  return Describe(r);
}

absl::StatusOr<std::vector<mural::v1::Task>> Coordinator::Lease(const std::string& worker,
                                                                int max_tasks) {
  if (max_tasks < 1 || max_tasks > 256) {
    return absl::InvalidArgumentError("max_tasks must be in 1..256");
  }
  absl::MutexLock lock(&mu_);
  ExpireWorkers(options_.clock->Now(), /*force=*/false);
  MURAL_RETURN_IF_ERROR(Known(worker));
  Seen(worker, 0, 0);  // before the long poll: no expiry may forget a worker that is asking
  WorkerRecord& record = workers_.at(worker);
  // A worker joining the leasing ones changes the fair split at once (FairShare's count).
  if (options_.clock->Now() - record.last_leased >= 2 * options_.lease) {
    leasing_threads_at_ = absl::InfinitePast();
  }
  record.last_leased = options_.clock->Now();
  std::vector<mural::v1::Task> out;
  // Only tasks of jobs this worker's backend runs, or of jobs none ran yet: a job never
  // mixes backends.
  auto may_take = [&](int64_t task) ABSL_NO_THREAD_SAFETY_ANALYSIS {
    auto p = pending_.find(task);
    if (p == pending_.end()) return true;
    auto b = job_backends_.find(p->second.job->id);
    return b == job_backends_.end() || b->second == record.backend;
  };
  // One RL task per lease: a worker runs its lease's tasks one after another, and a chain
  // waits on its task (the others of the lease are run after it).
  std::vector<LeaseTable::Lease> got =
      leases_.Acquire(worker, FairShare(max_tasks), options_.clock->Now(), 1, may_take);
  if (got.empty()) {
    // Long poll: an RL round's next trials appear moments after its last result, and a
    // worker told "nothing" would otherwise sleep through them. A condition variable, not
    // mu_.Await: a thousand waiting leases would otherwise be re-checked at every unlock of
    // mu_ (WakeLeasers signals them when tasks are queued).
    const absl::Time until = absl::Now() + options_.long_poll;
    ++waiting_leases_;
    while (!stopping_ && leases_.queued() == 0 && !work_cv_.WaitWithDeadline(&mu_, until)) {
    }
    if (!stopping_ && leases_.queued() > 0 && Known(worker).ok()) {
      got = leases_.Acquire(worker, FairShare(max_tasks), options_.clock->Now(), 1, may_take);
    }
    // Queued tasks of other backends only: wait on for new ones rather than answer at once,
    // or such a worker would lease in a tight loop.
    while (got.empty() && !stopping_ && !work_cv_.WaitWithDeadline(&mu_, until)) {
      if (Known(worker).ok()) {
        got = leases_.Acquire(worker, FairShare(max_tasks), options_.clock->Now(), 1, may_take);
      }
    }
    --waiting_leases_;
  }
  Seen(worker, static_cast<int>(got.size()), 0);
  for (const LeaseTable::Lease& l : got) {
    auto it = pending_.find(l.task);
    if (it == pending_.end()) continue;
    Pending& p = it->second;
    if (LiveOf(p.job).cancelled || LiveOf(p.job).failed) continue;  // its batch drops it soon
    if (job_backends_.emplace(p.job->id, record.backend).second) {
      // Its first lease: the job runs on this worker's backend from now on, across restarts.
      spdlog::info("job {}: trials run {}", p.job->id, record.backend);
      if (absl::Status s = store_->PutOutput(p.job->id, kBackendOutput, record.backend); !s.ok()) {
        spdlog::error("job {}: the store did not record its backend: {}", p.job->id, s.message());
      }
    }
    mural::v1::Task& t = out.emplace_back();
    t.set_job(p.job->id);
    t.set_task(l.task);
    t.set_attempt(l.attempt);
    t.set_token(l.token);
    t.set_phase(p.phase);
    t.set_opponents(p.opponents);
    t.set_index(p.index);
    t.set_refine_round(p.refine_round);
    for (const std::string& h : p.plan_hashes) t.add_plan_hashes(h);
    for (const mural::v1::PlanDelta& d : p.plan_deltas) *t.add_plan_deltas() = d;
    if (p.count > 1) {
      t.set_count(p.count);
      t.set_round_size(p.round);
    }
  }
  return out;
}

int64_t Coordinator::LeasingThreads() {
  // A claimed core count weighs only while its worker leases, and at most
  // max_counted_cores. The sum over the registry is counted again at most every 100 ms
  // (and when a worker joins or leaves): a lease must not cost a walk over a thousand
  // workers.
  const absl::Time now = options_.clock->Now();
  if (now - leasing_threads_at_ >= absl::Milliseconds(100) || now < leasing_threads_at_) {
    leasing_threads_ = 0;
    for (const auto& [id, w] : workers_) {
      if (now - w.last_leased < 2 * options_.lease) {
        leasing_threads_ += std::clamp(w.cores, 1, std::max(1, options_.max_counted_cores));
      }
    }
    leasing_threads_at_ = now;
  }
  return leasing_threads_;
}

int Coordinator::FairShare(int max_tasks) {
  // The queue split over the threads of the workers leasing lately: a worker asking for a
  // batch must not take all of a small round while others' threads idle.
  const int64_t threads = LeasingThreads();
  const int64_t queued = static_cast<int64_t>(leases_.queued());
  const int64_t share =
      (queued + std::max<int64_t>(1, threads) - 1) / std::max<int64_t>(1, threads);
  return static_cast<int>(std::clamp<int64_t>(share, 1, max_tasks));
}

absl::Status Coordinator::Renew(const LeaseClaim& claim) {
  absl::MutexLock lock(&mu_);
  MURAL_RETURN_IF_ERROR(Known(claim.worker));
  Seen(claim.worker, 0, 0);
  const absl::Status renewed = leases_.Renew(claim, options_.clock->Now());
  WakeLeasers();  // Renew reclaims lapsed leases first
  return renewed;
}

absl::Status Coordinator::Release(const LeaseClaim& claim, const std::string& failure) {
  absl::MutexLock lock(&mu_);
  MURAL_RETURN_IF_ERROR(Known(claim.worker));
  Seen(claim.worker, 0, 0);
  MURAL_RETURN_IF_ERROR(failure.empty() ? leases_.Release(claim) : leases_.Fail(claim, failure));
  WakeLeasers();
  return absl::OkStatus();
}

void Coordinator::WakeLeasers() {
  const size_t queued = leases_.queued();
  if (queued == 0 || waiting_leases_ == 0) return;
  if (queued >= static_cast<size_t>(waiting_leases_)) {
    work_cv_.SignalAll();
    return;
  }
  for (size_t i = 0; i < queued; ++i) work_cv_.Signal();
}

std::vector<absl::StatusOr<bool>> Coordinator::Commit(std::vector<Store::NewResult> rows) {
  absl::MutexLock lock(&commit_mu_);
  const uint64_t first_ticket = enqueued_ + 1;
  for (Store::NewResult& r : rows) {
    ++enqueued_;
    commit_queue_.push_back(std::move(r));
  }
  const uint64_t last_ticket = enqueued_;
  while (committed_ < last_ticket) {
    if (committing_) {
      // Woken when the running commit ends: its tickets are done, or this one leads next.
      commit_cv_.Wait(&commit_mu_);
      continue;
    }
    // Lead: commit everything queued (tickets committed_+1 .. enqueued_).
    committing_ = true;
    std::vector<Store::NewResult> batch;
    batch.swap(commit_queue_);
    const uint64_t first = committed_ + 1, last = enqueued_;
    commit_mu_.Unlock();
    const metrics::Stopwatch commit_time;
    absl::StatusOr<std::vector<bool>> stored = store_->PutResults(batch);
    if (options_.metrics) options_.metrics->Committed(batch.size(), commit_time.Seconds());
    commit_mu_.Lock();
    for (uint64_t t = first; t <= last; ++t) {
      commit_outcomes_[t] = stored.ok() ? absl::StatusOr<bool>((*stored)[t - first])
                                        : absl::StatusOr<bool>(stored.status());
    }
    committed_ = last;
    committing_ = false;
    commit_cv_.SignalAll();
  }
  std::vector<absl::StatusOr<bool>> outcomes;
  for (uint64_t t = first_ticket; t <= last_ticket; ++t) {
    outcomes.push_back(std::move(commit_outcomes_[t]));
    commit_outcomes_.erase(t);
  }
  return outcomes;
}

absl::StatusOr<bool> Coordinator::Report(const LeaseClaim& claim,
                                         const mural::v1::TrialResult& result) {
  return Report({{claim, {&result}}}).front();
}

namespace {

// A task's results as one mural.v1.TrialResults (the store's row for the task), written
// from the messages without copying them into one.
std::string SerializeRun(const std::vector<const mural::v1::TrialResult*>& results) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream stream(&out);
    google::protobuf::io::CodedOutputStream coded(&stream);
    using google::protobuf::internal::WireFormatLite;
    for (const mural::v1::TrialResult* r : results) {
      coded.WriteTag(WireFormatLite::MakeTag(mural::v1::TrialResults::kResultsFieldNumber,
                                             WireFormatLite::WIRETYPE_LENGTH_DELIMITED));
      coded.WriteVarint32(static_cast<uint32_t>(r->ByteSizeLong()));  // also caches the sizes
      r->SerializeWithCachedSizes(&coded);
    }
  }
  return out;
}

// Outside the lock. A result that does not parse is refused later, once its claim is known
// to be a live lease: a stale claim must not end anyone's lease.
std::vector<Coordinator::ParsedTrials> ParseReports(
    const std::vector<Coordinator::ReportIn>& reports) {
  std::vector<Coordinator::ParsedTrials> parsed;
  for (const Coordinator::ReportIn& in : reports) {
    std::vector<experiment::TrialResult> trials;
    absl::Status bad;
    for (const mural::v1::TrialResult* proto : in.results) {
      absl::StatusOr<experiment::TrialResult> r = experiment::FromProto(*proto);
      if (!r.ok()) {
        bad = absl::InvalidArgumentError(r.status().message());
        break;
      }
      trials.push_back(*std::move(r));
    }
    parsed.push_back(bad.ok() ? Coordinator::ParsedTrials(std::move(trials)) : bad);
  }
  return parsed;
}

}  // namespace

std::vector<absl::StatusOr<bool>> Coordinator::Report(const std::vector<ReportIn>& reports) {
  std::vector<ParsedTrials> parsed = ParseReports(reports);
  std::vector<absl::StatusOr<bool>> out(reports.size(), false);
  std::vector<Store::NewResult> rows;
  std::vector<bool> has_row(reports.size(), false);  // reports[i] added a row to commit
  {
    absl::MutexLock lock(&mu_);
    const absl::Time now = options_.clock->Now();
    for (size_t i = 0; i < reports.size(); ++i) {
      if (std::optional<absl::StatusOr<bool>> ends = Admit(reports[i].claim, parsed[i], now)) {
        if (options_.metrics) {
          options_.metrics->Ended(TaskKey(reports[i].claim.task), reports[i].results.size(), *ends);
        }
        out[i] = *std::move(ends);
        continue;
      }
      const Pending& p = pending_.at(reports[i].claim.task);
      // One row for the task's trials, checked by FromProto above and stored as they came.
      rows.push_back({p.job->id,
                      {p.phase, p.opponents, p.index, p.refine_round},
                      p.count,
                      SerializeRun(reports[i].results)});
      has_row[i] = true;
    }
    WakeLeasers();  // Check reclaims lapsed leases; a misfit's task is queued again
  }
  if (rows.empty()) return out;
  // Durable before acknowledged; reports arriving meanwhile share the transaction.
  const std::vector<absl::StatusOr<bool>> stored = Commit(std::move(rows));
  absl::MutexLock lock(&mu_);
  Deliver(reports, parsed, has_row, stored, out);
  return out;
}

std::optional<absl::StatusOr<bool>> Coordinator::Admit(const LeaseClaim& claim,
                                                       const ParsedTrials& parsed, absl::Time now) {
  MURAL_RETURN_IF_ERROR(Known(claim.worker));
  Seen(claim.worker, 0, 0);
  MURAL_RETURN_IF_ERROR(leases_.Check(claim, now));
  if (leases_.done(claim.task)) return false;  // the accepted claim again: a repeat
  auto it = pending_.find(claim.task);
  if (it == pending_.end()) {  // a live lease always has its pending task
    return absl::InternalError(absl::StrCat("task ", claim.task, " is not pending"));
  }
  const Pending& p = it->second;
  if (const JobLive& live = LiveOf(p.job); live.cancelled || live.failed) {
    // its batch has not noticed yet
    return absl::FailedPreconditionError(
        absl::StrCat("job ", p.job->id, " has ended: ", live.cancelled ? "cancelled" : "failed"));
  }
  if (absl::Status misfit = Misfit(claim, p, parsed); !misfit.ok()) {
    // Not the trials asked for: this lease ends and another worker gets the task.
    MURAL_RETURN_IF_ERROR(leases_.Revoke(claim));  // Check passed: unexpected
    WakeLeasers();
    return absl::InvalidArgumentError(absl::StrCat(misfit.message(), "; the task is leased again"));
  }
  absl::StatusOr<LeaseTable::Accepted> accepted = leases_.Complete(claim, now);
  if (!accepted.ok()) return accepted.status();
  if (*accepted != LeaseTable::Accepted::kFirst) return false;
  return std::nullopt;
}

absl::Status Coordinator::Misfit(const LeaseClaim& claim, const Pending& p,
                                 const ParsedTrials& parsed) {
  if (!parsed.ok()) return parsed.status();
  if (parsed->size() != static_cast<size_t>(p.count)) {
    return absl::InvalidArgumentError(
        absl::StrCat("task ", claim.task, " has ", p.count, " trials, not ", parsed->size()));
  }
  for (const experiment::TrialResult& r : *parsed) {
    if (static_cast<int>(r.agents.size()) != p.job->e.spec.team_size()) {
      return absl::InvalidArgumentError(absl::StrCat("task ", claim.task, ": a result for ",
                                                     r.agents.size(), " team members, not ",
                                                     p.job->e.spec.team_size()));
    }
  }
  return absl::OkStatus();
}

void Coordinator::Deliver(const std::vector<ReportIn>& reports, std::vector<ParsedTrials>& parsed,
                          const std::vector<bool>& has_row,
                          const std::vector<absl::StatusOr<bool>>& stored,
                          std::vector<absl::StatusOr<bool>>& out) {
  size_t row = 0;
  for (size_t i = 0; i < reports.size(); ++i) {
    if (!has_row[i]) continue;
    const absl::StatusOr<bool>& committed = stored[row++];
    out[i] = true;
    auto it = pending_.find(reports[i].claim.task);
    if (it == pending_.end()) continue;  // its batch ended meanwhile (cancelled, failed)
    Pending& p = it->second;
    if (!committed.ok()) {
      LiveOf(p.job).failed = true;
      LiveOf(p.job).failure = std::string(committed.status().message());
      out[i] = committed.status();
      continue;
    }
    const size_t trials = parsed[i]->size();
    for (size_t j = 0; j < trials; ++j) {
      p.batch->results[p.slot_index + j] = std::move((*parsed[i])[j]);
      p.batch->arrivals.push_back(p.slot_index + j);
    }
    Seen(reports[i].claim.worker, 0, static_cast<int>(trials));
    if (options_.metrics) options_.metrics->Accepted(p.phase, p.opponents, trials);
    ErasePending(reports[i].claim.task);
  }
}

std::optional<std::pair<experiment::Phase, int>> Coordinator::TaskKey(int64_t task) const {
  auto it = pending_.find(task);
  if (it == pending_.end()) return std::nullopt;
  return std::pair{it->second.phase, it->second.opponents};
}

void Coordinator::ErasePending(int64_t task) {
  auto it = pending_.find(task);
  if (it == pending_.end()) return;
  // A plan version no pending trial uses is dropped (RL makes a new one every round).
  for (const std::string& h : it->second.plan_hashes) {
    if (--plan_refs_[h] == 0) {
      plan_refs_.erase(h);
      plans_.erase(h);
    }
  }
  pending_.erase(it);
}

absl::StatusOr<std::string> Coordinator::Plan(const std::string& hash) {
  absl::MutexLock lock(&mu_);
  auto it = plans_.find(hash);
  if (it == plans_.end()) return absl::NotFoundError(absl::StrCat("no plan ", QuoteInput(hash)));
  // A delta version is printed when a worker without its base asks; its chain does not move
  // on while a trial that uses it is pending.
  if (it->second.text.empty()) it->second.text = plans::PrintPlan(*it->second.live);
  return it->second.text;
}

absl::StatusOr<mural::v1::ExperimentSpec> Coordinator::JobSpec(int64_t job) {
  absl::MutexLock lock(&mu_);
  auto it = runs_.find(job);
  if (it == runs_.end()) return absl::NotFoundError(absl::StrCat("no running job ", job));
  return it->second->e.spec;  // fixed for the run (job_run.h): no copy races a writer
}

}  // namespace mural::coordinator
