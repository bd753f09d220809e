#include "plans/proto_convert.h"

#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "tests/common/status_matchers.h"

namespace mural::plans {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

class ProtoRoundTripTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ProtoRoundTripTest, TextProtoTextIsLossless) {
  absl::StatusOr<Plan> plan = ParsePlanFile(GetParam());
  ASSERT_THAT(plan, IsOk());
  mural::v1::Plan wire = ToProto(*plan);

  // Through the binary wire form...
  mural::v1::Plan received;
  ASSERT_TRUE(received.ParseFromString(wire.SerializeAsString()));
  absl::StatusOr<Plan> back = FromProto(received);
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(*back, *plan);
  EXPECT_EQ(PrintPlan(*back), PrintPlan(*plan));

  // ...and through protobuf's text format.
  std::string text;
  ASSERT_TRUE(google::protobuf::TextFormat::PrintToString(wire, &text));
  mural::v1::Plan from_text;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &from_text));
  absl::StatusOr<Plan> back2 = FromProto(from_text);
  ASSERT_THAT(back2, IsOk());
  EXPECT_EQ(PrintPlan(*back2), PrintPlan(*plan));
}

INSTANTIATE_TEST_SUITE_P(Library, ProtoRoundTripTest,
                         ::testing::Values("plans/library/centerpass.mpl",
                                           "plans/library/givengo.mpl",
                                           "plans/library/singlepass.mpl",
                                           "plans/library/uefa_fourwaypass.mpl",
                                           "plans/library/interceptball.mpl",
                                           "tests/plans/testdata/givengo_trained_appendix_b.mpl"));

TEST(ProtoConvertTest, GotoAndOptionalRotationLimitSurvive) {
  absl::StatusOr<Plan> plan = ParsePlanFile("plans/library/interceptball.mpl");
  ASSERT_TRUE(plan.ok());
  mural::v1::Plan wire = ToProto(*plan);
  EXPECT_FALSE(wire.has_rotation_limit());
  ASSERT_EQ(wire.steps_size(), 2);
  EXPECT_TRUE(wire.steps(1).has_goto_step());
  EXPECT_EQ(wire.steps(1).goto_step(), 1);
  EXPECT_FALSE(wire.steps(0).has_goto_step());
}

mural::v1::Plan WireFromText(const std::string& text) {
  mural::v1::Plan p;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(text, &p));
  return p;
}

constexpr char kWireStep[] = R"pb(
  name: "P"
  steps {
    number: 1
    precondition {
      roles {
        role: "A"
        priority: -1
        conditions {
          name: "has-ball"
          args { symbol: "A" }
        }
      }
    }
    postcondition { roles { role: "A" priority: -1 } }
  }
)pb";

TEST(ProtoConvertTest, ValidWireStep) { EXPECT_TRUE(FromProto(WireFromText(kWireStep)).ok()); }

TEST(ProtoConvertTest, ArgumentWithoutValueIsRejected) {
  mural::v1::Plan p = WireFromText(kWireStep);
  p.mutable_steps(0)->mutable_precondition()->mutable_roles(0)->mutable_conditions(0)->add_args();
  EXPECT_THAT(FromProto(p, "rpc"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "rpc: step 1: an argument has neither symbol nor number"));
}

TEST(ProtoConvertTest, SemanticErrorsNameThePathWithoutLocations) {
  mural::v1::Plan p = WireFromText(kWireStep);
  p.mutable_steps(0)->mutable_precondition()->mutable_roles(0)->mutable_conditions(0)->set_name(
      "kick");
  EXPECT_THAT(FromProto(p, "rpc"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       StartsWith("rpc: error: step 1, precondition, role A, condition 1: "
                                  "unknown condition 'kick'")));
}

TEST(ProtoConvertTest, NamesThatWouldNotPrintAsSymbolsAreRejected) {
  // A plan from the wire must print to text that parses back.
  mural::v1::Plan p = WireFromText(kWireStep);
  p.mutable_steps(0)->mutable_postcondition()->mutable_roles(0)->set_role("A B");
  EXPECT_THAT(FromProto(p, "rpc"), StatusIs(absl::StatusCode::kInvalidArgument,
                                            HasSubstr("role name 'A B' is not a symbol")));
  p = WireFromText(kWireStep);
  p.set_success(int64_t{1} << 60);
  EXPECT_THAT(FromProto(p, "rpc"),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("larger than 2^53")));
}

TEST(ProtoConvertTest, NonFiniteNumbersAreRejected) {
  mural::v1::Plan p = WireFromText(kWireStep);
  auto* cond = p.mutable_steps(0)->mutable_precondition()->mutable_roles(0)->mutable_conditions(0);
  cond->set_name("in-rectangle-rel");
  for (int i = 0; i < 8; ++i) cond->add_args()->set_number(i == 3 ? 1.0 / 0.0 : 1.0);
  EXPECT_THAT(FromProto(p), StatusIs(absl::StatusCode::kInvalidArgument,
                                     "<proto>: step 1: a number is not finite"));
}

}  // namespace
}  // namespace mural::plans
