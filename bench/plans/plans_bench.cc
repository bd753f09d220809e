// Throughput of the plan tools on generated plans of 100k cases (shaped like Appendix B's
// trained Givengo): parse, print, and merge of ten such plans.
//
//   build/release/bench/plans/plans_bench
//
// Aims (issue 2): parse >= 500k cases/s; merge of ten 100k-case plans < 1 s on one core.
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "benchmark/benchmark.h"
#include "plans/merge.h"
#include "plans/parser.h"
#include "plans/printer.h"

namespace mural::plans {
namespace {

constexpr int kCases = 100'000;

const char kSkeleton[] = R"((plan Givengo
  (rotation-limit 120 15)
  (step 10
    (precondition (timeout 50)
      (role A -1 (has-ball A) (in-rectangle-rel B 5.96 -2.63 8.74 -6.8 12.9 -4.02 10.12 0.14))
      (role B -1 (not has-ball B) (in-rectangle-rel A 13.44 -1.41 9.9 2.12 6.36 -1.41 9.9 -4.95)))
    (postcondition (timeout 50) (role A -1 (has-ball B)) (role B -1 (ready-to-receive-pass B) (has-ball B)))
    (application-knowledge))
  (step 20
    (precondition (timeout 15) (role A -1 (has-ball B)) (role B -1 (has-ball B)))
    (postcondition (timeout 35)
      (role A -1 (in-rectangle-rel A 3.74 7.9 6.52 3.74 10.68 6.52 7.9 10.68))
      (role B -1 (in-rectangle-rel A 7.78 -9.9 4.24 -6.36 0.71 -9.9 4.24 -13.44)))
    (application-knowledge))))";

// Cases like Appendix B's: a dribble through grid-cell centres then a pass (step 10), or a
// goto-area with a rotated region (step 20), with 0-5 opponents. `seed` picks the cases;
// plans made with nearby seeds share some, so merge has duplicates to remove.
Plan Generate(int cases, uint64_t seed) {
  absl::StatusOr<Plan> plan = ParsePlan(kSkeleton, "skeleton");
  if (!plan.ok()) std::abort();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> cell(-8, 8), count(0, 5), waypoints(1, 4), counts(0, 50);
  std::uniform_int_distribution<int> rotation_step(-4, 4);
  for (int i = 0; i < cases; ++i) {
    const bool pass_step = i % 3 != 0;
    Step& step = plan->steps[pass_step ? 0 : 1];
    Case c;
    c.plan = "Givengo";
    c.role = "A";
    c.step = step.number;
    c.success = counts(rng);
    c.failure = counts(rng);
    c.rotation = 15.0 * rotation_step(rng);
    for (int k = count(rng); k > 0; --k) c.opponent_constellation.push_back({cell(rng), cell(rng)});
    if (pass_step) {
      Action dribble{.name = "dribble-ball-rel", .args = {Arg::Symbol("A")}, .loc = {}};
      for (int k = waypoints(rng); k > 0; --k) {
        dribble.args.push_back(Arg::Number((cell(rng) + 0.5) * 1.5));
        dribble.args.push_back(Arg::Number((cell(rng) + 0.5) * 1.5));
      }
      c.action_sequence.push_back(std::move(dribble));
      c.action_sequence.push_back(
          Action{.name = "pass-ball", .args = {Arg::Symbol("A"), Arg::Symbol("B")}, .loc = {}});
    } else {
      Action go{.name = "goto-area-rel", .args = {Arg::Symbol("A")}, .loc = {}};
      for (int k = 0; k < 8; ++k) go.args.push_back(Arg::Number(cell(rng) * 0.731 + 0.0123 * k));
      c.action_sequence.push_back(std::move(go));
    }
    step.cases.push_back(std::move(c));
  }
  return *std::move(plan);
}

const std::string& GeneratedText() {
  static const std::string* text = new std::string(PrintPlan(Generate(kCases, 1)));
  return *text;
}

void BM_Parse(benchmark::State& state) {
  const std::string& text = GeneratedText();
  for (auto _ : state) {
    absl::StatusOr<Plan> plan = ParsePlan(text, "bench.mpl");
    if (!plan.ok() || plan->CaseCount() != kCases) state.SkipWithError("parse failed");
    benchmark::DoNotOptimize(plan);
  }
  state.counters["cases/s"] = benchmark::Counter(static_cast<double>(kCases),
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_Parse)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Print(benchmark::State& state) {
  const Plan plan = Generate(kCases, 1);
  for (auto _ : state) benchmark::DoNotOptimize(PrintPlan(plan));
  state.counters["cases/s"] = benchmark::Counter(static_cast<double>(kCases),
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Print)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg: the generalization grid in metres (0: the plain merge; §6.1 item 3 identifies cases
// by their points' cells, a copy of each case's actions).
void BM_MergeTenPlans(benchmark::State& state) {
  std::vector<Plan> plans;
  // Seeds 1..10 overlap only by chance; every other plan repeats the previous one, so half
  // of the input cases are duplicates.
  for (int i = 0; i < 10; ++i) plans.push_back(Generate(kCases, 1 + i / 2));
  std::vector<const Plan*> inputs;
  for (const Plan& p : plans) inputs.push_back(&p);
  const MergeOptions options{.generalize_grid = static_cast<double>(state.range(0))};
  size_t unique = 0;
  for (auto _ : state) {
    absl::StatusOr<Plan> merged = MergePlans(inputs, {}, options);
    if (!merged.ok()) state.SkipWithError("merge failed");
    unique = merged->CaseCount();
    benchmark::DoNotOptimize(merged);
  }
  state.counters["input_cases/s"] =
      benchmark::Counter(10.0 * kCases, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["unique_cases"] = static_cast<double>(unique);
}
BENCHMARK(BM_MergeTenPlans)->Arg(0)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime();

// The owning overload, as the coordinator uses it: inputs are consumed, cases move.
void BM_MergeTenOwnedPlans(benchmark::State& state) {
  std::vector<Plan> plans;
  for (int i = 0; i < 10; ++i) plans.push_back(Generate(kCases, 1 + i / 2));
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<Plan> inputs = plans;
    state.ResumeTiming();
    absl::StatusOr<Plan> merged = MergeOwnedPlans(std::move(inputs));
    if (!merged.ok()) state.SkipWithError("merge failed");
    benchmark::DoNotOptimize(merged);
    state.PauseTiming();
    merged = Plan{};  // freeing the result is not part of the merge
    state.ResumeTiming();
  }
  state.counters["input_cases/s"] =
      benchmark::Counter(10.0 * kCases, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MergeTenOwnedPlans)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace mural::plans

BENCHMARK_MAIN();
