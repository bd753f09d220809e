// A local run (`mural run`) as a mural.v1.Job, so that its progress is drawn by the renderer
// that draws a cluster's jobs (cli/progress.h): trials done and successes per phase and
// opponent count from the pool's results as they arrive, trials/s and ETA since the run
// started, and the state (training, merging, application, done or failed).
//
//   LocalJob job(experiment, Clock::Real(), [&](const mural::v1::Job& j) { draw(j); });
//   worker::PoolExecutor pool(experiment, threads, [&](const auto& q, const auto& r) {
//     job.TrialDone(q, r);
//   });
//   run = experiment::RunExperiment(experiment, pool, nullptr, [&](auto&) { job.Merged(); });
//   job.End(run.status());
//
// The Job has id 0 (it is no cluster's) and no workers. Thread-safe: the pool reports from
// its trial threads; `on_change` is called with the Job after every change, one call at a
// time, in order, with the LocalJob's lock held (it must not call back into the LocalJob).
#ifndef MURAL_CLI_LOCAL_JOB_H_
#define MURAL_CLI_LOCAL_JOB_H_

#include <functional>
#include <map>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/clock.h"
#include "experiment/driver.h"
#include "experiment/spec.h"
#include "experiment/trial_result.h"
#include "mural/v1/cluster.pb.h"

namespace mural::cli {

class LocalJob {
 public:
  using ChangeFn = std::function<void(const mural::v1::Job& job)>;

  // `e` is scaled (experiment::Scaled): its counts are the phases' totals. The job starts
  // training, with every phase and opponent count listed at 0 done; `on_change` sees it
  // once now. `clock` is not owned.
  LocalJob(const experiment::Experiment& e, Clock* clock, ChangeFn on_change);

  // A trial finished (worker::PoolExecutor's observer). The last training trial makes the
  // job merging; a refinement round's first application trial makes it in application.
  void TrialDone(const experiment::TrialRequest& request, const experiment::TrialResult& result);
  // A refinement round starts (§6.1 item 2; RunExperiment's RoundFn): its progress counts from
  // 0, training's total per count being `retrained` (search stays as the pipeline left it).
  void RoundStarted(int round, const std::map<int, int>& retrained);
  // The merge is done (RunExperiment's MergedFn): the job is in application.
  void Merged();
  // The run ended: done when `status` is ok, else failed with its message.
  void End(const absl::Status& status);

  mural::v1::Job job() const;

 private:
  void ChangedLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  Clock* const clock_;
  const ChangeFn on_change_;
  const absl::Time start_;
  // Where each phase and (phase, opponent count) is in job_'s progress and counts.
  std::map<experiment::Phase, int> phase_index_;
  std::map<std::pair<experiment::Phase, int>, int> count_index_;
  experiment::TrialCounts per_count_;
  mutable absl::Mutex mu_;
  mural::v1::Job job_ ABSL_GUARDED_BY(mu_);
};

}  // namespace mural::cli

#endif  // MURAL_CLI_LOCAL_JOB_H_
