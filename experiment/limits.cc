#include "experiment/limits.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace mural::experiment {

absl::Status CheckTextLimits(const std::string& spec, const std::string& plan,
                             const Limits& limits) {
  if (spec.size() > limits.max_spec_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("the spec is over the limit of ", limits.max_spec_bytes, " bytes"));
  }
  if (plan.size() > limits.max_plan_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("the plan is over the limit of ", limits.max_plan_bytes, " bytes"));
  }
  return absl::OkStatus();
}

absl::Status CheckLimits(const mural::v1::ExperimentSpec& spec, const Limits& limits) {
  const double counts = spec.opponent_counts_size();
  // In doubles: n * counts overflows no int here, whatever the spec says (the driver runs
  // at least one trial of each phase).
  auto trials = [&](int n) { return std::max(1, n) * counts; };
  struct Phase {
    const char* field;
    const char* name;
    int n;
  };
  double total = 0;
  for (const Phase& p : {Phase{"training_trials", "training", spec.training_trials()},
                         Phase{"test_trials", "retrieval", spec.test_trials()},
                         Phase{"test_trials", "search", spec.test_trials()},
                         Phase{"rl_trials", "rl", spec.rl_trials()}}) {
    const double t = trials(p.n);
    total += t;
    if (t > static_cast<double>(limits.max_trials_per_phase)) {
      return absl::InvalidArgumentError(
          absl::StrCat(p.field, " ", p.n, " (after --scale) x ", counts,
                       " opponent counts = ", static_cast<int64_t>(std::min(t, 9e18)), " ", p.name,
                       " trials, over the limit of ", limits.max_trials_per_phase, " per phase"));
    }
  }
  if (total > static_cast<double>(limits.max_trials)) {
    return absl::InvalidArgumentError(absl::StrCat("the job has ", static_cast<int64_t>(total),
                                                   " trials in all, over the limit of ",
                                                   limits.max_trials));
  }
  if (spec.cycle_limit() > limits.max_cycle_limit) {
    return absl::InvalidArgumentError(absl::StrCat("cycle_limit ", spec.cycle_limit(),
                                                   " is over the limit of ", limits.max_cycle_limit,
                                                   " cycles"));
  }
  return absl::OkStatus();
}

}  // namespace mural::experiment
