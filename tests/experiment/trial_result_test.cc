// A trial's result crosses the wire losslessly, and a malformed one is refused.
#include "experiment/trial_result.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::experiment {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;

TrialResult Example() {
  plans::Case c;
  c.plan = "Singlepass";
  c.role = "A";
  c.step = 10;
  c.gridunit = 1.5;
  c.rotation = -15;
  c.opponent_constellation = {{3, -1}, {4, 2}};
  c.action_sequence = {
      {"dribble-ball-rel",
       {plans::Arg::Symbol("A"), plans::Arg::Number(6.75), plans::Arg::Number(0.75)},
       {}},
      {"pass-ball", {plans::Arg::Symbol("A"), plans::Arg::Symbol("B")}, {}}};
  TrialResult r;
  r.success = true;
  r.cycles = 27;
  r.agents = {{"A", true, {{10, true, std::nullopt}}, {c}}, {"B", true, {{10, true, 3}}, {}}};
  return r;
}

TEST(TrialResultProtoTest, RoundTripsLosslessly) {
  const TrialResult r = Example();
  const mural::v1::TrialResult p = ToProto(r);
  EXPECT_EQ(p.agents(1).steps(0).used_case(), 3);
  EXPECT_FALSE(p.agents(0).steps(0).has_used_case());
  absl::StatusOr<TrialResult> back = FromProto(p);
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(*back, r);
  // And through bytes, as the store keeps it.
  mural::v1::TrialResult parsed;
  ASSERT_TRUE(parsed.ParseFromString(p.SerializeAsString()));
  EXPECT_EQ(*FromProto(parsed), r);
}

// A failed role's step and reason cross too; a reason this version does not know is refused.
TEST(TrialResultProtoTest, AFailedRolesStepAndReasonCross) {
  TrialResult r = Example();
  r.success = false;
  r.agents[1].success = false;
  r.agents[1].failure = mural::v1::FAILURE_REASON_BALL_LOST;
  r.agents[1].failed_step = 10;
  const mural::v1::TrialResult p = ToProto(r);
  EXPECT_EQ(p.agents(1).failure(), mural::v1::FAILURE_REASON_BALL_LOST);
  EXPECT_EQ(p.agents(1).failed_step(), 10);
  EXPECT_EQ(*FromProto(p), r);
  EXPECT_EQ(ReasonText(r.agents[1].failure), "ball lost to an opponent");
  EXPECT_EQ(ReasonKey(r.agents[1].failure), "ball_lost");
  EXPECT_EQ(ReasonKey(mural::v1::FAILURE_REASON_UNSPECIFIED), "");

  mural::v1::TrialResult bad = p;
  bad.mutable_agents(1)->set_failure(static_cast<mural::v1::FailureReason>(99));
  EXPECT_THAT(FromProto(bad),
              StatusIs(absl::StatusCode::kInvalidArgument, "an unknown failure reason"));
}

TEST(TrialResultProtoTest, MalformedResultsAreRefused) {
  mural::v1::TrialResult p = ToProto(Example());
  p.mutable_agents(1)->mutable_steps(0)->set_used_case(-1);
  EXPECT_THAT(FromProto(p),
              StatusIs(absl::StatusCode::kInvalidArgument, "a used case index is negative"));
  p = ToProto(Example());
  p.set_cycles(-5);
  EXPECT_THAT(FromProto(p),
              StatusIs(absl::StatusCode::kInvalidArgument, "a trial's cycles are negative"));
  p = ToProto(Example());
  p.mutable_agents(0)->mutable_cases(0)->set_gridunit(std::numeric_limits<double>::infinity());
  EXPECT_THAT(FromProto(p), StatusIs(absl::StatusCode::kInvalidArgument,
                                     "role A: a case's gridunit or rotation is not finite"));
}

}  // namespace
}  // namespace mural::experiment
