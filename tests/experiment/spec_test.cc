#include "experiment/spec.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"

namespace mural::experiment {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class SpecFilesTest : public ::testing::TestWithParam<const char*> {};

TEST_P(SpecFilesTest, EveryPlanHasAValidSpec) {
  absl::StatusOr<Experiment> e = LoadExperiment(GetParam());
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->spec.training_trials(), 1000);  // Table 5.1
  EXPECT_EQ(e->spec.rl_trials(), 2000);        // §5.3
  EXPECT_EQ(e->spec.gridunit(), 1.5);          // Appendix B
}

INSTANTIATE_TEST_SUITE_P(Library, SpecFilesTest,
                         ::testing::Values("plans/experiments/centerpass.textpb",
                                           "plans/experiments/givengo.textpb",
                                           "plans/experiments/singlepass.textpb",
                                           "plans/experiments/uefa_fourwaypass.textpb"));

TEST(SpecTest, SyntaxErrorsNameTheirPlace) {
  absl::StatusOr<mural::v1::ExperimentSpec> s =
      ParseSpec("name: \"x\"\nteam { role: \"A\" pose { x: oops } }\n", "bad.textpb");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(std::string(s.status().message()), StartsWith("bad.textpb:2:"));
  s = ParseSpec("nmae: \"x\"\n", "bad.textpb");
  ASSERT_FALSE(s.ok());
  // Protobuf's text parser places an unknown field just after its name.
  EXPECT_EQ(std::string(s.status().message()),
            "bad.textpb:1:5: error: Message type \"mural.v1.ExperimentSpec\" has no field named "
            "\"nmae\".");
}

TEST(SpecTest, MeaningErrorsAreAllListed) {
  absl::StatusOr<plans::Plan> plan = plans::ParsePlanFile("plans/library/singlepass.mpl");
  ASSERT_TRUE(plan.ok());
  absl::StatusOr<mural::v1::ExperimentSpec> s = ParseSpec(R"pb(
                                                            team {
                                                              role: "A"
                                                              pose { x: 0 y: 0 }
                                                            }
                                                            team {
                                                              role: "Z"
                                                              pose { x: 90 y: 0 }
                                                            }
                                                            ball_holder: "B"
                                                            opponent_counts: [ 0, 6 ]
                                                            rl_round_size: 0
                                                            gridunit: 0
                                                          )pb",
                                                          "s.textpb");
  ASSERT_TRUE(s.ok()) << s.status();
  absl::Status v = ValidateSpec(*s, *plan, "s.textpb");
  ASSERT_FALSE(v.ok());
  const std::string m(v.message());
  EXPECT_THAT(m, HasSubstr("team role Z is not a role of plan Singlepass"));
  EXPECT_THAT(m, HasSubstr("role Z starts off the pitch"));
  EXPECT_THAT(m, HasSubstr("role B of plan Singlepass has no start"));
  EXPECT_THAT(m, HasSubstr("ball_holder 'B' is not a placed role"));
  EXPECT_THAT(m, HasSubstr("opponent count 0 is outside 1..5"));
  EXPECT_THAT(m, HasSubstr("opponent count 6 is outside 1..5"));
  EXPECT_THAT(m, HasSubstr("no opponent_regions"));
  EXPECT_THAT(m, HasSubstr("rl_round_size must be at least 1"));
  EXPECT_THAT(m, HasSubstr("gridunit must be positive"));
}

TEST(SpecTest, MissingFilesAndPlans) {
  EXPECT_EQ(LoadExperiment("nope.textpb").status().code(), absl::StatusCode::kNotFound);
}

TEST(ScenarioTest, APureFunctionOfItsCoordinates) {
  absl::StatusOr<Experiment> e = LoadExperiment("plans/experiments/givengo.textpb");
  ASSERT_TRUE(e.ok());
  const Scenario a = MakeScenario(e->spec, ScenarioSet::kTraining, 3, 17);
  const Scenario b = MakeScenario(e->spec, ScenarioSet::kTraining, 3, 17);
  ASSERT_EQ(a.opponents.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a.opponents[i].x, b.opponents[i].x);
    EXPECT_EQ(a.opponents[i].y, b.opponents[i].y);
  }
  EXPECT_EQ(a.seed, b.seed);
  // Another index, set or count gives another scenario.
  EXPECT_NE(MakeScenario(e->spec, ScenarioSet::kTraining, 3, 18).opponents[0].x, a.opponents[0].x);
  EXPECT_NE(MakeScenario(e->spec, ScenarioSet::kTest, 3, 17).opponents[0].x, a.opponents[0].x);
  // Opponents inside their region; the ball at A's feet (0.5 m along its body).
  const mural::v1::Region& g = e->spec.opponent_regions(0);
  for (const Scenario::Placed& o : a.opponents) {
    EXPECT_GE(o.x, g.x());
    EXPECT_LE(o.x, g.x() + g.width());
    EXPECT_GE(o.y, g.y());
    EXPECT_LE(o.y, g.y() + g.height());
  }
  EXPECT_NEAR(a.ball_x, -20 + 0.5 * std::cos(56.3099 * M_PI / 180), 1e-9);
  ASSERT_EQ(a.team.size(), 2u);
  EXPECT_EQ(a.team[1].role, "B");
  EXPECT_EQ(a.team[1].x, -12);
}

}  // namespace
}  // namespace mural::experiment
