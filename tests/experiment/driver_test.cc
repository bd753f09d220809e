// The driver's windows (experiment/driver.cc): however many trials a phase has, it asks the
// executor for at most 4 chunks of 4,096 at once, and the results still come back in request
// order, so a 10-million-trial job costs the coordinator no more tasks at a time than a small
// one (issue 13: it once made them all up front and grew to 3 GB). The executor here answers
// at once, without a simulator: each result carries its request's index in `cycles`.
#include "experiment/driver.h"

#include <algorithm>
#include <atomic>

#include "absl/synchronization/mutex.h"
#include "experiment/spec.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"

namespace mural::experiment {
namespace {

class CountingExecutor : public Executor {
 public:
  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    {
      absl::MutexLock lock(&mu_);
      outstanding_ += requests.size();
      peak_ = std::max(peak_, outstanding_);
      largest_call_ = std::max(largest_call_, requests.size());
    }
    std::vector<TrialResult> out(requests.size());
    for (size_t i = 0; i < requests.size(); ++i) {
      out[i].cycles = requests[i].index;  // where it came from
      out[i].agents.resize(1);
      if (done) done(i);
    }
    absl::MutexLock lock(&mu_);
    outstanding_ -= requests.size();
    return out;
  }
  size_t peak() {
    absl::MutexLock lock(&mu_);
    return peak_;
  }
  size_t largest_call() {
    absl::MutexLock lock(&mu_);
    return largest_call_;
  }

 private:
  absl::Mutex mu_;
  size_t outstanding_ ABSL_GUARDED_BY(mu_) = 0;
  size_t peak_ ABSL_GUARDED_BY(mu_) = 0;
  size_t largest_call_ ABSL_GUARDED_BY(mu_) = 0;
};

TEST(DriverWindowTest, ManyTrialsAreAskedForInBoundedWindowsAndComeBackInOrder) {
  absl::StatusOr<Experiment> e =
      ExperimentFromText(testing::ReadFile("plans/experiments/singlepass.textpb"),
                         testing::ReadFile("plans/library/singlepass.mpl"), "singlepass");
  ASSERT_TRUE(e.ok()) << e.status();
  e->spec.set_training_trials(30000);  // x 5 opponent counts: 150,000 training trials
  e->spec.set_test_trials(9000);       // 90,000 retrieval and search trials
  e->spec.set_rl_trials(10);
  CountingExecutor executor;
  absl::StatusOr<ExperimentRun> run = RunExperiment(*e, 1, executor);
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_LE(executor.largest_call(), 4096u);
  // Training alone, or retrieval and search beside the RL chains (rounds of 1: 5 at a time).
  EXPECT_LE(executor.peak(), 4u * 4096u + 5u);
  EXPECT_GT(executor.peak(), 4096u);  // the windows overlap
  for (int k = 1; k <= 5; ++k) {
    for (const Phase p : {Phase::PHASE_TRAIN, Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH}) {
      const std::vector<TrialResult>& got = run->results.at(p).at(k);
      ASSERT_EQ(got.size(), p == Phase::PHASE_TRAIN ? 30000u : 9000u) << PhaseName(p) << " " << k;
      for (size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].cycles, static_cast<int>(i)) << PhaseName(p) << " " << k;
      }
    }
  }
}

}  // namespace
}  // namespace mural::experiment
