// Trials of every Appendix A plan with fixed seeds (§3.6): training with one still opponent
// succeeds and keeps cases for the roles Tables 5.2-5.5 name; retrieval with the merged
// cases succeeds and uses them; RL changes the counts of the cases it used and no others;
// search runs on the skeletal plan. Same inputs, same result.
#include <set>
#include <utility>

#include "gtest/gtest.h"
#include "plans/merge.h"
#include "plans/printer.h"
#include "worker/trial.h"

namespace mural::worker {
namespace {

struct PlanCase {
  const char* spec;
  // (step, role) pairs with a critical task: each fully successful training trial keeps a
  // case for every one of them (Tables 5.2-5.5: the roles with more than the one
  // interception case, and the interceptions, which also are searched solutions).
  std::set<std::pair<int, std::string>> critical;
};

void PrintTo(const PlanCase& p, std::ostream* os) { *os << p.spec; }

const PlanCase kPlans[] = {
    {"plans/experiments/centerpass.textpb", {{1, "A"}, {1, "B"}, {2, "A"}, {2, "B"}}},
    {"plans/experiments/givengo.textpb", {{10, "A"}, {10, "B"}, {20, "A"}, {30, "A"}, {30, "B"}}},
    {"plans/experiments/singlepass.textpb", {{10, "A"}, {10, "B"}}},
    {"plans/experiments/uefa_fourwaypass.textpb",
     {{1, "A"}, {1, "B"}, {2, "A"}, {2, "C"}, {3, "A"}, {4, "A"}, {4, "C"}}},
};

constexpr int kTrials = 12;

class PlanTrialsTest : public testing::TestWithParam<PlanCase> {
 protected:
  void SetUp() override {
    absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(GetParam().spec);
    ASSERT_TRUE(e.ok()) << e.status();
    e_ = *std::move(e);
  }

  // The merged plan of the fully successful training trials with one opponent.
  plans::Plan Trained(int* successes = nullptr) {
    std::vector<plans::Plan> kept;
    for (int i = 0; i < kTrials; ++i) {
      const TrialResult r =
          RunTrial(e_.spec, e_.plan, agent::Mode::kTraining,
                   MakeScenario(e_.spec, experiment::ScenarioSet::kTraining, 1, i))
              .value();
      if (r.success) kept.push_back(PlanWithCases(e_.plan, RetainedCases(r)));
    }
    if (successes) *successes = static_cast<int>(kept.size());
    if (kept.empty()) return e_.plan;
    absl::StatusOr<plans::Plan> merged = plans::MergeOwnedPlans(std::move(kept));
    EXPECT_TRUE(merged.ok()) << merged.status();
    return merged.ok() ? *merged : e_.plan;
  }

  experiment::Experiment e_;
};

TEST_P(PlanTrialsTest, TrainingSucceedsAndKeepsCasesForTheCriticalRoles) {
  int successes = 0;
  std::set<std::pair<int, std::string>> all_kept;
  for (int i = 0; i < kTrials; ++i) {
    const TrialResult r = RunTrial(e_.spec, e_.plan, agent::Mode::kTraining,
                                   MakeScenario(e_.spec, experiment::ScenarioSet::kTraining, 1, i))
                              .value();
    if (!r.success) continue;
    ++successes;
    std::set<std::string> roles;
    std::set<std::pair<int, std::string>> kept;
    for (const AgentResult& a : r.agents) {
      roles.insert(a.role);
      EXPECT_EQ(a.steps.size(), e_.plan.steps.size()) << a.role;
      for (const plans::Case& c : a.cases) {
        EXPECT_EQ(c.plan, e_.plan.name);
        EXPECT_EQ(c.role, a.role);
        EXPECT_FALSE(c.action_sequence.empty());
        kept.insert({c.step, c.role});
      }
    }
    EXPECT_EQ(roles.size(), r.agents.size()) << "every agent took a role of its own";
    // Only critical roles keep cases. A trial may keep fewer: a role's step can succeed with
    // no action to keep (Centerpass training trial 8 in the clang build: A's step 2
    // succeeded and A kept no case for it).
    for (const auto& k : kept) {
      EXPECT_TRUE(GetParam().critical.count(k))
          << "trial " << i << ": step " << k.first << " " << k.second;
    }
    all_kept.insert(kept.begin(), kept.end());
  }
  EXPECT_GE(successes, 2) << "of " << kTrials;
  EXPECT_EQ(all_kept, GetParam().critical) << "every critical role keeps a case in some trial";
}

TEST_P(PlanTrialsTest, RetrievalWithTheMergedCasesSucceedsAndUsesThem) {
  const plans::Plan trained = Trained();
  int used = 0, successes = 0;
  for (int i = 0; i < kTrials; ++i) {
    const TrialResult r = RunTrial(e_.spec, trained, agent::Mode::kRetrieval,
                                   MakeScenario(e_.spec, experiment::ScenarioSet::kTest, 1, i))
                              .value();
    successes += r.success;
    for (const AgentResult& a : r.agents) {
      for (const experiment::StepOutcome& o : a.steps) used += o.used_case.has_value();
      EXPECT_TRUE(a.cases.empty());  // retrieval retains nothing
    }
  }
  EXPECT_GT(used, 0);
  EXPECT_GE(successes, 2) << "of " << kTrials;
}

TEST_P(PlanTrialsTest, ReinforcementChangesOnlyTheCasesUsed) {
  const plans::Plan trained = Trained();
  const TrialResult r = RunTrial(e_.spec, trained, agent::Mode::kRL,
                                 MakeScenario(e_.spec, experiment::ScenarioSet::kTest, 1, 0))
                            .value();
  int total_used = 0;
  for (const AgentResult& a : r.agents) {
    plans::Plan updated = trained;
    ApplyReinforcement(a, &updated);
    std::set<std::pair<int, size_t>> used;
    for (const experiment::StepOutcome& o : a.steps) {
      if (o.used_case) used.insert({o.step, *o.used_case});
    }
    total_used += static_cast<int>(used.size());
    for (size_t s = 0; s < trained.steps.size(); ++s) {
      for (size_t i = 0; i < trained.steps[s].cases.size(); ++i) {
        const plans::Case& before = trained.steps[s].cases[i];
        const plans::Case& after = updated.steps[s].cases[i];
        const int64_t delta = after.success + after.failure - before.success - before.failure;
        EXPECT_EQ(delta, used.count({trained.steps[s].number, i}) ? 1 : 0) << s << "/" << i;
      }
    }
    EXPECT_EQ(updated.success + updated.failure, trained.success + trained.failure + 1);
  }
  EXPECT_GT(total_used, 0);
}

TEST_P(PlanTrialsTest, SearchRunsWithoutCases) {
  // Eight test scenarios: UEFA_Fourwaypass's search succeeds in about half (0.538 with one
  // opponent, docs/RESULTS.md), and none of its first four does.
  int successes = 0;
  for (int i = 0; i < 8; ++i) {
    const TrialResult r = RunTrial(e_.spec, e_.plan, agent::Mode::kSearch,
                                   MakeScenario(e_.spec, experiment::ScenarioSet::kTest, 1, i))
                              .value();
    successes += r.success;
    EXPECT_GT(r.cycles, 0);
    for (const AgentResult& a : r.agents) {
      EXPECT_TRUE(a.cases.empty());
      for (const experiment::StepOutcome& o : a.steps) EXPECT_FALSE(o.used_case.has_value());
    }
  }
  EXPECT_GE(successes, 1);
}

TEST_P(PlanTrialsTest, SameInputsSameResult) {
  const experiment::Scenario s = MakeScenario(e_.spec, experiment::ScenarioSet::kTraining, 3, 4);
  const TrialResult a = RunTrial(e_.spec, e_.plan, agent::Mode::kTraining, s).value();
  const TrialResult b = RunTrial(e_.spec, e_.plan, agent::Mode::kTraining, s).value();
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.cycles, b.cycles);
  ASSERT_EQ(a.agents.size(), b.agents.size());
  for (size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].role, b.agents[i].role);
    EXPECT_EQ(a.agents[i].cases, b.agents[i].cases);
  }
}

INSTANTIATE_TEST_SUITE_P(AppendixA, PlanTrialsTest, testing::ValuesIn(kPlans),
                         [](const testing::TestParamInfo<PlanCase>& info) {
                           std::string name = info.param.spec;
                           name = name.substr(name.rfind('/') + 1);
                           name = name.substr(0, name.find('.'));
                           return name;
                         });

}  // namespace
}  // namespace mural::worker
