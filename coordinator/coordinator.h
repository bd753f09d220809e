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
//   ... workers: c.Lease(worker, 4), c.Renew(...), c.Report(...) ...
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
#include "coordinator/lease_table.h"
#include "coordinator/store.h"
#include "experiment/driver.h"
#include "mural/v1/cluster.pb.h"

namespace mural::coordinator {

class Coordinator {
 public:
  struct Options {
    absl::Duration lease = absl::Seconds(20);
    int max_attempts = 5;
    absl::Duration straggler_after = absl::Seconds(60);
    // How long LeaseTasks waits for work before answering "none".
    absl::Duration long_poll = absl::Milliseconds(500);
    size_t max_spec_bytes = 1 << 20;
    size_t max_plan_bytes = 64 << 20;
    // Trials per task: training, retrieval and search (consecutive trials of a phase and
    // opponent count), and an RL chain's pieces (whole rounds, or parts of a large round).
    // Bigger tasks cost fewer round trips; smaller ones spread a small job over more workers.
    int task_trials = 8;
    int rl_task_trials = 200;
  };

  Coordinator(Store* store, Options options);
  ~Coordinator();  // stops the job threads (their jobs stay unfinished in the store)

  // Starts a thread for every job the store holds unfinished.
  absl::Status ResumeJobs();

  // INVALID_ARGUMENT with the reason for a bad spec, plan or scale; nothing is stored then.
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

  // Workers.
  std::string Register(const std::string& name, int cores = 0);
  absl::StatusOr<std::vector<mural::v1::Task>> Lease(const std::string& worker, int max_tasks);
  absl::Status Renew(int64_t task, uint64_t token);
  // true: accepted now; false: a repeat of the accepted report. FAILED_PRECONDITION for a
  // stale lease, INVALID_ARGUMENT for a malformed result.
  absl::StatusOr<bool> Report(int64_t task, uint64_t token, const mural::v1::TrialResult& result);
  // Several at once, sharing one commit; an outcome per report, in order.
  struct ReportIn {
    int64_t task = 0;
    uint64_t token = 0;
    std::vector<const mural::v1::TrialResult*> results;  // one per trial of the task
  };
  std::vector<absl::StatusOr<bool>> Report(const std::vector<ReportIn>& reports);
  absl::Status Release(int64_t task, uint64_t token);
  absl::StatusOr<std::string> Plan(const std::string& hash);
  absl::Duration lease() const { return options_.lease; }

 private:
  struct JobRun;
  class RemoteExecutor;
  struct Pending {  // a leased task awaiting its results
    JobRun* job = nullptr;
    std::string key_phase;
    int opponents = 0, index = 0;
    int count = 1;  // trials from index (an RL chain's piece: more than one)
    int round = 1;  // RL: the rounds the piece runs in
    std::vector<std::string> plan_hashes;
    std::vector<mural::v1::PlanDelta> plan_deltas;  // RL: recent deltas of each member's chain
    experiment::TrialResult* slot = nullptr;        // count slots from here
    size_t slot_index = 0;                          // in the batch
    std::vector<size_t>* arrivals = nullptr;        // the batch's filled slots, in arrival order
    std::string worker;                             // who holds the current lease
  };

  void RunJob(JobRun* run);
  void ErasePending(int64_t task) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // Group commit: reports' results go into the queue; whoever finds no commit running
  // commits everything queued in one transaction (one fsync) for all waiting reports.
  std::vector<absl::StatusOr<bool>> Commit(std::vector<Store::NewResult> rows)
      ABSL_LOCKS_EXCLUDED(mu_, commit_mu_);
  void Seen(const std::string& worker, int leased, int accepted) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  // How many of up to `max_tasks` queued tasks one lease may take.
  int FairShare(int max_tasks) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  struct WorkerRecord {
    std::string name;
    int cores = 0;
    absl::Time last_seen;
    int64_t leased = 0, accepted = 0;
  };
  mural::v1::Job Describe(const JobRecord& r) ABSL_SHARED_LOCKS_REQUIRED(mu_);

  Store* store_;
  Options options_;
  absl::Mutex mu_;
  LeaseTable leases_ ABSL_GUARDED_BY(mu_);
  std::map<int64_t, Pending> pending_ ABSL_GUARDED_BY(mu_);  // task id ->
  struct PlanSource {
    std::string text;                   // empty until asked for, for a delta version
    const plans::Plan* live = nullptr;  // the driver's plan, unchanged while trials use it
  };
  std::map<std::string, PlanSource> plans_ ABSL_GUARDED_BY(mu_);  // hash ->
  std::map<std::string, int> plan_refs_ ABSL_GUARDED_BY(mu_);     // pending trials using it
  std::map<int64_t, std::unique_ptr<JobRun>> runs_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, WorkerRecord> workers_ ABSL_GUARDED_BY(mu_);
  int64_t next_task_ ABSL_GUARDED_BY(mu_) = 1;
  int next_worker_ ABSL_GUARDED_BY(mu_) = 1;
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;

  absl::Mutex commit_mu_;
  std::vector<Store::NewResult> commit_queue_ ABSL_GUARDED_BY(commit_mu_);
  uint64_t enqueued_ ABSL_GUARDED_BY(commit_mu_) = 0;   // tickets handed out
  uint64_t committed_ ABSL_GUARDED_BY(commit_mu_) = 0;  // tickets whose batch finished
  bool committing_ ABSL_GUARDED_BY(commit_mu_) = false;
  std::map<uint64_t, absl::StatusOr<bool>> commit_outcomes_ ABSL_GUARDED_BY(commit_mu_);
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_COORDINATOR_H_
