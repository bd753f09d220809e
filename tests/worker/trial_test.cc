// Plan trials in the simulator with fixed seeds (§3.6): what the cases of Singlepass and
// Givengo hold. plan_trials_test covers every plan's modes.
#include "worker/trial.h"

#include <algorithm>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "arena/field.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "tests/common/status_matchers.h"
#include "worker/pool_executor.h"

namespace mural::worker {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

experiment::Experiment Load(const std::string& path) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(path);
  EXPECT_THAT(e, IsOk());
  return e.ok() ? *e : experiment::Experiment{};
}

// Errors are errors: a game log the caller asked for that cannot be written fails the
// trial (it used to run without a log and say nothing).
TEST(TrialTest, AGameLogThatCannotBeWrittenFailsTheTrial) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  const experiment::Scenario s = MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 1, 0);
  EXPECT_THAT(RunTrial(e.spec, e.plan, agent::Mode::kTraining, s, "/nonexistent-dir/trial.rcg"),
              StatusIs(absl::StatusCode::kNotFound,
                       HasSubstr("cannot create game log '/nonexistent-dir/trial.rcg'")));
}

// A request of no phase (a task from a newer version, say) is refused, not run as training.
TEST(TrialTest, APoolRequestOfNoKnownPhaseIsAnError) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  PoolExecutor pool(e, 2);
  std::vector<experiment::TrialRequest> requests(3);
  for (int i = 0; i < 3; ++i)
    requests[i] = {experiment::Phase::PHASE_TRAIN, 1, i, {&e.plan, &e.plan}};
  requests[1].phase = experiment::Phase::PHASE_UNSPECIFIED;
  EXPECT_THAT(pool.Run(requests, nullptr),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("a trial of no known phase")));
}

TEST(TrialTest, SinglepassTrainingSucceedsAndRetainsCasesForBothRoles) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  int successes = 0;
  for (int i = 0; i < 10; ++i) {
    const experiment::Scenario s = MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 1, i);
    const TrialResult r = RunTrial(e.spec, e.plan, agent::Mode::kTraining, s).value();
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
  // 6 of these 10 succeed (7 before one see of each cycle came after the think, as on the
  // server): most do, and every one that does retains both roles' cases.
  EXPECT_GE(successes, 6);
}

TEST(TrialTest, RetainedCasesMakeAValidPlan) {
  const experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  plans::Plan trained = e.plan;
  for (int i = 0; i < 5; ++i) {
    const TrialResult r = RunTrial(e.spec, e.plan, agent::Mode::kTraining,
                                   MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 2, i))
                              .value();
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
    const TrialResult r = RunTrial(e->spec, e->plan, agent::Mode::kTraining,
                                   MakeScenario(e->spec, experiment::ScenarioSet::kTraining, 1, i))
                              .value();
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

namespace mural::worker {
namespace {

// A one-role plan: A, holding the ball, dribbles into a region 6-15 m ahead of it (its view
// is the x axis of the relative frame).
constexpr char kDribbleAhead[] = R"((plan DribbleAhead
  (rotation-limit 120 15)
  (step 1
    (precondition (timeout 15)
      (role A -1 (has-ball A)))
    (postcondition (timeout 80)
      (role A -1 (in-rectangle-rel A 6 -4 15 -4 15 4 6 4)))))
)";

experiment::Scenario DribbleAheadScenario() {
  experiment::Scenario s;
  s.team.push_back({"A", -20, 0, 0});
  s.ball_x = -19.5;
  s.seed = 7;
  return s;
}

// Algorithm 3.1, line 46: when best-first search finds no sequence within maxSearchDepth,
// the step fails there and then; it does not wait out the postcondition's timeout. With
// depth 1 a single dribble move cannot reach the region; with the spec's depth 8 it can.
TEST(TrialTest, SearchWithoutASolutionFailsTheStepAtOnce) {
  experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  absl::StatusOr<plans::Plan> plan = plans::ParsePlan(kDribbleAhead, "dribble_ahead.mpl");
  ASSERT_THAT(plan, IsOk());
  for (agent::Mode mode : {agent::Mode::kSearch, agent::Mode::kTraining}) {
    e.spec.set_search_depth(1);
    const TrialResult shallow = RunTrial(e.spec, *plan, mode, DribbleAheadScenario()).value();
    ASSERT_EQ(shallow.agents.size(), 1u);
    EXPECT_FALSE(shallow.success);
    ASSERT_EQ(shallow.agents[0].steps.size(), 1u);
    EXPECT_FALSE(shallow.agents[0].steps[0].success);
    EXPECT_TRUE(shallow.agents[0].cases.empty());
    // Matched in the first cycles of play and failed in the same cycle: far below the
    // 80-cycle postcondition timeout it would otherwise have waited for.
    EXPECT_LE(shallow.cycles, 5) << static_cast<int>(mode);
    EXPECT_EQ(shallow.agents[0].failure, mural::v1::FAILURE_REASON_NO_SEARCH_SOLUTION);
    EXPECT_EQ(shallow.agents[0].failed_step, 1);

    e.spec.set_search_depth(8);
    const TrialResult deep = RunTrial(e.spec, *plan, mode, DribbleAheadScenario()).value();
    ASSERT_EQ(deep.agents.size(), 1u);
    EXPECT_TRUE(deep.success) << static_cast<int>(mode);
    EXPECT_GT(deep.cycles, 5);
    EXPECT_EQ(deep.agents[0].failure, mural::v1::FAILURE_REASON_UNSPECIFIED);
    EXPECT_EQ(deep.agents[0].failed_step, 0);
  }
}

// A failed trial says, per spec role, where and why. The ball 20 m from A: has-ball A
// never holds, no role binds, and the precondition's 15 cycles run out.
TEST(TrialTest, AFailedRoleSaysItsStepAndReason) {
  experiment::Experiment e = Load("plans/experiments/singlepass.textpb");
  absl::StatusOr<plans::Plan> plan = plans::ParsePlan(kDribbleAhead, "dribble_ahead.mpl");
  ASSERT_THAT(plan, IsOk());
  experiment::Scenario far = DribbleAheadScenario();
  far.ball_x = 0;
  const TrialResult unbound = RunTrial(e.spec, *plan, agent::Mode::kSearch, far).value();
  ASSERT_EQ(unbound.agents.size(), 1u);
  EXPECT_EQ(unbound.agents[0].role, "");
  EXPECT_EQ(unbound.agents[0].failure, mural::v1::FAILURE_REASON_ROLE_NEVER_BOUND);
  EXPECT_EQ(unbound.agents[0].failed_step, 1);

  // The trial's cycle limit before the dribble's 80-cycle postcondition timeout.
  e.spec.set_cycle_limit(10);
  const TrialResult cut =
      RunTrial(e.spec, *plan, agent::Mode::kSearch, DribbleAheadScenario()).value();
  ASSERT_EQ(cut.agents.size(), 1u);
  EXPECT_EQ(cut.agents[0].role, "A");
  EXPECT_EQ(cut.agents[0].failure, mural::v1::FAILURE_REASON_CYCLE_LIMIT);
  EXPECT_EQ(cut.agents[0].failed_step, 1);

  // Singlepass search with three intercepting opponents, test scenarios 0-7: in 7 an
  // opponent takes the ball (kicks it with the ball in its reach) and both roles say so
  // whatever their timeouts said later; in 4 both time out on step 10; in 0, 1, 2 and 3 the
  // team succeeds (1 lost the ball until sees showed the committed gaze, 2026-12-25).
  // Scenarios 5 and 6 are left out: the GCC (release) and clang (ASan) builds end them
  // differently (5: success and a step-10 timeout; 6: success and B's ball lost), as
  // floating point may differ between compilers on a trial that hangs on a near miss.
  using R = mural::v1::FailureReason;
  struct Expected {
    R a, b;
  };
  const R kNone = mural::v1::FAILURE_REASON_UNSPECIFIED;
  const R kLost = mural::v1::FAILURE_REASON_BALL_LOST;
  const R kTimeout = mural::v1::FAILURE_REASON_POSTCONDITION_TIMEOUT;
  const Expected expected[8] = {{kNone, kNone}, {kNone, kNone},       {kNone, kNone},
                                {kNone, kNone}, {kTimeout, kTimeout}, {kNone, kNone},
                                {kNone, kNone}, {kLost, kLost}};
  const experiment::Experiment sp = Load("plans/experiments/singlepass.textpb");
  for (int index = 0; index < 8; ++index) {
    if (index == 5 || index == 6) continue;
    const experiment::Scenario s = MakeScenario(sp.spec, experiment::ScenarioSet::kTest, 3, index);
    const TrialResult r = RunTrial(sp.spec, sp.plan, agent::Mode::kSearch, s).value();
    EXPECT_EQ(r.success, expected[index].a == kNone && expected[index].b == kNone) << index;
    ASSERT_EQ(r.agents.size(), 2u);
    for (const AgentResult& a : r.agents) {
      const R want = a.role == "A" ? expected[index].a : expected[index].b;
      EXPECT_EQ(a.failure, want) << index << " " << a.role;
      EXPECT_EQ(a.failed_step, want == kNone ? 0 : 10) << index << " " << a.role;
    }
  }
}

// The spec's player_types (issue 17 item 7, facts §2.3): heterogeneous gives every player
// a random type of the server's, different within its team; the default leaves type 0.
TEST(TrialTest, HeterogeneousPlayerTypesGiveEachPlayerOfATeamADifferentType) {
  experiment::Experiment e = Load("plans/experiments/givengo.textpb");
  const experiment::Scenario s = MakeScenario(e.spec, experiment::ScenarioSet::kTraining, 3, 4);
  auto types_after = [&](mural::v1::PlayerTypes mode, TrialResult* result) {
    e.spec.set_player_types(mode);
    std::unique_ptr<arena::Field> field = arena::InProcessField(s.seed);
    absl::StatusOr<TrialResult> r = RunTrialOn(*field, e.spec, e.plan, agent::Mode::kTraining, s);
    EXPECT_THAT(r, IsOk());
    if (r.ok()) *result = *r;
    std::map<std::string, std::vector<int>> types;
    const sim::World& w = *field->world();
    for (size_t i = 0; i < w.num_players(); ++i) {
      const sim::PlayerState& p = w.player(static_cast<int>(i));
      types[p.team].push_back(p.type);
    }
    return types;
  };
  TrialResult plain, hetero, again;
  std::map<std::string, std::vector<int>> d = types_after(mural::v1::PLAYER_TYPES_DEFAULT, &plain);
  EXPECT_THAT(d["MuRAL"], ::testing::ElementsAre(0, 0));
  EXPECT_THAT(d["Opp"], ::testing::ElementsAre(0, 0, 0));
  std::map<std::string, std::vector<int>> h =
      types_after(mural::v1::PLAYER_TYPES_HETEROGENEOUS, &hetero);
  for (const auto& [team, ids] : h) {
    SCOPED_TRACE(team);
    for (int id : ids) {
      EXPECT_GE(id, 1);
      EXPECT_LE(id, 17);
    }
    EXPECT_EQ(std::set<int>(ids.begin(), ids.end()).size(), ids.size()) << "pt_max 1";
  }
  // The ball-lost check takes the kicker's reach from its type.
  std::unique_ptr<arena::Field> field = arena::InProcessField(s.seed);
  const sim::PlayerType& t5 = field->world()->player_types()[5];
  EXPECT_DOUBLE_EQ(field->KickableArea(5), t5.player_size + 0.085 + t5.kickable_margin);
  // From the scenario's seed: the same types and the same trial again.
  EXPECT_EQ(types_after(mural::v1::PLAYER_TYPES_HETEROGENEOUS, &again), h);
  EXPECT_EQ(again, hetero);
}

TEST(TrialTest, APlayerTypesValueOfNoKindIsASpecError) {
  experiment::Experiment e = Load("plans/experiments/givengo.textpb");
  e.spec.set_player_types(static_cast<mural::v1::PlayerTypes>(7));
  EXPECT_THAT(experiment::ValidateSpec(e.spec, e.plan, "givengo.textpb"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("player_types 7")));
}

}  // namespace
}  // namespace mural::worker
