#include "plans/parser.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::plans {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

Plan MustParseFile(const std::string& path) {
  absl::StatusOr<Plan> plan = ParsePlanFile(path);
  EXPECT_THAT(plan, IsOk());
  return plan.ok() ? *std::move(plan) : Plan{};
}

Plan MustParse(const std::string& text) {
  absl::StatusOr<Plan> plan = ParsePlan(text, "t.mpl");
  EXPECT_THAT(plan, IsOk());
  return plan.ok() ? *std::move(plan) : Plan{};
}

std::vector<int> StepNumbers(const Plan& p) {
  std::vector<int> n;
  for (const Step& s : p.steps) n.push_back(s.number);
  return n;
}

TEST(ParserTest, Singlepass) {
  Plan p = MustParseFile("plans/library/singlepass.mpl");
  EXPECT_EQ(p.name, "Singlepass");
  ASSERT_TRUE(p.rotation_limit.has_value());
  EXPECT_EQ(p.rotation_limit->max_rotation, 120);
  EXPECT_EQ(p.rotation_limit->increment, 15);
  ASSERT_THAT(StepNumbers(p), ElementsAre(10));
  const Step& s = p.steps[0];
  EXPECT_EQ(s.precondition.timeout, 15);
  EXPECT_EQ(s.postcondition.timeout, 40);
  EXPECT_THAT(s.Roles(), ElementsAre("A", "B"));
  const RolePerspective& a = s.precondition.roles[0];
  EXPECT_EQ(a.priority, 10);
  ASSERT_EQ(a.conditions.size(), 2u);
  EXPECT_EQ(a.conditions[0].name, "has-ball");
  EXPECT_FALSE(a.conditions[0].negated);
  const Condition& rect = a.conditions[1];
  EXPECT_EQ(rect.name, "in-rectangle-rel");
  ASSERT_EQ(rect.args.size(), 9u);
  EXPECT_EQ(rect.args[0].symbol, "B");
  EXPECT_EQ(rect.args[1].number, 12.5);
  EXPECT_EQ(rect.args[4].number, -2.5);
  const RolePerspective& b = s.precondition.roles[1];
  EXPECT_EQ(b.priority, -1);
  EXPECT_TRUE(b.conditions[0].negated);
  EXPECT_EQ(b.conditions[0].name, "has-ball");
  EXPECT_TRUE(s.cases.empty());  // no application-knowledge section at all
}

TEST(ParserTest, GivengoSkeleton) {
  Plan p = MustParseFile("plans/library/givengo.mpl");
  EXPECT_EQ(p.name, "Givengo");
  EXPECT_THAT(StepNumbers(p), ElementsAre(10, 20, 30));
  EXPECT_EQ(p.CaseCount(), 0u);
  // Step 20's postcondition from B's perspective: A's target region seen by B.
  const Condition& c = p.steps[1].postcondition.roles[1].conditions[0];
  EXPECT_EQ(c.name, "in-rectangle-rel");
  EXPECT_EQ(c.args[0].symbol, "A");
  EXPECT_EQ(c.args[1].number, 7.78);
  EXPECT_EQ(c.args[8].number, -13.44);
  EXPECT_EQ(p.steps[0].precondition.timeout, 50);
  EXPECT_EQ(p.steps[1].precondition.timeout, 15);
  EXPECT_EQ(p.steps[2].postcondition.timeout, 30);
}

TEST(ParserTest, UefaFourwaypassHasEmptyRoles) {
  Plan p = MustParseFile("plans/library/uefa_fourwaypass.mpl");
  EXPECT_EQ(p.rotation_limit->increment, 30);
  EXPECT_THAT(StepNumbers(p), ElementsAre(1, 2, 3, 4));
  EXPECT_THAT(p.steps[0].Roles(), ElementsAre("A", "B", "C"));
  // Step 3's precondition for B holds only a commented-out condition.
  EXPECT_TRUE(p.steps[2].precondition.roles[1].conditions.empty());
  EXPECT_EQ(p.steps[2].postcondition.roles[0].conditions.size(), 2u);
}

TEST(ParserTest, CenterpassUsesAbsoluteRectangles) {
  Plan p = MustParseFile("plans/library/centerpass.mpl");
  EXPECT_THAT(StepNumbers(p), ElementsAre(1, 2));
  const Condition& r2 = p.steps[0].postcondition.roles[0].conditions[0];
  EXPECT_EQ(r2.name, "in-rectangle-abs");
  ASSERT_EQ(r2.args.size(), 5u);  // A x y width height
  EXPECT_EQ(r2.args[1].number, 95);
  EXPECT_EQ(r2.args[4].number, 20);
}

TEST(ParserTest, InterceptballGotoAndMinimalCase) {
  Plan p = MustParseFile("plans/library/interceptball.mpl");
  EXPECT_FALSE(p.rotation_limit.has_value());
  ASSERT_EQ(p.steps.size(), 2u);
  EXPECT_EQ(p.steps[0].precondition.timeout, 0);  // absent: the default
  ASSERT_EQ(p.steps[0].cases.size(), 1u);
  const Case& c = p.steps[0].cases[0];
  EXPECT_EQ(c.plan, "Interceptball");
  EXPECT_EQ(c.role, "A");
  EXPECT_EQ(c.step, 1);
  EXPECT_EQ(c.gridunit, Case::kDefaultGridUnit);
  EXPECT_EQ(c.success, 0);
  EXPECT_EQ(c.rotation, 0);
  EXPECT_TRUE(c.opponent_constellation.empty());
  ASSERT_EQ(c.action_sequence.size(), 1u);
  EXPECT_EQ(c.action_sequence[0].name, "intercept-ball");
  EXPECT_TRUE(p.steps[1].is_goto());
  EXPECT_EQ(*p.steps[1].goto_step, 1);
}

TEST(ParserTest, AppendixBTrainedGivengo) {
  Plan p = MustParseFile("tests/plans/testdata/givengo_trained_appendix_b.mpl");
  EXPECT_EQ(p.success, 685);
  EXPECT_EQ(p.failure, 381);
  ASSERT_EQ(p.steps.size(), 3u);
  ASSERT_EQ(p.steps[0].cases.size(), 6u);
  ASSERT_EQ(p.steps[1].cases.size(), 5u);
  ASSERT_EQ(p.steps[2].cases.size(), 1u);

  const Case& first = p.steps[0].cases[0];
  EXPECT_EQ(first.gridunit, 1.5);  // spelled grid-unit in Appendix B
  EXPECT_EQ(first.success, 753);
  EXPECT_EQ(first.failure, 8);
  EXPECT_TRUE(first.opponent_constellation.empty());
  ASSERT_EQ(first.action_sequence.size(), 1u);
  EXPECT_EQ(first.action_sequence[0].name, "pass-ball");
  EXPECT_EQ(first.action_sequence[0].args[1].symbol, "B");

  // `(dribble-ball-rel A 6.75 0.75 ...)`: 6.75 = (4 + 0.5) * 1.5, cell (4, 0) at u = 1.5.
  const Case& second = p.steps[0].cases[1];
  EXPECT_THAT(second.opponent_constellation, ElementsAre(GridCell{7, -2}));
  EXPECT_EQ(second.action_sequence[0].args[1].number, (4 + 0.5) * 1.5);
  EXPECT_EQ(second.action_sequence[0].args[2].number, (0 + 0.5) * 1.5);

  const Case& fifth = p.steps[0].cases[4];
  EXPECT_EQ(fifth.rotation, 10.4218);
  EXPECT_THAT(fifth.opponent_constellation,
              ElementsAre(GridCell{7, 1}, GridCell{5, -2}, GridCell{2, 0}));
  EXPECT_EQ(p.steps[0].cases[5].rotation, -69.4121);  // beyond +-60: rotations may be

  const Case& goto_case = p.steps[1].cases[0];
  EXPECT_EQ(goto_case.action_sequence[0].name, "goto-area-rel");
  EXPECT_EQ(goto_case.action_sequence[0].args.size(), 9u);
  EXPECT_EQ(goto_case.action_sequence[0].args[1].number, 8.71123);
  EXPECT_EQ(goto_case.action_sequence[0].args[2].number, -0.715564);

  const Case& last = p.steps[2].cases[0];
  EXPECT_EQ(last.success, 686);
  EXPECT_EQ(last.action_sequence[0].name, "intercept-ball");
}

TEST(ParserTest, CaseFieldsInAnyOrderAndBothGridUnitSpellings) {
  const std::string head = R"((plan P
  (step 1
    (precondition (role A -1 (true A)))
    (postcondition (role A -1 (has-ball A)))
    (application-knowledge
)";
  Plan p = MustParse(head + R"(
      (case P A 1 (action-sequence (goto-ball A)) (rotation -15) (gridunit 2) (failure 3))
      (case P A 1 (grid-unit 0.5) (success 4) (action-sequence (scan-field A use_body)))))))");
  ASSERT_EQ(p.steps[0].cases.size(), 2u);
  EXPECT_EQ(p.steps[0].cases[0].rotation, -15);
  EXPECT_EQ(p.steps[0].cases[0].gridunit, 2);
  EXPECT_EQ(p.steps[0].cases[0].failure, 3);
  EXPECT_EQ(p.steps[0].cases[1].gridunit, 0.5);
  EXPECT_EQ(p.steps[0].cases[1].success, 4);
}

TEST(ParserTest, CommentsAndWhitespaceAreIgnored) {
  Plan p = MustParse(
      "; one\n;; two\n(plan\tP ; trailing\n (step 1 (precondition (role A -1))\r\n"
      "(postcondition (role A -1 (not false A))) ) )\n;; after");
  EXPECT_EQ(p.name, "P");
  EXPECT_TRUE(p.steps[0].postcondition.roles[0].conditions[0].negated);
}

TEST(ParserTest, NumbersKeepTheirValues) {
  Plan p = MustParse(R"((plan P (step 1 (precondition (role A -1
      (in-rectangle-rel A -0 .5 -.25 1e1 3.75 -3.75 0.000001 123456.789)))
      (postcondition (role A -1)))))");
  const std::vector<Arg>& a = p.steps[0].precondition.roles[0].conditions[0].args;
  EXPECT_EQ(a[1].number, 0);
  EXPECT_FALSE(std::signbit(a[1].number));  // -0 folds into 0
  EXPECT_EQ(a[2].number, 0.5);
  EXPECT_EQ(a[3].number, -0.25);
  EXPECT_EQ(a[4].number, 10);
  EXPECT_EQ(a[7].number, 0.000001);
  EXPECT_EQ(a[8].number, 123456.789);
}

TEST(ParserTest, LocationsPointAtElements) {
  Plan p = MustParse(
      "(plan P\n  (step 1\n    (precondition (role A -1 (true A)))\n"
      "    (postcondition (role A -1 (true A)))))");
  EXPECT_EQ(p.steps[0].loc.line, 2);
  EXPECT_EQ(p.steps[0].loc.column, 3);
  EXPECT_EQ(p.steps[0].precondition.roles[0].conditions[0].loc.line, 3);
  EXPECT_EQ(p.steps[0].precondition.roles[0].conditions[0].loc.column, 30);
}

TEST(ParserTest, SyntaxPassAloneAcceptsUnknownNames) {
  // The shape is right; only the meaning pass knows that "kick-it" is no condition.
  const std::string text =
      "(plan P (step 1 (precondition (role A -1 (kick-it A))) (postcondition (role A -1))))";
  EXPECT_THAT(ReadPlanSyntax(text, "t.mpl"), IsOk());
  EXPECT_THAT(ParsePlan(text, "t.mpl"), StatusIs(absl::StatusCode::kInvalidArgument,
                                                 HasSubstr("unknown condition 'kick-it'")));
}

}  // namespace
}  // namespace mural::plans
