// The local executor of the experiment driver: a pool of threads on this machine, each
// running whole trials with RunTrial. Results land in request order, so the output does not
// depend on the thread count. Runs called at once (the driver's RL chains beside retrieval
// and search) share the pool's `threads` trial slots, so the machine is never oversubscribed.
//
//   PoolExecutor pool(experiment, /*threads=*/2);
//   absl::StatusOr<ExperimentRun> run = experiment::RunExperiment(scaled_experiment, pool);
//
// An observer sees each trial's result as it finishes (`mural run`'s live success rates);
// it is only told, so it changes no result.
#ifndef MURAL_WORKER_POOL_EXECUTOR_H_
#define MURAL_WORKER_POOL_EXECUTOR_H_

#include <algorithm>
#include <functional>
#include <string>
#include <utility>

#include "absl/synchronization/mutex.h"
#include "experiment/driver.h"
#include "experiment/spec.h"

namespace mural::worker {

class PoolExecutor : public experiment::Executor {
 public:
  // Called as each trial finishes, with its request and result, just before the Run's
  // `done(i)`. The calls of one Run never overlap, but Runs called at once (the driver's RL
  // chains beside retrieval and search) call it at once: it must be thread-safe.
  using TrialObserver = std::function<void(const experiment::TrialRequest& request,
                                           const experiment::TrialResult& result)>;

  // `soccer_server`: where trials run (RunRequest's).
  PoolExecutor(const experiment::Experiment& e, int threads, TrialObserver observer = nullptr,
               std::string soccer_server = "")
      : e_(e),
        threads_(std::max(1, threads)),
        observer_(std::move(observer)),
        soccer_server_(std::move(soccer_server)),
        free_(threads_) {}

  absl::StatusOr<std::vector<experiment::TrialResult>> Run(
      const std::vector<experiment::TrialRequest>& requests,
      const std::function<void(size_t)>& done) override;

 private:
  const experiment::Experiment& e_;
  const int threads_;
  const TrialObserver observer_;
  const std::string soccer_server_;
  absl::Mutex mu_;
  int free_ ABSL_GUARDED_BY(mu_);  // trial slots not in use
};

// One request as a trial: its scenario (training set for training, test set otherwise) and
// the mode of its phase. In-process, or with `soccer_server` a command line on a Soccer
// Server started for the trial (RunTrialOnSoccerServer).
// Errors: RunTrial's (RunTrialOnSoccerServer's), and a request of no known phase.
absl::StatusOr<experiment::TrialResult> RunRequest(const mural::v1::ExperimentSpec& spec,
                                                   const experiment::TrialRequest& request,
                                                   const std::string& soccer_server = "");

// The backend a worker reports (RegisterWorkerRequest.backend) for `soccer_server`.
std::string BackendName(const std::string& soccer_server);

}  // namespace mural::worker

#endif  // MURAL_WORKER_POOL_EXECUTOR_H_
