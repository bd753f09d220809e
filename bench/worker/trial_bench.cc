// Trials per second on one core, per plan and mode, with the cycles a trial simulated.
// Run from the repository root (the specs are named by their paths in it):
//   build/release/bench/worker/trial_bench
// Retrieval and RL use a casebase trained first from the plan's own training scenarios.
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "experiment/spec.h"
#include "plans/merge.h"
#include "worker/trial.h"

namespace mural {
namespace {

constexpr const char* kSpecs[] = {
    "plans/experiments/singlepass.textpb", "plans/experiments/givengo.textpb",
    "plans/experiments/centerpass.textpb", "plans/experiments/uefa_fourwaypass.textpb"};
constexpr experiment::Phase kPhases[] = {
    experiment::Phase::PHASE_TRAIN, experiment::Phase::PHASE_RETRIEVAL, experiment::Phase::PHASE_RL,
    experiment::Phase::PHASE_SEARCH};

// The merged plan of the fully successful trials among the first 50 training scenarios
// with one opponent (the skeleton if none succeeded).
plans::Plan Trained(const experiment::Experiment& e) {
  std::vector<plans::Plan> won;
  for (int i = 0; i < 50; ++i) {
    const worker::TrialResult r =
        worker::RunTrial(e.spec, e.plan, agent::Mode::kTraining,
                         experiment::MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 1, i))
            .value();
    if (r.success) won.push_back(worker::PlanWithCases(e.plan, worker::RetainedCases(r)));
  }
  if (won.empty()) return e.plan;
  absl::StatusOr<plans::Plan> merged = plans::MergeOwnedPlans(std::move(won));
  return merged.ok() ? *std::move(merged) : e.plan;
}

void BM_Trial(benchmark::State& state) {
  const char* spec = kSpecs[state.range(0)];
  const experiment::Phase phase = kPhases[state.range(1)];
  const agent::Mode mode = *worker::ModeFor(phase);
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(spec);
  if (!e.ok()) {
    state.SkipWithError(std::string(e.status().message()).c_str());
    return;
  }
  const bool uses_cases = mode == agent::Mode::kRetrieval || mode == agent::Mode::kRL;
  const plans::Plan plan = uses_cases ? Trained(*e) : e->plan;
  const experiment::ScenarioSet set = mode == agent::Mode::kTraining
                                          ? experiment::ScenarioSet::kTraining
                                          : experiment::ScenarioSet::kTest;
  int index = 0;
  long cycles = 0, successes = 0;
  for (auto _ : state) {
    const worker::TrialResult r =
        worker::RunTrial(e->spec, plan, mode,
                         experiment::MakeScenario(e->spec, set, 1 + index % 5, index))
            .value();
    cycles += r.cycles;
    successes += r.success;
    ++index;
  }
  state.SetLabel(e->spec.name() + " " + experiment::PhaseName(phase));
  state.counters["trials_per_s"] = benchmark::Counter(index, benchmark::Counter::kIsRate);
  state.counters["cycles_per_trial"] = static_cast<double>(cycles) / index;
  state.counters["success_rate"] = static_cast<double>(successes) / index;
}
BENCHMARK(BM_Trial)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mural

BENCHMARK_MAIN();
