// Plan trials in the simulator with fixed seeds (§3.6): what the cases of Singlepass and
// Givengo hold. plan_trials_test covers every plan's modes.
#include "worker/trial.h"

#include <algorithm>

#include "gtest/gtest.h"
#include "plans/parser.h"
#include "plans/printer.h"

namespace mural::worker {
namespace {

experiment::Experiment Load(const std::string& path) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(path);
  EXPECT_TRUE(e.ok()) << e.status();
  return e.ok() ? *e : experiment::Experiment{};
}

TEST(TrialTest, SinglepassTrainingSucceedsAndRetainsCasesForBothRoles) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  int successes = 0;
  for (int i = 0; i < 10; ++i) {
    const experiment::Scenario s = MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 1, i);
    const TrialResult r = RunTrial(e, e.plan, agent::Mode::kTraining, s);
    if (!r.success) continue;
    ++successes;
    ASSERT_EQ(r.agents.size(), 2u);
    for (const AgentResult& a : r.agents) {
      // Table 5.4: A learns passes, B the interception.
      if (a.role == "B") {
        ASSERT_EQ(a.cases.size(), 1u);
        EXPECT_EQ(a.cases[0].action_sequence.back().name, "intercept-ball");
      } else {
        EXPECT_EQ(a.role, "A");
        for (const plans::Case& c : a.cases) {
          EXPECT_EQ(c.action_sequence.back().name, "pass-ball");
          EXPECT_EQ(c.plan, "Singlepass");
          EXPECT_EQ(c.step, 10);
        }
      }
    }
  }
  EXPECT_GE(successes, 7);
}

TEST(TrialTest, RetainedCasesMakeAValidPlan) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  plans::Plan trained = e.plan;
  for (int i = 0; i < 5; ++i) {
    const TrialResult r = RunTrial(e, e.plan, agent::Mode::kTraining,
                                   MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 2, i));
    if (!r.success) continue;
    for (const AgentResult& a : r.agents) {
      for (const plans::Case& c : a.cases) trained.steps[0].cases.push_back(c);
    }
  }
  EXPECT_FALSE(trained.steps[0].cases.empty());
  // The printed plan parses and validates: cases are well-formed MuRAL-PL.
  EXPECT_TRUE(plans::ParsePlan(plans::PrintPlan(trained), "trained.mpl").ok());
}

}  // namespace
}  // namespace mural::worker

namespace mural::worker {
namespace {

TEST(TrialTest, GivengoTrainingCompletesItsThreeSteps) {
  absl::StatusOr<experiment::Experiment> e =
      experiment::LoadExperiment("plans/experiments/givengo.textpb");
  ASSERT_TRUE(e.ok());
  int successes = 0;
  for (int i = 0; i < 10; ++i) {
    const TrialResult r = RunTrial(*e, e->plan, agent::Mode::kTraining,
                                   MakeScenario(e->spec, experiment::ScenarioSet::kTraining, 1, i));
    if (!r.success) continue;
    ++successes;
    for (const AgentResult& a : r.agents) {
      ASSERT_EQ(a.steps.size(), 3u);
      // Table 5.3: A keeps cases for steps 10 (pass) and 20 (run); B for 10 and 30.
      for (const plans::Case& c : a.cases) {
        if (a.role == "A" && c.step == 20) {
          EXPECT_EQ(c.action_sequence[0].name, "goto-area-rel");
        }
        if (a.role == "B" && c.step == 30) {
          EXPECT_EQ(c.action_sequence.back().name, "pass-ball");
        }
      }
    }
  }
  // With this seed set 3 of the 10 trials complete; the rest fail in steps 20 and 30.
  EXPECT_GE(successes, 3);
}

}  // namespace
}  // namespace mural::worker
