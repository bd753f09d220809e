// Experiment specs (proto/mural/v1/experiment.proto, text format) and the scenarios they
// define (§3.6).
//
//   absl::StatusOr<Experiment> e = LoadExperiment("plans/experiments/givengo.textpb");
//   Scenario s = MakeScenario(e->spec, ScenarioSet::kTraining, /*opponents=*/3, /*index=*/17);
//
// A spec with a syntax error is reported as FILE:LINE:COL; a spec that parses but does not
// make sense (roles the plan lacks, counts out of range, positions off the pitch, ...) gets
// every problem listed. A scenario is a pure function of (seed, set, opponent count, index).
#ifndef MURAL_EXPERIMENT_SPEC_H_
#define MURAL_EXPERIMENT_SPEC_H_

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "mural/v1/experiment.pb.h"
#include "plans/model.h"

namespace mural::experiment {

struct Experiment {
  mural::v1::ExperimentSpec spec;
  plans::Plan plan;
  // The texts `spec` and `plan` were made from, byte for byte: what `mural job submit` sends,
  // so the coordinator gets the checked bytes and never opens a path a user named.
  std::string spec_text;
  std::string plan_text;
  // The --scale that Scaled applied to spec's trial counts; 0 until then (RunExperiment
  // wants it applied). spec_text is the text before it: a job stores it with the scale.
  double scale = 0;
};

// Reads (base/read_file.h), parses and validates the spec file at `path` and the plan its
// plan_file names (see ResolvePlanFile), so a spec works from any working directory.
// Errors: a spec file that cannot be read has ReadSmallFile's code and message ("PATH: is a
// directory", kNotFound, ...); a plan file that cannot be read or parsed keeps its code,
// with "PATH: plan_file: " before its message; a spec that does not parse or validate is
// kInvalidArgument.
absl::StatusOr<Experiment> LoadExperiment(const std::string& path);
// Where a spec file at `spec_path` finds its plan_file: relative to the spec file's own
// directory, or as it is when absolute. "plans/experiments/x.textpb" with "../library/x.mpl"
// -> "plans/experiments/../library/x.mpl".
std::string ResolvePlanFile(const std::string& spec_path, const std::string& plan_file);
// The same from texts (a job submitted over the wire): the spec's plan_file is ignored, the
// plan is `plan_text`. Errors name `source`.
absl::StatusOr<Experiment> ExperimentFromText(const std::string& spec_text,
                                              const std::string& plan_text,
                                              const std::string& source);
absl::StatusOr<mural::v1::ExperimentSpec> ParseSpec(const std::string& text,
                                                    const std::string& filename);
// Every problem of a parsed spec against its plan, one line each: roles the plan lacks,
// counts out of range, positions off the pitch, any number (double) that is NaN or infinite.
absl::Status ValidateSpec(const mural::v1::ExperimentSpec& spec, const plans::Plan& plan,
                          const std::string& filename);

// The one rule for a scale, whether it came as a flag or over the wire: a finite number in
// (0, 100]. Anything else is kInvalidArgument "scale must be in (0, 100], not X".
absl::Status CheckScale(double scale);
// The --scale of `mural run` and `mural job submit` (trial counts are multiplied by it): a
// decimal number CheckScale takes, nothing before or after it. Anything else (0, negative,
// nan, inf, "1x", " 1", "") is kInvalidArgument "--scale is a number in (0, 100]".
absl::StatusOr<double> ParseScale(std::string_view text);
// `e` with the scale applied, once, where the experiment enters (`mural run`, the
// coordinator's submit and resume): training_trials, test_trials and rl_trials multiplied
// by `scale` and rounded, each at least 1 (and at most INT32_MAX, which CheckLimits
// refuses). 2500 x 0.1 -> 250; 25 x 0.1 -> 3 (2.5 rounds away from zero); 3 x 0.1 -> 1.
// Errors: a scale CheckScale refuses; an experiment already scaled (kFailedPrecondition).
absl::StatusOr<Experiment> Scaled(Experiment e, double scale);

enum class ScenarioSet { kTraining, kTest };

struct Scenario {
  struct Placed {
    std::string role;  // team roles; "" for opponents
    double x = 0, y = 0, body = 0;
  };
  std::vector<Placed> team;
  std::vector<Placed> opponents;
  double ball_x = 0, ball_y = 0;
  uint64_t seed = 0;  // for the trial's own noise
};

// `round` > 0 names the fresh test set of refinement round `round` (§6.1 item 2, the spec's
// refine_rounds); 0 is the training set or the dissertation's test set.
Scenario MakeScenario(const mural::v1::ExperimentSpec& spec, ScenarioSet set, int opponents,
                      int index, int round = 0);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_SPEC_H_
