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
#include <vector>

#include "absl/status/statusor.h"
#include "mural/v1/experiment.pb.h"
#include "plans/model.h"

namespace mural::experiment {

struct Experiment {
  mural::v1::ExperimentSpec spec;
  plans::Plan plan;
};

// Parses and validates a spec; `root` is where plan_file is relative to.
absl::StatusOr<Experiment> LoadExperiment(const std::string& path, const std::string& root = ".");
// The same from texts (a job submitted over the wire): the spec's plan_file is ignored, the
// plan is `plan_text`. Errors name `source`.
absl::StatusOr<Experiment> ExperimentFromText(const std::string& spec_text,
                                              const std::string& plan_text,
                                              const std::string& source);
absl::StatusOr<mural::v1::ExperimentSpec> ParseSpec(const std::string& text,
                                                    const std::string& filename);
absl::Status ValidateSpec(const mural::v1::ExperimentSpec& spec, const plans::Plan& plan,
                          const std::string& filename);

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

Scenario MakeScenario(const mural::v1::ExperimentSpec& spec, ScenarioSet set, int opponents,
                      int index);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_SPEC_H_
