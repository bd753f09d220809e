// The driver's windows (experiment/driver.cc): however many trials a phase has, it asks the
// executor for at most 4 chunks of 4,096 at once, and the results still come back in request
// order, so a 10-million-trial job costs the coordinator no more tasks at a time than a small
// one (issue 13: it once made them all up front and grew to 3 GB). The executor here answers
// at once, without a simulator: each result carries its request's index in `cycles`.
#include "experiment/driver.h"

#include <algorithm>
#include <atomic>

#include "absl/synchronization/mutex.h"
#include "experiment/spec.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"

namespace mural::experiment {
namespace {

class CountingExecutor : public Executor {
 public:
  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    {
      absl::MutexLock lock(&mu_);
      outstanding_ += requests.size();
      peak_ = std::max(peak_, outstanding_);
      largest_call_ = std::max(largest_call_, requests.size());
    }
    std::vector<TrialResult> out(requests.size());
    for (size_t i = 0; i < requests.size(); ++i) {
      out[i].cycles = requests[i].index;  // where it came from
      out[i].agents.resize(1);
      if (done) done(i);
    }
    absl::MutexLock lock(&mu_);
    outstanding_ -= requests.size();
    return out;
  }
  size_t peak() {
    absl::MutexLock lock(&mu_);
    return peak_;
  }
  size_t largest_call() {
    absl::MutexLock lock(&mu_);
    return largest_call_;
  }

 private:
  absl::Mutex mu_;
  size_t outstanding_ ABSL_GUARDED_BY(mu_) = 0;
  size_t peak_ ABSL_GUARDED_BY(mu_) = 0;
  size_t largest_call_ ABSL_GUARDED_BY(mu_) = 0;
};

TEST(DriverWindowTest, ManyTrialsAreAskedForInBoundedWindowsAndComeBackInOrder) {
  absl::StatusOr<Experiment> e =
      ExperimentFromText(testing::ReadFile("plans/experiments/singlepass.textpb"),
                         testing::ReadFile("plans/library/singlepass.mpl"), "singlepass");
  ASSERT_TRUE(e.ok()) << e.status();
  e->spec.set_training_trials(30000);  // x 5 opponent counts: 150,000 training trials
  e->spec.set_test_trials(9000);       // 90,000 retrieval and search trials
  e->spec.set_rl_trials(10);
  CountingExecutor executor;
  // The scale is applied where an experiment enters; the driver refuses to guess it.
  EXPECT_THAT(RunExperiment(*e, executor),
              testing::StatusIs(absl::StatusCode::kFailedPrecondition,
                                "the experiment is not scaled (experiment::Scaled)"));
  absl::StatusOr<ExperimentRun> run = RunExperiment(Scaled(*e, 1).value(), executor);
  ASSERT_TRUE(run.ok()) << run.status();
  EXPECT_LE(executor.largest_call(), 4096u);
  // Training alone, or retrieval and search beside the RL chains (rounds of 1: 5 at a time).
  EXPECT_LE(executor.peak(), 4u * 4096u + 5u);
  EXPECT_GT(executor.peak(), 4096u);  // the windows overlap
  for (int k = 1; k <= 5; ++k) {
    for (const Phase p : {Phase::PHASE_TRAIN, Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH}) {
      const std::vector<TrialResult>& got = run->results.at(p).at(k);
      ASSERT_EQ(got.size(), p == Phase::PHASE_TRAIN ? 30000u : 9000u) << PhaseName(p) << " " << k;
      for (size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].cycles, static_cast<int>(i)) << PhaseName(p) << " " << k;
      }
    }
  }
}

// §3.6.3: a chain's trials reinforce its plans in trial order, round after round. The
// segment returns the plans it ends with, so the driver does not apply the same results a
// second time (it once did, and the coordinator a third).
TEST(ChainRoundsTest, EachRoundSeesTheRoundsBeforeAndTheChainReturnsThePlansItEndsWith) {
  absl::StatusOr<Experiment> e =
      ExperimentFromText(testing::ReadFile("plans/experiments/singlepass.textpb"),
                         testing::ReadFile("plans/library/singlepass.mpl"), "singlepass");
  ASSERT_TRUE(e.ok()) << e.status();
  const int success0 = e->plan.success, failure0 = e->plan.failure;
  // Trials 0..9 in rounds of 3: member 0 succeeds unless index % 3 == 0, member 1 always.
  int seen_rounds = 0;
  absl::StatusOr<ChainRun> chain = RunChainRounds(
      {2, 0, 10, 3, {&e->plan, &e->plan}},
      [&](const std::vector<TrialRequest>& round, size_t offset) {
        EXPECT_EQ(offset, static_cast<size_t>(3 * seen_rounds));
        // The plans of this round carry every earlier trial's reinforcement.
        const int before = static_cast<int>(offset);
        const int failed_before = (before + 2) / 3;  // indices 0, 3, 6 ... below `before`
        EXPECT_EQ(round.front().plans[0]->success, success0 + before - failed_before);
        EXPECT_EQ(round.front().plans[0]->failure, failure0 + failed_before);
        EXPECT_EQ(round.front().plans[1]->success, success0 + before);
        ++seen_rounds;
        std::vector<TrialResult> out(round.size());
        for (size_t i = 0; i < round.size(); ++i) {
          out[i].cycles = round[i].index;
          out[i].agents.resize(2);
          out[i].agents[0].success = round[i].index % 3 != 0;
          out[i].agents[1].success = true;
        }
        return absl::StatusOr<std::vector<TrialResult>>(std::move(out));
      });
  ASSERT_TRUE(chain.ok()) << chain.status();
  EXPECT_EQ(seen_rounds, 4);  // 3 + 3 + 3 + 1
  ASSERT_EQ(chain->results.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(chain->results[i].cycles, i);
  ASSERT_EQ(chain->plans.size(), 2u);
  EXPECT_EQ(chain->plans[0].success, success0 + 6);  // 1, 2, 4, 5, 7, 8
  EXPECT_EQ(chain->plans[0].failure, failure0 + 4);  // 0, 3, 6, 9
  EXPECT_EQ(chain->plans[1].success, success0 + 10);
  EXPECT_EQ(e->plan.success, success0);  // the segment's own plans are not changed
}

// Singlepass with these opponent counts and trials per count (not yet scaled).
Experiment SmallSinglepass(const std::vector<int>& counts, int training, int test, int rl) {
  absl::StatusOr<Experiment> e =
      ExperimentFromText(testing::ReadFile("plans/experiments/singlepass.textpb"),
                         testing::ReadFile("plans/library/singlepass.mpl"), "singlepass");
  EXPECT_TRUE(e.ok()) << e.status();
  e->spec.clear_opponent_counts();
  for (int k : counts) e->spec.add_opponent_counts(k);
  e->spec.set_training_trials(training);
  e->spec.set_test_trials(test);
  e->spec.set_rl_trials(rl);
  return *std::move(e);
}

// A training case of Singlepass's role A at step 10, used once successfully: a dribble through
// (x, y), and a pass after it when asked.
plans::Case DribbleCase(double x, double y, bool pass) {
  plans::Case c;
  c.plan = "Singlepass";
  c.role = "A";
  c.step = 10;
  c.gridunit = 1.5;
  c.success = 1;
  plans::Action dribble;
  dribble.name = "dribble-ball-rel";
  dribble.args = {plans::Arg::Symbol("A"), plans::Arg::Number(x), plans::Arg::Number(y)};
  c.action_sequence = {dribble};
  if (pass) {
    plans::Action p;
    p.name = "pass-ball";
    p.args = {plans::Arg::Symbol("A"), plans::Arg::Symbol("B")};
    c.action_sequence.push_back(p);
  }
  return c;
}

// An executor whose every training trial succeeds and retains, for role A of step 10, a
// dribble through (2 + 0.1 (index % 5), -1) and then a pass: five different first waypoints,
// all in cell [0, 3) x [-3, 0) of a 3 m grid. Application trials fail at once.
class DribblingExecutor : public Executor {
 public:
  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    std::vector<TrialResult> out(requests.size());
    for (size_t i = 0; i < requests.size(); ++i) {
      out[i].agents.resize(2);
      if (requests[i].phase == Phase::PHASE_TRAIN) {
        out[i].success = true;
        const plans::Case c = DribbleCase(2.0 + 0.1 * (requests[i].index % 5), -1.0, true);
        out[i].agents[0].cases.push_back(c);
      }
      if (done) done(i);
    }
    return out;
  }
};

// §6.1 item 3 in the experiment: generalize_grid makes the merge of training's cases one case
// where the plain merge keeps five, with every trial's count; the case kept is the member
// with the smallest waypoint (2.0, -1.0).
TEST(GeneralizedMergeTest, TheSpecsGridMergesTrainingsDribblesThroughOneCell) {
  const Experiment e = SmallSinglepass({1}, 20, 1, 1);
  auto merged_cases = [&](double grid) {
    Experiment x = Scaled(e, 1).value();
    x.spec.set_generalize_grid(grid);
    DribblingExecutor executor;
    absl::StatusOr<ExperimentRun> run = RunExperiment(x, executor);
    EXPECT_TRUE(run.ok()) << run.status();
    return run.ok() ? run->merged.steps[0].cases : std::vector<plans::Case>{};
  };
  const std::vector<plans::Case> plain = merged_cases(0);
  ASSERT_EQ(plain.size(), 5u);
  for (const plans::Case& c : plain) EXPECT_EQ(c.success, 4);
  const std::vector<plans::Case> general = merged_cases(3);
  ASSERT_EQ(general.size(), 1u);
  EXPECT_EQ(general[0].success, 20);
  EXPECT_EQ(general[0].action_sequence[0].args[1].number, 2.0);
  EXPECT_EQ(general[0].action_sequence[0].args[2].number, -1.0);
}

// An executor that keeps every request and answers by a rule: retrieval fails where
// index % 3 == round % 3 (round 0: indices 0, 3, 6, ...; round 1: 1, 4, ...), training
// succeeds and retains a case whose dribble names the (round, index) it came from.
class RecordingExecutor : public Executor {
 public:
  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    std::vector<TrialResult> out(requests.size());
    for (size_t i = 0; i < requests.size(); ++i) {
      const TrialRequest& q = requests[i];
      {
        absl::MutexLock lock(&mu_);
        seen_.push_back({q.phase, q.opponents, q.index, q.round,
                         q.plans.empty() ? 0 : q.plans[0]->CaseCount()});
      }
      out[i].agents.resize(2);
      if (q.phase == Phase::PHASE_TRAIN) {
        out[i].success = true;
        const plans::Case c = DribbleCase(q.round, q.index + 100 * q.opponents, false);
        out[i].agents[0].cases.push_back(c);
      } else {
        out[i].success = q.index % 3 != q.round % 3;
      }
      if (done) done(i);
    }
    return out;
  }
  struct Seen {
    Phase phase;
    int opponents, index, round;
    size_t plan_cases;  // of the first member's plan, as asked
  };
  std::vector<Seen> seen() {
    absl::MutexLock lock(&mu_);
    return seen_;
  }

 private:
  absl::Mutex mu_;
  std::vector<Seen> seen_ ABSL_GUARDED_BY(mu_);
};

// §6.1 item 2: round r trains exactly on the round before's failed retrieval scenarios (in
// the round before's test set), merges their cases into the round before's plan, and applies
// that plan (retrieval and RL) on test set r.
TEST(RefinementTest, EachRoundTrainsOnTheFailuresBeforeItAndAppliesItsOwnPlan) {
  Experiment e = SmallSinglepass({1, 3}, 2, 9, 4);
  e.spec.set_refine_rounds(2);
  RecordingExecutor executor;
  absl::StatusOr<ExperimentRun> run = RunExperiment(Scaled(e, 1).value(), executor);
  ASSERT_TRUE(run.ok()) << run.status();
  ASSERT_EQ(run->refinements.size(), 2u);
  const std::vector<RecordingExecutor::Seen> seen = executor.seen();
  for (int r = 1; r <= 2; ++r) {
    const ExperimentRun::Refinement& f = run->refinements[r - 1];
    for (int k : {1, 3}) {
      // Failed before: round 0's indices 0, 3, 6; round 1's 1, 4, 7.
      const std::vector<int> want = r == 1 ? std::vector<int>{0, 3, 6} : std::vector<int>{1, 4, 7};
      EXPECT_EQ(f.retrained.at(k), want) << r << " " << k;
      std::vector<int> trained, retrieved, rl;
      for (const RecordingExecutor::Seen& q : seen) {
        if (q.round != r || q.opponents != k) continue;
        if (q.phase == Phase::PHASE_TRAIN) trained.push_back(q.index);
        if (q.phase == Phase::PHASE_RETRIEVAL) {
          retrieved.push_back(q.index);
          EXPECT_EQ(q.plan_cases, f.merged.CaseCount());
        }
        if (q.phase == Phase::PHASE_RL) rl.push_back(q.index);
        EXPECT_NE(q.phase, Phase::PHASE_SEARCH);
      }
      std::sort(trained.begin(), trained.end());
      std::sort(retrieved.begin(), retrieved.end());
      EXPECT_EQ(trained, want);
      EXPECT_EQ(retrieved, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
      EXPECT_EQ(rl, (std::vector<int>{0, 1, 2, 3}));  // a chain: in order
      EXPECT_EQ(f.results.at(Phase::PHASE_RETRIEVAL).at(k).size(), 9u);
      EXPECT_EQ(f.results.at(Phase::PHASE_RL).at(k).size(), 4u);
    }
  }
  // The pipeline's merge holds 2 counts x 2 training cases; each round adds 2 x 3.
  EXPECT_EQ(run->merged.CaseCount(), 4u);
  EXPECT_EQ(run->refinements[0].merged.CaseCount(), 10u);
  EXPECT_EQ(run->refinements[1].merged.CaseCount(), 16u);
}

// Which scenario a request plays: the pipeline's sets as before; a round's training on the
// round before's test set; its application on a fresh one.
TEST(RefinementTest, ARoundsTrainingReplaysTheTestScenarioItLearnsFrom) {
  absl::StatusOr<Experiment> e =
      ExperimentFromText(testing::ReadFile("plans/experiments/givengo.textpb"),
                         testing::ReadFile("plans/library/givengo.mpl"), "givengo");
  ASSERT_TRUE(e.ok()) << e.status();
  auto same = [](const Scenario& a, const Scenario& b) {
    return a.seed == b.seed && a.opponents.size() == b.opponents.size() &&
           a.opponents[0].x == b.opponents[0].x && a.opponents[0].y == b.opponents[0].y;
  };
  const mural::v1::ExperimentSpec& spec = e->spec;
  const Scenario training = MakeScenario(spec, ScenarioSet::kTraining, 2, 7);
  const Scenario test = MakeScenario(spec, ScenarioSet::kTest, 2, 7);
  EXPECT_TRUE(same(ScenarioOf(spec, {Phase::PHASE_TRAIN, 2, 7, {}, 0}), training));
  EXPECT_TRUE(same(ScenarioOf(spec, {Phase::PHASE_RETRIEVAL, 2, 7, {}, 0}), test));
  EXPECT_TRUE(same(ScenarioOf(spec, {Phase::PHASE_TRAIN, 2, 7, {}, 1}), test));
  const Scenario fresh = ScenarioOf(spec, {Phase::PHASE_RETRIEVAL, 2, 7, {}, 1});
  EXPECT_FALSE(same(fresh, test));
  EXPECT_FALSE(same(fresh, training));
  EXPECT_TRUE(same(ScenarioOf(spec, {Phase::PHASE_TRAIN, 2, 7, {}, 2}), fresh));
  EXPECT_TRUE(same(ScenarioOf(spec, {Phase::PHASE_RL, 2, 7, {}, 1}), fresh));
}

}  // namespace
}  // namespace mural::experiment
