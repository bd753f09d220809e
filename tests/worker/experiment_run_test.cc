// The experiment driver on the local pool at small scale with fixed seeds (§3.6): the merge
// keeps only fully successful trials, RL in rounds of one is the plain sequential loop, the
// thread count changes nothing, and retrieval on UEFA_Fourwaypass succeeds with its cases.
#include <map>
#include <tuple>

#include "absl/synchronization/mutex.h"
#include "experiment/driver.h"
#include "experiment/report.h"
#include "gtest/gtest.h"
#include "plans/merge.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "worker/pool_executor.h"
#include "worker/trial.h"

namespace mural::worker {
namespace {

experiment::Experiment Load(const std::string& path, int rl_round_size = 1) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(path);
  EXPECT_TRUE(e.ok()) << e.status();
  if (!e.ok()) return {};
  e->spec.set_rl_round_size(rl_round_size);
  e->spec.clear_opponent_counts();
  e->spec.add_opponent_counts(1);
  e->spec.add_opponent_counts(3);
  return *e;
}

experiment::ExperimentRun RunPipeline(const experiment::Experiment& e, double scale, int threads) {
  const experiment::Experiment scaled = experiment::Scaled(e, scale).value();
  PoolExecutor pool(scaled, threads);
  absl::StatusOr<experiment::ExperimentRun> run = experiment::RunExperiment(scaled, pool);
  EXPECT_TRUE(run.ok()) << run.status();
  return run.ok() ? *std::move(run) : experiment::ExperimentRun{};
}

TEST(ExperimentRunTest, MergeKeepsOnlyFullySuccessfulTrials) {
  const experiment::Experiment e = Load("plans/experiments/givengo.textpb");
  const experiment::ExperimentRun run = RunPipeline(e, 0.02, 2);  // 20 training trials per count
  std::vector<plans::Plan> successful = {e.plan}, everything = {e.plan};
  int failed_with_cases = 0;
  for (const auto& [k, results] : run.results.at(experiment::Phase::PHASE_TRAIN)) {
    ASSERT_EQ(results.size(), 20u);
    for (const experiment::TrialResult& r : results) {
      const plans::Plan p = PlanWithCases(e.plan, RetainedCases(r));
      everything.push_back(p);
      if (r.success) {
        successful.push_back(p);
      } else if (!RetainedCases(r).empty()) {
        ++failed_with_cases;
      }
    }
  }
  ASSERT_GT(failed_with_cases, 0) << "the check needs a failed trial that kept cases";
  EXPECT_EQ(plans::PrintPlan(run.merged),
            plans::PrintPlan(*plans::MergeOwnedPlans(std::move(successful))));
  EXPECT_NE(plans::PrintPlan(run.merged),
            plans::PrintPlan(*plans::MergeOwnedPlans(std::move(everything))));
}

// Every plan a run writes reads back as the same plan. Givengo's training trial 556 with one
// opponent met its receiver in the passer's own grid cell, and the case once recorded
// "(pass-ball B B)", which no parser accepts: the merged file could not be loaded again.
TEST(ExperimentRunTest, EveryPlanARunWritesParsesBack) {
  experiment::Experiment e = Load("plans/experiments/givengo.textpb");
  e.spec.clear_opponent_counts();
  e.spec.add_opponent_counts(1);
  e.spec.set_training_trials(600);
  e.spec.set_test_trials(1);
  e.spec.set_rl_trials(1);
  const experiment::ExperimentRun run = RunPipeline(e, 1, 2);
  int plans_checked = 0;
  for (const auto& [name, text] : experiment::RunFiles(e, run)) {
    if (!name.ends_with(".mpl")) continue;
    absl::StatusOr<plans::Plan> back = plans::ParsePlan(text, name);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(plans::PrintPlan(*back), text) << name;
    ++plans_checked;
  }
  EXPECT_EQ(plans_checked, 3);  // merged, rl-A-1opp, rl-B-1opp
}

TEST(ExperimentRunTest, RlInRoundsOfOneIsTheSequentialLoop) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb", 1);
  const experiment::ExperimentRun run = RunPipeline(e, 0.01, 2);  // 20 RL trials per count
  for (int k : {1, 3}) {
    std::vector<plans::Plan> plans(e.spec.team_size(), run.merged);
    for (int i = 0; i < run.counts.rl; ++i) {
      std::vector<const plans::Plan*> state;
      for (const plans::Plan& p : plans) state.push_back(&p);
      const TrialResult r =
          RunTrial(e.spec, state, agent::Mode::kRL,
                   experiment::MakeScenario(e.spec, experiment::ScenarioSet::kTest, k, i))
              .value();
      EXPECT_EQ(r, run.results.at(experiment::Phase::PHASE_RL).at(k)[i]) << k << "/" << i;
      for (size_t m = 0; m < plans.size(); ++m) ApplyReinforcement(r.agents[m], &plans[m]);
    }
    for (size_t m = 0; m < plans.size(); ++m) {
      EXPECT_EQ(plans::PrintPlan(plans[m]), plans::PrintPlan(run.rl_plans.at(k)[m])) << k;
      EXPECT_EQ(plans[m].success + plans[m].failure, run.counts.rl);
    }
  }
}

TEST(ExperimentRunTest, ThreadsAndRoundsChangeNothingButWhatRoundsMean) {
  const experiment::Experiment e = Load("plans/experiments/givengo.textpb", 5);
  const experiment::ExperimentRun one = RunPipeline(e, 0.01, 1), two = RunPipeline(e, 0.01, 2);
  const experiment::Report a = experiment::BuildReport(e, one), b = experiment::BuildReport(e, two);
  EXPECT_EQ(experiment::ReportJson(a), experiment::ReportJson(b));
  EXPECT_EQ(experiment::CurvesSvg(a), experiment::CurvesSvg(b));
  EXPECT_EQ(plans::PrintPlan(one.merged), plans::PrintPlan(two.merged));
  for (int k : {1, 3}) {
    for (int m = 0; m < e.spec.team_size(); ++m) {
      EXPECT_EQ(plans::PrintPlan(one.rl_plans.at(k)[m]), plans::PrintPlan(two.rl_plans.at(k)[m]));
    }
  }
}

// The pool's observer (`mural run`'s live success rates) sees every trial once, with the
// result the driver gets for it, and changes no byte of the run.
TEST(ExperimentRunTest, AnObserverSeesEveryResultAndChangesNothing) {
  const experiment::Experiment e =
      experiment::Scaled(Load("plans/experiments/singlepass.textpb", 2), 0.01).value();
  absl::Mutex mu;
  std::map<std::tuple<experiment::Phase, int, int>, TrialResult> seen;
  int repeats = 0;
  PoolExecutor observed(e, 2, [&](const experiment::TrialRequest& q, const TrialResult& r) {
    absl::MutexLock lock(&mu);
    if (!seen.emplace(std::make_tuple(q.phase, q.opponents, q.index), r).second) ++repeats;
  });
  const experiment::ExperimentRun with = experiment::RunExperiment(e, observed).value();
  EXPECT_EQ(repeats, 0);
  size_t trials = 0;
  for (const auto& [phase, by_count] : with.results) {
    for (const auto& [k, results] : by_count) {
      for (size_t i = 0; i < results.size(); ++i) {
        auto it = seen.find(std::make_tuple(phase, k, static_cast<int>(i)));
        ASSERT_NE(it, seen.end()) << experiment::PhaseName(phase) << " " << k << "/" << i;
        EXPECT_EQ(it->second, results[i]) << experiment::PhaseName(phase) << " " << k << "/" << i;
        ++trials;
      }
    }
  }
  EXPECT_EQ(seen.size(), trials);
  PoolExecutor plain(e, 2);
  const experiment::ExperimentRun without = experiment::RunExperiment(e, plain).value();
  EXPECT_EQ(experiment::RunFiles(e, with), experiment::RunFiles(e, without));
}

// Retrieval beats search on UEFA_Fourwaypass (Tables 5.18 and 5.21: 0.364 against 0.000
// with one opponent, every per-count test significant). Ours holds it with one opponent at
// the dissertation's scale: 1000 training trials, then 1000 test scenarios in each mode,
// paired trial by trial (t = 5.3 on this spec). Not with every count: with three
// opponents search is ahead (docs/RESULTS.md). RL runs a short chain here only to keep the
// test quick, and its fewer trials must not shrink the retrieval-search pairing.
TEST(ExperimentRunTest, RetrievalBeatsSearchOnUefaFourwaypassWithOneOpponent) {
  experiment::Experiment e = Load("plans/experiments/uefa_fourwaypass.textpb");
  e.spec.clear_opponent_counts();
  e.spec.add_opponent_counts(1);
  e.spec.set_rl_trials(100);
  const experiment::ExperimentRun run = RunPipeline(e, 1.0, 2);
  const experiment::Report r = experiment::BuildReport(e, run);
  ASSERT_EQ(r.trials.at("retrieval"), 1000);
  ASSERT_EQ(r.trials.at("search"), 1000);
  EXPECT_GT(r.success_rate.at("retrieval").at(1), r.success_rate.at("search").at(1));
  bool found = false;
  for (const experiment::Report::Test& t : r.t_tests) {
    if (t.comparison != "Retrieval vs Search" || t.opponents != "1") continue;
    found = true;
    EXPECT_EQ(t.test.n, 1000);
    EXPECT_GT(t.test.t, 0);
    EXPECT_LT(t.test.p, 0.05);
  }
  EXPECT_TRUE(found);
}

// What also holds: retrieval succeeds near the dissertation's rate, on the cases it
// retrieved.
TEST(ExperimentRunTest, RetrievalOnUefaFourwaypassSucceedsWithItsCases) {
  const experiment::Experiment e = Load("plans/experiments/uefa_fourwaypass.textpb");
  const experiment::ExperimentRun run = RunPipeline(e, 0.05, 2);
  const experiment::Report r = experiment::BuildReport(e, run);
  EXPECT_GE(r.success_rate.at("retrieval").at(1), 0.2);
  for (const experiment::TrialResult& t :
       run.results.at(experiment::Phase::PHASE_RETRIEVAL).at(1)) {
    if (!t.success) continue;
    int used = 0;
    for (const AgentResult& a : t.agents) {
      for (const experiment::StepOutcome& o : a.steps) used += o.used_case.has_value();
    }
    EXPECT_GT(used, 0);
  }
  EXPECT_EQ(r.trials.at("train"), 100);
  EXPECT_EQ(r.trials.at("rl"), 200);
}

}  // namespace
}  // namespace mural::worker
