// The coordinator (DESIGN §4.6): jobs submitted by users run the experiment driver of
// `mural run` with the workers as its executor. Every trial the driver asks for becomes a
// leased task (LeaseTable); a worker's accepted result is committed to the store before it
// is acknowledged, and the driver gets results in request order — so a job's merged plan,
// RL plans and report are the bytes `mural run` writes, whatever the workers do. A
// restarted coordinator resumes every unfinished job: its driver runs again and finds each
// stored result instead of leasing the trial again.
//
//   Coordinator c(store, {.lease = absl::Seconds(20)});
//   c.ResumeJobs();
//   absl::StatusOr<mural::v1::Job> job = c.Submit(spec_text, plan_text, 0.1);
//   ... workers: id = *c.Register("w"), c.Lease(id, 4), c.Renew(claim), c.Report(claim, r) ...
//
// Fencing: task ids carry the store's epoch (one more at every start), lease tokens are
// random, and a lease is its worker's: renewing, releasing and reporting quote the whole
// LeaseClaim (task, attempt, token, worker), so a result lands only on the lease it was run
// for. Every job runs within Options::limits, checked at submit and again at resume.
#ifndef MURAL_COORDINATOR_COORDINATOR_H_
#define MURAL_COORDINATOR_COORDINATOR_H_

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/clock.h"
#include "coordinator/lease_table.h"
#include "coordinator/store.h"
#include "experiment/driver.h"
#include "experiment/limits.h"
#include "mural/v1/cluster.pb.h"

namespace mural::coordinator {

class CoordinatorMetrics;  // coordinator/metrics.h

class Coordinator {
 public:
  struct Options {
    absl::Duration lease = absl::Seconds(20);
    int max_attempts = 5;
    absl::Duration straggler_after = absl::Seconds(60);
    // How long LeaseTasks waits for work before answering "none".
    absl::Duration long_poll = absl::Milliseconds(500);
    // What one job may ask for (trials, cycles, spec and plan size): experiment/limits.h.
    experiment::Limits limits;
    // The worker registry: a worker not heard from for worker_expiry is forgotten (it
    // registers again); at most max_workers at once; a worker's claimed cores weigh at most
    // max_counted_cores in the fair split of the queue, and only while it leases.
    absl::Duration worker_expiry = absl::Minutes(2);
    int max_workers = 10000;
    int max_counted_cores = 256;
    // Trials per task: training, retrieval and search (consecutive trials of a phase and
    // opponent count), and an RL chain's pieces (whole rounds, or parts of a large round).
    // Bigger tasks cost fewer round trips; smaller ones spread a small job over more workers.
    int task_trials = 8;
    int rl_task_trials = 200;
    // Where leases, worker expiry and rates read the time (base/clock.h): a ManualClock in
    // tests makes a lapse a step of the test.
    Clock* clock = Clock::Real();
    // Where the hot paths count (coordinator/metrics.h), if anywhere; it outlives this.
    CoordinatorMetrics* metrics = nullptr;
  };

  Coordinator(Store* store, Options options);
  ~Coordinator();  // stops the job threads (their jobs stay unfinished in the store)

  // Starts a thread for every job the store holds unfinished. A stored job beyond today's
  // limits fails with the reason instead.
  absl::Status ResumeJobs();

  // INVALID_ARGUMENT with the reason for a bad spec, plan or scale, or one beyond the limits
  // (naming the field and the limit); nothing is stored then. Scale 0 means 1 (unset).
  absl::StatusOr<mural::v1::Job> Submit(const std::string& spec, const std::string& plan,
                                        double scale);
  absl::StatusOr<mural::v1::Job> GetJob(int64_t id);
  absl::StatusOr<std::vector<mural::v1::Job>> ListJobs();
  // A finished job's outputs: "merged.mpl", "rl-A-3opp.mpl", "report.json", ...; the
  // skeletal plan ("skeletal.mpl") from submission on. NOT_FOUND otherwise.
  absl::StatusOr<std::string> Output(int64_t job, const std::string& name);
  // Stops a job that has not ended: its trials are no longer leased, results for them are
  // refused, its state is "cancelled". FAILED_PRECONDITION for a job that already ended.
  absl::StatusOr<mural::v1::Job> Cancel(int64_t id);
  std::vector<mural::v1::WorkerInfo> Workers();

  // Workers. Every call but Register names a registered worker: NOT_FOUND ("register
  // again") for one this coordinator does not know (expired, or before a restart).
  // RESOURCE_EXHAUSTED when the registry is full.
  // `backend` is where the worker's trials run (RegisterWorkerRequest.backend; empty:
  // in-process). A job's tasks are leased only to workers of the backend that leased its
  // first one, which the job keeps (GetJob's backend; stored, so a restart keeps it too).
  absl::StatusOr<std::string> Register(const std::string& name, int cores = 0,
                                       const std::string& backend = "");
  absl::StatusOr<std::vector<mural::v1::Task>> Lease(const std::string& worker, int max_tasks);
  absl::Status Renew(const LeaseClaim& claim);
  // true: accepted now; false: a repeat of the accepted report. FAILED_PRECONDITION for a
  // claim that holds no live lease; INVALID_ARGUMENT for a result that does not fit its task
  // (malformed, another number of trials or team size): that lease ends and the task is
  // leased again, so a bad worker never fails a job.
  absl::StatusOr<bool> Report(const LeaseClaim& claim, const mural::v1::TrialResult& result);
  // Several at once, sharing one commit; an outcome per report, in order.
  struct ReportIn {
    LeaseClaim claim;
    std::vector<const mural::v1::TrialResult*> results;  // one per trial of the task
  };
  std::vector<absl::StatusOr<bool>> Report(const std::vector<ReportIn>& reports);
  // A report's trials as parsed from the wire, or why they do not parse.
  using ParsedTrials = absl::StatusOr<std::vector<experiment::TrialResult>>;
  // A lease given back: `failure` empty when draining (the attempt not counted), or the
  // worker's reason for not running the task (a failed attempt; LeaseTable::Fail).
  absl::Status Release(const LeaseClaim& claim, const std::string& failure = "");
  absl::StatusOr<std::string> Plan(const std::string& hash);
  // The spec a job's trials run (scaled): NOT_FOUND for a job this process does not run.
  absl::StatusOr<mural::v1::ExperimentSpec> JobSpec(int64_t job);
  absl::Duration lease() const { return options_.lease; }

 private:
  struct JobRun;         // coordinator/job_run.h
  struct JobLive;        // a JobRun's state under mu_
  class RemoteExecutor;  // coordinator/remote_executor.h
  // The trials of one RemoteExecutor::RunTasks call. Owned by the call and by each of its
  // pending tasks together, and the call removes all of its tasks on every exit, so a
  // result never lands in memory that is gone.
  struct Batch {
    std::vector<experiment::TrialResult> results;  // a slot per trial
    std::vector<size_t> arrivals;                  // filled slots, in arrival order (mu_)
  };
  struct Pending {          // a leased task awaiting its results
    JobRun* job = nullptr;  // outlives its pending tasks (its thread removes them)
    experiment::Phase phase = experiment::Phase::PHASE_TRAIN;
    int opponents = 0, index = 0;
    int count = 1;         // trials from index (an RL chain's piece: more than one)
    int round = 1;         // RL: the rounds the piece runs in
    int refine_round = 0;  // §6.1 item 2: the refinement round, 0 for the pipeline
    std::vector<std::string> plan_hashes;
    std::vector<mural::v1::PlanDelta> plan_deltas;  // RL: recent deltas of each member's chain
    std::shared_ptr<Batch> batch;
    size_t slot_index = 0;  // the task's first slot in the batch
  };

  using JobState = experiment::JobState;
  // Makes `run` known (its live state starting at `state`) and starts its thread.
  void StartRun(std::unique_ptr<JobRun> run, JobState state) ABSL_LOCKS_EXCLUDED(mu_);
  void RunJob(JobRun* run);
  // A run's live state (coordinator/job_run.h): only with mu_ held.
  JobLive& LiveOf(JobRun* run) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  const JobLive& LiveOf(const JobRun* run) const ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // The store's copy of a job's state; a store that fails is logged, not fatal (see there).
  void RecordState(int64_t job, JobState state, absl::string_view reason = "");
  // A job's texts as its trials run them, where a job enters this process (submit,
  // resume): checked against the limits, parsed, validated and scaled, once. Errors are
  // INVALID_ARGUMENT, "beyond the limits: ..." for a limit.
  absl::StatusOr<experiment::Experiment> Enter(const JobRecord& r, const std::string& source);
  void ErasePending(int64_t task) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // A pending task's phase and opponent count (for metrics); nullopt once it is gone.
  std::optional<std::pair<experiment::Phase, int>> TaskKey(int64_t task) const
      ABSL_SHARED_LOCKS_REQUIRED(mu_);
  // Reporting, in steps: ParseReports (outside the lock), Admit each report (its outcome if
  // it ends there: refused, a repeat; nullopt for results to commit), Commit, Deliver the
  // committed results to their batches.
  std::optional<absl::StatusOr<bool>> Admit(const LeaseClaim& claim, const ParsedTrials& parsed,
                                            absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Why a live lease's results are not the trials its task asked for (OK when they are).
  static absl::Status Misfit(const LeaseClaim& claim, const Pending& p, const ParsedTrials& parsed);
  void Deliver(const std::vector<ReportIn>& reports, std::vector<ParsedTrials>& parsed,
               const std::vector<bool>& has_row, const std::vector<absl::StatusOr<bool>>& stored,
               std::vector<absl::StatusOr<bool>>& out) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Group commit: reports' results go into the queue; whoever finds no commit running
  // commits everything queued in one transaction (one fsync) for all waiting reports.
  std::vector<absl::StatusOr<bool>> Commit(std::vector<Store::NewResult> rows)
      ABSL_LOCKS_EXCLUDED(mu_, commit_mu_);
  // NOT_FOUND unless `worker` is registered.
  absl::Status Known(const std::string& worker) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Seen(const std::string& worker, int leased, int accepted) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Forgets workers not heard from for worker_expiry (at most once a second unless forced).
  void ExpireWorkers(absl::Time now, bool force) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // The trial threads of the workers that leased lately (each worker's claimed cores).
  int64_t LeasingThreads() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // How many of up to `max_tasks` queued tasks one lease may take.
  int FairShare(int max_tasks) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Wakes as many long-polling leases as there are queued tasks: call it wherever tasks
  // are queued (new, released, revoked, lapsed).
  void WakeLeasers() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  struct WorkerRecord {
    std::string name;
    int cores = 0;
    std::string backend;  // "in-process" or "soccer-server CMD"
    absl::Time last_seen;
    absl::Time last_leased = absl::InfinitePast();
    int64_t leased = 0, accepted = 0;
  };
  mural::v1::Job Describe(const JobRecord& r) ABSL_SHARED_LOCKS_REQUIRED(mu_);

  Store* store_;
  Options options_;
  absl::Mutex mu_;
  LeaseTable leases_ ABSL_GUARDED_BY(mu_);
  // Each job's backend, once its first task was leased (from the store at start-up).
  std::map<int64_t, std::string> job_backends_ ABSL_GUARDED_BY(mu_);
  std::map<int64_t, Pending> pending_ ABSL_GUARDED_BY(mu_);  // task id ->
  struct PlanSource {
    std::string text;                   // empty until asked for, for a delta version
    const plans::Plan* live = nullptr;  // the driver's plan, unchanged while trials use it
  };
  std::map<std::string, PlanSource> plans_ ABSL_GUARDED_BY(mu_);  // hash ->
  std::map<std::string, int> plan_refs_ ABSL_GUARDED_BY(mu_);     // pending trials using it
  std::map<int64_t, std::unique_ptr<JobRun>> runs_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, WorkerRecord> workers_ ABSL_GUARDED_BY(mu_);
  int64_t next_task_ ABSL_GUARDED_BY(mu_);  // (the store's epoch << 32) + tasks made
  int64_t next_worker_ ABSL_GUARDED_BY(mu_) = 1;
  absl::Time workers_expired_ ABSL_GUARDED_BY(mu_) = absl::InfinitePast();
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  absl::CondVar work_cv_;  // with mu_: tasks were queued, or the coordinator stops
  int waiting_leases_ ABSL_GUARDED_BY(mu_) = 0;
  // FairShare's count of the leasing workers' threads, and when it was counted.
  int64_t leasing_threads_ ABSL_GUARDED_BY(mu_) = 0;
  absl::Time leasing_threads_at_ ABSL_GUARDED_BY(mu_) = absl::InfinitePast();

  absl::Mutex commit_mu_;
  std::vector<Store::NewResult> commit_queue_ ABSL_GUARDED_BY(commit_mu_);
  uint64_t enqueued_ ABSL_GUARDED_BY(commit_mu_) = 0;   // tickets handed out
  uint64_t committed_ ABSL_GUARDED_BY(commit_mu_) = 0;  // tickets whose batch finished
  bool committing_ ABSL_GUARDED_BY(commit_mu_) = false;
  absl::CondVar commit_cv_;  // with commit_mu_: a commit ended
  std::map<uint64_t, absl::StatusOr<bool>> commit_outcomes_ ABSL_GUARDED_BY(commit_mu_);
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_COORDINATOR_H_
