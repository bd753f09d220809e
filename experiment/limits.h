// What one experiment may ask for (issue: a spec with training_trials 2147483647 once grew
// the coordinator to 3 GB). `mural run` keeps to the defaults; `mural-coordinator` takes
// them as flags. Checked where a spec enters: at submit, at resume, before `mural run`.
//
//   absl::Status s = CheckLimits(scaled->spec, Limits{});   // after experiment::Scaled
//   // INVALID_ARGUMENT: "training_trials 1073741824 (after --scale) x 5 opponent counts =
//   //   5368709120 training trials, over the limit of 10000000 per phase"
#ifndef MURAL_EXPERIMENT_LIMITS_H_
#define MURAL_EXPERIMENT_LIMITS_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "mural/v1/experiment.pb.h"

namespace mural::experiment {

struct Limits {
  // Trials of one phase over all opponent counts, after the scale (the dissertation's
  // experiments: 5,000 per phase).
  int64_t max_trials_per_phase = 10'000'000;
  // Trials of all four phases together.
  int64_t max_trials = 40'000'000;
  // A trial's cycle_limit (6,000 cycles: ten simulated minutes).
  int max_cycle_limit = 6000;
  // The texts a job is made of.
  size_t max_spec_bytes = 1 << 20;
  size_t max_plan_bytes = 64 << 20;
};

// OK, or INVALID_ARGUMENT when the spec or plan text is over its byte limit (checked before
// either is parsed).
absl::Status CheckTextLimits(const std::string& spec, const std::string& plan,
                             const Limits& limits);

// OK, or INVALID_ARGUMENT naming the field, what it comes to, and the limit. `spec` has its
// trial counts as they will run: scaled (experiment::Scaled).
absl::Status CheckLimits(const mural::v1::ExperimentSpec& spec, const Limits& limits);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_LIMITS_H_
