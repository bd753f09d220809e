// The worker's side of the cluster protocol (DESIGN §4.6), the body of mural-worker: it
// registers with the coordinator, leases tasks, runs their trials (RunRequest), renews the
// leases of what it runs, and reports the results. A result whose lease it lost is dropped;
// results it finished are kept until the coordinator takes them, retried with jittered,
// capped backoff while it is away; a NOT_FOUND for its id (a restarted coordinator) makes
// it register again.
//
// Everything it talks to is injected: the stub (any channel to a coordinator), the sleep
// between retries and renewals, the stop flag. The steps (LeaseBatch, RunTask, Report,
// RenewHeld) are public, so tests drive them one at a time against a real coordinator.
//
//   WorkerClient w(WorkerService::NewStub(channel), {.token = token, .threads = 4});
//   if (!w.Register()) return 1;
//   w.Serve();  // until *options.stop, then what it holds is finished and reported
#ifndef MURAL_WORKER_CLIENT_H_
#define MURAL_WORKER_CLIENT_H_

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/stop_signal.h"
#include "experiment/driver.h"
#include "experiment/spec.h"
#include "experiment/trial_result.h"
#include "mural/v1/cluster.grpc.pb.h"
#include "plans/model.h"

namespace mural::worker {

class WorkerClient {
 public:
  using Results = std::vector<experiment::TrialResult>;  // a task's, one per trial
  static constexpr int kBatch = 8;  // tasks leased (and reported) together per thread

  struct Options {
    std::string token;  // the worker token (sent as "Bearer TOKEN")
    std::string name = "worker";
    int threads = 1;  // trial threads Serve runs (and the cores Register claims)
    // Empty: trials in-process; else a Soccer Server started per trial from this command
    // line (RunRequest). Registered as the worker's backend (BackendName).
    std::string soccer_server = {};
    // How it waits: between retries (Backoff), and in the naps between renewals.
    std::function<void(absl::Duration)> sleep = [](absl::Duration d) { absl::SleepFor(d); };
    // Set (by SIGTERM, or by the client itself when refused for good): stop leasing,
    // finish and report what is held, return from Serve.
    std::atomic<bool>* stop = &StopFlag();
    // Longer than zero: stop by itself (as by *stop) once every lease for this long came
    // back empty and nothing is held, e.g. the pods of a one-shot run once the queue is
    // empty. The time counts from Serve and from the last task; a coordinator that is away
    // does not count as an empty queue.
    absl::Duration exit_when_idle = absl::ZeroDuration();
    // Called (if set) on the trial thread after each trial it ran, with the trial's
    // request, result and wall time in seconds: for metrics, which never change a result.
    std::function<void(const experiment::TrialRequest&, const experiment::TrialResult&, double)>
        on_trial = nullptr;
  };
  // What it has done, for its log and for tests.
  struct Counters {
    int64_t tasks_leased = 0;
    int64_t results_accepted = 0;   // reports the coordinator took as new
    int64_t leases_lost = 0;        // tasks dropped because their lease was not ours any more
    int64_t report_retries = 0;     // ReportResults calls repeated while the coordinator was away
    int64_t plans_fetched = 0;      // whole plan versions asked for with GetPlan
    int64_t plans_from_deltas = 0;  // versions made here from a cached base and RL deltas
    int64_t specs_fetched = 0;      // job specs asked for with GetJobSpec (once per job)
  };

  WorkerClient(std::unique_ptr<mural::v1::WorkerService::StubInterface> stub, Options options);

  // Registers (again: after the coordinator restarted or forgot this worker, it answers
  // NOT_FOUND for the old id). false when refused for good, or told to stop.
  bool Register();
  // Options::threads trial threads (lease, run, report), one reporter and one renewer,
  // until stopped; returns when they have finished.
  void Serve();

  // The steps. LeaseBatch: up to kBatch tasks (none while the coordinator is away, after a
  // backoff; registers again on NOT_FOUND). RunTask: a task's trials, its lease held
  // meanwhile; why not when it cannot be run (Loop then gives the lease back as failed,
  // with that reason, so that the job's failure can name it). Report: until every result
  // is taken, refused for good, or its lease is lost. RenewHeld: one renewal of each lease
  // held; a lease that is not ours any more marks its task lost.
  std::vector<mural::v1::Task> LeaseBatch(int* idle);
  absl::StatusOr<Results> RunTask(const mural::v1::Task& t);
  void Report(const std::vector<std::pair<mural::v1::Task, Results>>& batch);
  void RenewHeld();

  Counters counters();
  std::string id();

 private:
  struct Held {  // a lease, as the coordinator wants it quoted
    int attempt = 0;
    uint64_t token = 0;
    std::string worker;
  };
  using Done = std::pair<mural::v1::Task, Results>;

  void Loop();
  void ReportLoop();
  void RenewLoop();
  void Prepare(grpc::ClientContext& ctx);
  void Backoff(int attempt);
  void ReRegister(const std::string& stale);
  size_t InFlight();
  void Forget(int64_t task);
  // Gives a task's lease back as a failed attempt, with the reason (ReleaseTask's failure).
  void Fail(const mural::v1::Task& t, const absl::Status& why);
  // A plan version a task names: cached by hash; else made from the newest base of its
  // chain's recent deltas that is cached; else fetched.
  absl::StatusOr<std::shared_ptr<const plans::Plan>> PlanFor(const mural::v1::Task& t, int member);
  std::shared_ptr<const plans::Plan> FromDeltas(const mural::v1::Task& t, int member);
  absl::StatusOr<std::shared_ptr<const plans::Plan>> Fetch(const std::string& hash);
  void Cache(const std::string& hash, std::shared_ptr<const plans::Plan> plan);
  // A job's spec (GetJobSpec), asked for once per job and kept by job id; checked against
  // the task's plans (roles, team size) on arrival.
  absl::StatusOr<std::shared_ptr<const mural::v1::ExperimentSpec>> SpecFor(const mural::v1::Task& t,
                                                                           const plans::Plan& plan);
  absl::StatusOr<Results> RunTrials(const mural::v1::Task& t, const mural::v1::ExperimentSpec& spec,
                                    const std::vector<const plans::Plan*>& plans);
  // RunRequest, and Options::on_trial after it.
  absl::StatusOr<experiment::TrialResult> RunOne(const mural::v1::ExperimentSpec& spec,
                                                 const experiment::TrialRequest& q);
  bool Stopping() const { return options_.stop->load(); }

  std::unique_ptr<mural::v1::WorkerService::StubInterface> stub_;
  Options options_;
  std::atomic<int64_t> lease_ms_{20000};
  absl::Mutex register_mu_;                        // one re-registration at a time
  absl::Mutex spec_mu_ ABSL_ACQUIRED_BEFORE(mu_);  // one GetJobSpec at a time
  absl::Mutex mu_;
  std::string id_ ABSL_GUARDED_BY(mu_);
  Counters counters_ ABSL_GUARDED_BY(mu_);
  std::map<int64_t, Held> in_flight_ ABSL_GUARDED_BY(mu_);  // leased, not yet reported
  std::deque<Done> outbox_ ABSL_GUARDED_BY(mu_);            // finished, to report
  absl::Time last_task_ ABSL_GUARDED_BY(mu_);               // when a lease last brought one
  int running_loops_ ABSL_GUARDED_BY(mu_) = 0;
  std::set<int64_t> lost_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, std::shared_ptr<const plans::Plan>> plans_ ABSL_GUARDED_BY(mu_);
  std::deque<std::string> plan_order_ ABSL_GUARDED_BY(mu_);  // plans_ keys, oldest first
  std::map<int64_t, std::shared_ptr<const mural::v1::ExperimentSpec>> specs_
      ABSL_GUARDED_BY(mu_);  // job ->
};

}  // namespace mural::worker

#endif  // MURAL_WORKER_CLIENT_H_
