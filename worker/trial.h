// One trial of a plan (§3.6): a fresh in-process world from the scenario's seed, the team
// agents carrying out the plan in the given mode, the opponents of §3.6 (still in training,
// intercepting in application) and the trainer's placement. It ends when every team agent
// has finished its plan or the cycle limit passes. Same inputs, identical result.
//
//   TrialResult r = RunTrial(experiment.spec, experiment.plan, agent::Mode::kTraining, scenario);
#ifndef MURAL_WORKER_TRIAL_H_
#define MURAL_WORKER_TRIAL_H_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agent/learning/matching.h"
#include "agent/learning/plan_agent.h"
#include "arena/field.h"
#include "experiment/spec.h"
#include "experiment/states.h"
#include "experiment/trial_result.h"
#include "plans/model.h"

namespace mural::worker {

// The result types and their plan operations live in experiment/, which the driver (and
// the coordinator) use without linking the simulator.
using experiment::AgentResult;
using experiment::ApplyReinforcement;
using experiment::PlanWithCases;
using experiment::RetainedCases;
using experiment::TrialResult;

// `plan` carries the casebase for retrieval and RL (the experiment's skeletal plan for
// training and search).
// Errors: a game log that cannot be written; nothing else fails in-process.
absl::StatusOr<TrialResult> RunTrial(const mural::v1::ExperimentSpec& spec, const plans::Plan& plan,
                                     agent::Mode mode, const experiment::Scenario& scenario,
                                     const std::string& log_path = "");
// Each team member (in the spec's team order) with its own plan: RL's per-role copies.
absl::StatusOr<TrialResult> RunTrial(const mural::v1::ExperimentSpec& spec,
                                     const std::vector<const plans::Plan*>& plans, agent::Mode mode,
                                     const experiment::Scenario& scenario);

// The same trial on an arena field: a fresh in-process world (what RunTrial uses) or a remote
// Soccer Server over UDP in synch mode. The field's pooled players are parked, the team
// ("MuRAL") and opponents ("Opp") taken from the pools and placed. A game log needs the
// in-process world. Errors: a player that cannot connect, a trainer command the server
// refuses, a lost server (a player's receive timed out), a game log that cannot be written.
absl::StatusOr<TrialResult> RunTrialOn(arena::Field& field, const mural::v1::ExperimentSpec& spec,
                                       const plans::Plan& plan, agent::Mode mode,
                                       const experiment::Scenario& scenario,
                                       const std::string& log_path = "");
absl::StatusOr<TrialResult> RunTrialOn(arena::Field& field, const mural::v1::ExperimentSpec& spec,
                                       const std::vector<const plans::Plan*>& plans,
                                       agent::Mode mode, const experiment::Scenario& scenario,
                                       const std::string& log_path = "");

// The same trial over UDP on a Soccer Server started for it from `command`
// (arena::SoccerServerProcess: `{port}` required, `{seed}` the scenario's seed), stopped when
// it ends. A server that exits at once or never answers is started again, up to three times:
// the free ports it was given may have been taken in the moment between.
absl::StatusOr<TrialResult> RunTrialOnSoccerServer(const std::string& command,
                                                   const mural::v1::ExperimentSpec& spec,
                                                   const std::vector<const plans::Plan*>& plans,
                                                   agent::Mode mode,
                                                   const experiment::Scenario& scenario);

// The agents' mode in a phase of an experiment; nullopt for PHASE_UNSPECIFIED and for
// numbers no phase has (a task from another version). Names: experiment::PhaseName.
std::optional<agent::Mode> ModeFor(experiment::Phase phase);

// Whether a spec's start can satisfy its plan's first step (`mural spec check`): for each
// team role, in the spec's team order, its first-step perspective on the ground truth at
// kick-off (the spec's poses, the ball at its holder's feet, the roles assigned as the spec
// places them), and what its player perceived after the spec's look_cycles of looking
// around in the simulator (no opponents): the roles it saw, and the role it binds.
struct StartCheck {
  struct Role {
    std::string role;
    agent::PerspectiveCheck truth;    // the first step's perspective of this role
    std::vector<std::string> sees;    // the other roles its world model holds
    std::vector<std::string> unseen;  // the other roles it never saw
    std::string binds;                // MatchStep on what it perceived; empty: no role
    double binds_rotation = 0;
  };
  std::vector<Role> roles;
  // Every role's perspective holds on the ground truth and every player binds its role.
  bool can_start() const;
};
absl::StatusOr<StartCheck> CheckStart(const mural::v1::ExperimentSpec& spec,
                                      const plans::Plan& plan);

}  // namespace mural::worker

#endif  // MURAL_WORKER_TRIAL_H_
