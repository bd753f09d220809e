// One trial of a plan (§3.6): a fresh in-process world from the scenario's seed, the team
// agents carrying out the plan in the given mode, the opponents of §3.6 (still in training,
// intercepting in application) and the trainer's placement. It ends when every team agent
// has finished its plan or the cycle limit passes. Same inputs, identical result.
//
//   TrialResult r = RunTrial(experiment, experiment.plan, agent::Mode::kTraining, scenario);
#ifndef MURAL_WORKER_TRIAL_H_
#define MURAL_WORKER_TRIAL_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agent/learning/plan_agent.h"
#include "experiment/spec.h"
#include "plans/model.h"
#include "worker/field.h"

namespace mural::worker {

struct AgentResult {
  std::string role;  // empty when the agent never matched the plan
  bool success = false;
  std::vector<agent::StepOutcome> steps;
  std::vector<plans::Case> cases;  // training: retained
};

struct TrialResult {
  bool success = false;  // every team agent succeeded
  std::vector<AgentResult> agents;
  int cycles = 0;
};

// `plan` carries the casebase for retrieval and RL (the experiment's skeletal plan for
// training and search).
TrialResult RunTrial(const experiment::Experiment& e, const plans::Plan& plan, agent::Mode mode,
                     const experiment::Scenario& scenario, const std::string& log_path = "");

// The same trial on a field: a fresh in-process world (what RunTrial uses) or a remote
// Soccer Server over UDP in synch mode. The field's pooled players are parked, the team
// ("MuRAL") and opponents ("Opp") taken from the pools and placed. A game log needs the
// in-process world. Errors: a player that cannot connect.
absl::StatusOr<TrialResult> RunTrialOn(Field& field, const experiment::Experiment& e,
                                       const plans::Plan& plan, agent::Mode mode,
                                       const experiment::Scenario& scenario,
                                       const std::string& log_path = "");

const char* ModeName(agent::Mode m);
// The inverse of ModeName ("train", "retrieval", "rl", "search"); nullopt otherwise.
std::optional<agent::Mode> ParseModeName(std::string_view name);

// The plan with `cases` added to the steps they belong to: what a fully successful training
// trial contributes (§3.4.2), ready for plans::MergePlans with other trials' plans.
plans::Plan PlanWithCases(const plans::Plan& plan, const std::vector<plans::Case>& cases);
// Every agent's retained cases, in agent order.
std::vector<plans::Case> RetainedCases(const TrialResult& r);

// Naive RL (§3.6.3): this agent's reinforcement of its copy of the plan. Each case it used
// gets a success or a failure by the step's outcome; the plan's own counts get the trial's
// outcome for this agent. Cases it did not use keep their counts.
void ApplyReinforcement(const AgentResult& agent, plans::Plan* plan);

}  // namespace mural::worker

#endif  // MURAL_WORKER_TRIAL_H_
