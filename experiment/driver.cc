#include "experiment/driver.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "plans/merge.h"

namespace mural::experiment {

const char* PhaseName(Phase p) {
  switch (p) {
    case Phase::kTraining:
      return "train";
    case Phase::kRetrieval:
      return "retrieval";
    case Phase::kSearch:
      return "search";
    case Phase::kRL:
      return "rl";
  }
  return "?";
}

TrialCounts ScaledCounts(const mural::v1::ExperimentSpec& spec, double scale) {
  auto scaled = [&](int n) { return std::max(1, static_cast<int>(std::lround(n * scale))); };
  return {scaled(spec.training_trials()), scaled(spec.test_trials()), scaled(spec.rl_trials())};
}

namespace {

// Runs a batch, reporting each finished trial to the phase it belongs to.
class Batch {
 public:
  Batch(Executor& executor, const ProgressFn& progress, std::map<Phase, int>& done,
        const std::map<Phase, int>& total)
      : executor_(executor), progress_(progress), done_(done), total_(total) {}

  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests) {
    return executor_.Run(requests, [&](size_t i) {
      const Phase p = requests[i].phase;
      ++done_[p];
      if (progress_) progress_(p, done_[p], total_.at(p));
    });
  }

 private:
  Executor& executor_;
  const ProgressFn& progress_;
  std::map<Phase, int>& done_;
  const std::map<Phase, int>& total_;
};

}  // namespace

absl::StatusOr<ExperimentRun> RunExperiment(const Experiment& e, double scale, Executor& executor,
                                            const ProgressFn& progress) {
  if (!(scale > 0) || !std::isfinite(scale)) {
    return absl::InvalidArgumentError(absl::StrCat("scale must be positive, not ", scale));
  }
  ExperimentRun run;
  run.counts = ScaledCounts(e.spec, scale);
  const std::vector<int> ks(e.spec.opponent_counts().begin(), e.spec.opponent_counts().end());
  const size_t members = e.spec.team_size();
  const int nk = static_cast<int>(ks.size());
  std::map<Phase, int> done, total = {{Phase::kTraining, run.counts.training * nk},
                                      {Phase::kRetrieval, run.counts.test * nk},
                                      {Phase::kSearch, run.counts.test * nk},
                                      {Phase::kRL, run.counts.rl * nk}};
  Batch batch(executor, progress, done, total);
  const std::vector<const plans::Plan*> skeletal(members, &e.plan);

  // Training, then the merge of every fully successful trial in (count, index) order.
  std::vector<TrialRequest> requests;
  for (int k : ks) {
    for (int i = 0; i < run.counts.training; ++i) {
      requests.push_back({Phase::kTraining, k, i, skeletal});
    }
  }
  absl::StatusOr<std::vector<TrialResult>> trained = batch.Run(requests);
  if (!trained.ok()) return trained.status();
  std::vector<plans::Plan> contributions = {e.plan};
  for (size_t r = 0; r < requests.size(); ++r) {
    TrialResult& result = (*trained)[r];
    if (result.success) contributions.push_back(PlanWithCases(e.plan, RetainedCases(result)));
    run.results[Phase::kTraining][requests[r].opponents].push_back(std::move(result));
  }
  absl::StatusOr<plans::Plan> merged = plans::MergeOwnedPlans(std::move(contributions));
  if (!merged.ok()) return merged.status();
  run.merged = *std::move(merged);

  // Application: retrieval and search ride along with the first RL round, then the rounds.
  for (int k : ks) run.rl_plans[k] = std::vector<plans::Plan>(members, run.merged);
  const std::vector<const plans::Plan*> merged_plan(members, &run.merged);
  requests.clear();
  for (int k : ks) {
    for (int i = 0; i < run.counts.test; ++i) {
      requests.push_back({Phase::kRetrieval, k, i, merged_plan});
      requests.push_back({Phase::kSearch, k, i, skeletal});
    }
  }
  const int round = std::max(1, e.spec.rl_round_size());
  for (int start = 0; start < run.counts.rl; start += round) {
    const int end = std::min(run.counts.rl, start + round);
    for (int k : ks) {
      std::vector<const plans::Plan*> state;
      for (const plans::Plan& p : run.rl_plans[k]) state.push_back(&p);
      for (int i = start; i < end; ++i) requests.push_back({Phase::kRL, k, i, state});
    }
    absl::StatusOr<std::vector<TrialResult>> results = batch.Run(requests);
    if (!results.ok()) return results.status();
    // In request order, which is trial order within each chain.
    for (size_t r = 0; r < requests.size(); ++r) {
      TrialResult& result = (*results)[r];
      const TrialRequest& q = requests[r];
      if (q.phase == Phase::kRL) {
        std::vector<plans::Plan>& plans = run.rl_plans[q.opponents];
        for (size_t m = 0; m < result.agents.size() && m < plans.size(); ++m) {
          ApplyReinforcement(result.agents[m], &plans[m]);
        }
      }
      run.results[q.phase][q.opponents].push_back(std::move(result));
    }
    requests.clear();
  }
  return run;
}

}  // namespace mural::experiment
