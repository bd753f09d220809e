// What one trial reports (§3.6), as plain data the experiment driver can keep, merge and
// reinforce without linking the simulator or the agents, and the plan operations on it:
// the cases of a fully successful training trial, and naive RL's count updates (§3.6.3).
//
//   plans::Plan contribution = PlanWithCases(skeletal, RetainedCases(result));
//   ApplyReinforcement(result.agents[0], &rl_plan_of_that_role);
#ifndef MURAL_EXPERIMENT_TRIAL_RESULT_H_
#define MURAL_EXPERIMENT_TRIAL_RESULT_H_

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "mural/v1/experiment.pb.h"
#include "plans/model.h"

namespace mural::experiment {

struct StepOutcome {
  int step = 0;
  bool success = false;
  // Retrieval and RL: the case used (index in the step's casebase), if any.
  std::optional<size_t> used_case;
  friend bool operator==(const StepOutcome&, const StepOutcome&) = default;
};

using FailureReason = mural::v1::FailureReason;

struct AgentResult {
  std::string role;  // empty when the agent never matched the plan
  bool success = false;
  std::vector<StepOutcome> steps;
  std::vector<plans::Case> cases;  // training: retained
  FailureReason failure = mural::v1::FAILURE_REASON_UNSPECIFIED;
  int failed_step = 0;  // the plan's number of the step that failed
  friend bool operator==(const AgentResult&, const AgentResult&) = default;
};

// "postcondition timeout", "ball lost to an opponent", ...: the reason as people read it
// (empty for FAILURE_REASON_UNSPECIFIED); ReasonKey is the short form JSON and tables use.
std::string ReasonText(FailureReason reason);
std::string ReasonKey(FailureReason reason);

struct TrialResult {
  bool success = false;             // every team agent succeeded
  std::vector<AgentResult> agents;  // in the spec's team order
  int cycles = 0;
  int missed_cycles = 0;  // over UDP: cycles stepped without a player's commands, summed
  friend bool operator==(const TrialResult&, const TrialResult&) = default;
};

// The plan with `cases` added to the steps they belong to: what a fully successful training
// trial contributes (§3.4.2), ready for plans::MergePlans with other trials' plans.
plans::Plan PlanWithCases(const plans::Plan& plan, const std::vector<plans::Case>& cases);
// Every agent's retained cases, in agent order.
std::vector<plans::Case> RetainedCases(const TrialResult& r);

// Naive RL (§3.6.3): this agent's reinforcement of its copy of the plan. Each case it used
// gets a success or a failure by the step's outcome; the plan's own counts get the trial's
// outcome for this agent. Cases it did not use keep their counts.
void ApplyReinforcement(const AgentResult& agent, plans::Plan* plan);

// The wire form (proto/mural/v1/experiment.proto), lossless. FromProto checks what a
// remote worker could get wrong: cases (as plans::FromProto does) and negative indices.
mural::v1::TrialResult ToProto(const TrialResult& r);
absl::StatusOr<TrialResult> FromProto(const mural::v1::TrialResult& proto);
mural::v1::AgentResult ToProto(const AgentResult& a);
absl::StatusOr<AgentResult> FromProto(const mural::v1::AgentResult& proto);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_TRIAL_RESULT_H_
