#include "worker/pool_executor.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "worker/trial.h"

namespace mural::worker {

absl::StatusOr<experiment::TrialResult> RunRequest(const mural::v1::ExperimentSpec& spec,
                                                   const experiment::TrialRequest& request,
                                                   const std::string& soccer_server) {
  const std::optional<agent::Mode> mode = ModeFor(request.phase);
  if (!mode) {
    return absl::InvalidArgumentError(
        absl::StrCat("a trial of no known phase (", request.phase, ")"));
  }
  const experiment::Scenario scenario = experiment::ScenarioOf(spec, request);
  if (soccer_server.empty()) return RunTrial(spec, request.plans, *mode, scenario);
  return RunTrialOnSoccerServer(soccer_server, spec, request.plans, *mode, scenario);
}

std::string BackendName(const std::string& soccer_server) {
  return soccer_server.empty() ? "in-process" : absl::StrCat("soccer-server ", soccer_server);
}

absl::StatusOr<std::vector<experiment::TrialResult>> PoolExecutor::Run(
    const std::vector<experiment::TrialRequest>& requests,
    const std::function<void(size_t)>& done) {
  std::vector<experiment::TrialResult> results(requests.size());
  std::atomic<size_t> next{0};
  absl::Mutex mu;        // serializes `done`, guards `failure`
  absl::Status failure;  // the first trial that failed; the others stop taking more
  auto work = [&] {
    for (size_t i = next++; i < requests.size(); i = next++) {
      {
        absl::MutexLock lock(&mu);
        if (!failure.ok()) return;
      }
      {
        absl::MutexLock lock(&mu_);
        mu_.Await(absl::Condition(
            +[](int* free) { return *free > 0; }, &free_));
        --free_;
      }
      absl::StatusOr<experiment::TrialResult> r = RunRequest(e_.spec, requests[i], soccer_server_);
      {
        absl::MutexLock lock(&mu_);
        ++free_;
      }
      absl::MutexLock lock(&mu);
      if (!r.ok()) {
        if (failure.ok()) failure = r.status();
        return;
      }
      results[i] = *std::move(r);
      if (observer_) observer_(requests[i], results[i]);
      if (done) done(i);
    }
  };
  const int n = std::clamp(threads_, 1, static_cast<int>(std::max<size_t>(1, requests.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (!failure.ok()) return failure;
  return results;
}

}  // namespace mural::worker
