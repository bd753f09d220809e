#include "worker/pool_executor.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "worker/trial.h"

namespace mural::worker {

experiment::TrialResult RunRequest(const experiment::Experiment& e,
                                   const experiment::TrialRequest& request) {
  using experiment::Phase;
  // The driver asks only for the four phases (a task from the wire is checked on arrival).
  const agent::Mode mode = ModeFor(request.phase).value_or(agent::Mode::kTraining);
  const experiment::ScenarioSet set = request.phase == Phase::PHASE_TRAIN
                                          ? experiment::ScenarioSet::kTraining
                                          : experiment::ScenarioSet::kTest;
  return RunTrial(e, request.plans, mode,
                  experiment::MakeScenario(e.spec, set, request.opponents, request.index));
}

absl::StatusOr<std::vector<experiment::TrialResult>> PoolExecutor::Run(
    const std::vector<experiment::TrialRequest>& requests,
    const std::function<void(size_t)>& done) {
  std::vector<experiment::TrialResult> results(requests.size());
  std::atomic<size_t> next{0};
  absl::Mutex mu;  // serializes `done`
  auto work = [&] {
    for (size_t i = next++; i < requests.size(); i = next++) {
      {
        absl::MutexLock lock(&mu_);
        mu_.Await(absl::Condition(
            +[](int* free) { return *free > 0; }, &free_));
        --free_;
      }
      results[i] = RunRequest(e_, requests[i]);
      {
        absl::MutexLock lock(&mu_);
        ++free_;
      }
      if (done) {
        absl::MutexLock lock(&mu);
        done(i);
      }
    }
  };
  const int n = std::clamp(threads_, 1, static_cast<int>(std::max<size_t>(1, requests.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return results;
}

}  // namespace mural::worker
