// The experiment pipeline of §3.6 (DESIGN §4.5): training on the training set of every
// opponent count, merge of the fully successful trials' cases into one operationalized plan,
// then retrieval (merged plan), search (skeletal plan) and naive RL on the test set. The
// driver never runs a trial itself: an Executor does (a local thread pool for `mural run`,
// remote workers for the coordinator), so both give the same bytes.
//
//   PoolExecutor pool(experiment, /*threads=*/2);        // worker/pool_executor.h
//   absl::StatusOr<Experiment> scaled = Scaled(experiment, 0.1);   // experiment/spec.h
//   absl::StatusOr<ExperimentRun> run = RunExperiment(*scaled, pool, on_progress);
//   run->merged ... run->rl_plans[3][0] (role of team member 0, 3 opponents) ...
//
// RL chains (§3.6.3): one per opponent count, each team member with its own copy of the
// merged plan. Trials run in rounds of rl_round_size: every trial of a round sees the same
// plan state, and the round's count updates are applied in trial order before the next
// round. Round size 1 is the dissertation's sequential run. Nothing depends on how many
// threads or workers run the trials, or in which order they finish.
#ifndef MURAL_EXPERIMENT_DRIVER_H_
#define MURAL_EXPERIMENT_DRIVER_H_

#include <functional>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "experiment/spec.h"
#include "experiment/states.h"
#include "experiment/trial_result.h"
#include "plans/model.h"

namespace mural::experiment {

struct TrialRequest {
  Phase phase = Phase::PHASE_TRAIN;
  int opponents = 1;
  int index = 0;  // in the scenario set ScenarioOf names
  // One plan per team member, in the spec's team order (the same plan for all but RL).
  std::vector<const plans::Plan*> plans;
  // 0: the dissertation's pipeline. r > 0: refinement round r (§6.1 item 2), whose training
  // re-runs round r - 1's failed test scenarios and whose application has test set r.
  int round = 0;
};

// The scenario a request plays: training's own set for the pipeline's training; a
// refinement round's training on the test set it learns from (the round before's); every
// application trial on its round's test set.
Scenario ScenarioOf(const mural::v1::ExperimentSpec& spec, const TrialRequest& request);

// A stretch of an RL chain (§3.6.3): trials [first, end) of one opponent count's chain, in
// rounds of round_size from `first`. Every trial of a round sees the same plans; a round's
// results are applied to them in trial order before the next round.
struct ChainSegment {
  int opponents = 1;
  int first = 0, end = 0;
  int round_size = 1;
  std::vector<const plans::Plan*> plans;  // each team member's plan at `first`
  int refine_round = 0;                   // TrialRequest::round of its trials
};

// What a chain segment gives: its trials' results, and the plans the segment ends with
// (each member's plan at `first` with every result's reinforcement applied in trial order,
// §3.6.3), so no caller applies the same results again.
struct ChainRun {
  std::vector<TrialResult> results;  // trial first + i at i
  std::vector<plans::Plan> plans;    // one per team member
};

class Executor {
 public:
  virtual ~Executor() = default;
  // Runs every request; result i belongs to request i. Trials may run at once and finish in
  // any order; `done(i)` is called (never concurrently within one Run) as request i
  // finishes. The driver calls Run from several threads at once: the RL chain of every
  // opponent count and the retrieval/search batch run side by side.
  virtual absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                                       const std::function<void(size_t)>& done) = 0;
  // Runs a chain segment; `done(i)` as for Run. The plans given are not changed. By default
  // each round is a Run on a copy of the plans; an executor may instead hand longer
  // stretches to one place (the coordinator gives a worker a piece of the chain as one
  // task, so the chain does not wait on a round trip per trial).
  virtual absl::StatusOr<ChainRun> RunChain(const ChainSegment& segment,
                                            const std::function<void(size_t)>& done);
  // How many trials it can run at once now (0: unknown). The driver keeps at least twice
  // that many asked for, so a large cluster is not starved by the driver's window; how the
  // requests are grouped into calls never changes a result.
  virtual size_t Parallelism() const { return 0; }
};

// Runs a segment's rounds with `run_round` (a round's requests, and the index of its first
// trial within the segment), applying each round's results to a copy of the plans: the
// round after sees them, and the copy is ChainRun::plans at the end.
using RoundRunner = std::function<absl::StatusOr<std::vector<TrialResult>>(
    const std::vector<TrialRequest>& round, size_t offset)>;
absl::StatusOr<ChainRun> RunChainRounds(const ChainSegment& segment, const RoundRunner& run_round);

// Trials per opponent count: the spec's counts (scaled by experiment::Scaled), each at
// least 1.
struct TrialCounts {
  int training = 0, test = 0, rl = 0;
};
TrialCounts CountsOf(const mural::v1::ExperimentSpec& spec);

struct ExperimentRun {
  TrialCounts counts;
  plans::Plan merged;
  // Opponent count -> one plan per team member (spec order), after the whole chain.
  std::map<int, std::vector<plans::Plan>> rl_plans;
  // Phase -> opponent count -> the trials' results in index order. Training results keep
  // their retained cases; application results drop them (they have none).
  std::map<Phase, std::map<int, std::vector<TrialResult>>> results;
  // §6.1 item 2, one per refinement round (the spec's refine_rounds), in order.
  struct Refinement {
    // Opponent count -> the indices, in the round before's test set, of the scenarios
    // whose retrieval failed and that this round trained on (results[PHASE_TRAIN][k][i] is
    // the training trial of retrained[k][i]).
    std::map<int, std::vector<int>> retrained;
    plans::Plan merged;  // the round before's plan with this round's new cases
    std::map<int, std::vector<plans::Plan>> rl_plans;
    // PHASE_TRAIN, PHASE_RETRIEVAL and PHASE_RL, as above (application on test set r).
    std::map<Phase, std::map<int, std::vector<TrialResult>>> results;
  };
  std::vector<Refinement> refinements;
};

// Called as trials finish: trials done and in all of `phase` (of the pipeline, then of each
// refinement round in turn: a round counts its own trials from 0).
using ProgressFn = std::function<void(Phase phase, int done, int total)>;

// Called once, with the merged plan, before the application phases start.
using MergedFn = std::function<void(const plans::Plan& merged)>;

// Called as refinement round `round` (from 1) starts, before its first trial, with the
// scenarios it retrains per opponent count (the round before's failed retrievals): what a
// progress display needs to show the round's own totals.
using RoundFn = std::function<void(int round, const std::map<int, int>& retrained)>;

// `e` must be scaled (Scaled; kFailedPrecondition otherwise): the scale is applied once,
// where the experiment enters, and never again here.
absl::StatusOr<ExperimentRun> RunExperiment(const Experiment& e, Executor& executor,
                                            const ProgressFn& progress = nullptr,
                                            const MergedFn& merged = nullptr,
                                            const RoundFn& round = nullptr);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_DRIVER_H_
