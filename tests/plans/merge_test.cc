#include "plans/merge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "tests/common/status_matchers.h"

namespace mural::plans {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;

// A one-step plan for role A (and B) holding `cases` as MuRAL-PL case text.
Plan WithCases(const std::string& cases, int success = 0, int failure = 0) {
  const std::string text = "(plan P (success " + std::to_string(success) + ") (failure " +
                           std::to_string(failure) +
                           ") (rotation-limit 120 15) (step 1 (precondition (role A -1 "
                           "(has-ball A)) (role B -1)) (postcondition (role A -1 (has-ball B)) "
                           "(role B -1 (has-ball B))) (application-knowledge " +
                           cases + ")))";
  absl::StatusOr<Plan> p = ParsePlan(text, "t.mpl");
  EXPECT_THAT(p, IsOk());
  return p.ok() ? *p : Plan{};
}

std::string Case(const std::string& body, int success = 1, int failure = 0) {
  return "(case P A 1 (success " + std::to_string(success) + ") (failure " +
         std::to_string(failure) + ") " + body + ")";
}

absl::StatusOr<Plan> Merge(std::vector<const Plan*> plans) { return MergePlans(plans); }

TEST(MergeTest, DuplicatesAtTwoDecimalsCollapseAndCountsAdd) {
  Plan a =
      WithCases(Case("(rotation 10.4218) (action-sequence (dribble-ball-rel A 6.751 0.75) "
                     "(pass-ball A B))",
                     3, 1));
  Plan b =
      WithCases(Case("(rotation 10.4249) (action-sequence (dribble-ball-rel A 6.7549 0.7501) "
                     "(pass-ball A B))",
                     5, 2));
  absl::StatusOr<Plan> m = Merge({&a, &b});
  ASSERT_THAT(m, IsOk());
  ASSERT_EQ(m->steps[0].cases.size(), 1u);
  const plans::Case& c = m->steps[0].cases[0];
  EXPECT_EQ(c.success, 8);
  EXPECT_EQ(c.failure, 3);
  // The representative is the one with the smaller exact values, whatever the order.
  EXPECT_EQ(c.rotation, 10.4218);
  EXPECT_EQ(c.action_sequence[0].args[1].number, 6.751);
}

TEST(MergeTest, TwoDecimalBoundary) {
  // 0.124 and 0.121 are both 0.12; 0.126 is 0.13; 0.125 rounds away from zero to 0.13.
  auto merged_count = [](double x, double y) {
    Plan a =
        WithCases(Case("(rotation " + std::to_string(x) + ") (action-sequence (goto-ball A))"));
    Plan b =
        WithCases(Case("(rotation " + std::to_string(y) + ") (action-sequence (goto-ball A))"));
    absl::StatusOr<Plan> m = MergePlans({&a, &b});
    EXPECT_TRUE(m.ok());
    return m.ok() ? m->steps[0].cases.size() : 0u;
  };
  EXPECT_EQ(merged_count(0.121, 0.124), 1u);
  EXPECT_EQ(merged_count(0.124, 0.126), 2u);
  EXPECT_EQ(merged_count(0.125, 0.126), 1u);
  EXPECT_EQ(merged_count(-0.004, 0.004), 1u);  // both 0.00
  EXPECT_EQ(merged_count(-0.005, 0.005), 2u);  // -0.01 and 0.01
  EXPECT_EQ(merged_count(7, 7.01), 2u);
}

TEST(MergeTest, EveryIdentityFieldSeparatesCases) {
  const std::string base =
      "(gridunit 1.5) (rotation 0) (opponent-constellation (1 2)) "
      "(action-sequence (pass-ball A B))";
  const std::vector<std::string> variants = {
      base,
      "(gridunit 2) (rotation 0) (opponent-constellation (1 2)) (action-sequence (pass-ball A B))",
      "(gridunit 1.5) (rotation 15) (opponent-constellation (1 2)) (action-sequence (pass-ball A "
      "B))",
      "(gridunit 1.5) (rotation 0) (opponent-constellation (1 3)) (action-sequence (pass-ball A "
      "B))",
      "(gridunit 1.5) (rotation 0) (opponent-constellation) (action-sequence (pass-ball A B))",
      "(gridunit 1.5) (rotation 0) (opponent-constellation (1 2)) (action-sequence (goto-ball A))",
      "(gridunit 1.5) (rotation 0) (opponent-constellation (1 2)) "
      "(action-sequence (goto-ball A) (pass-ball A B))",
  };
  std::string all;
  for (const std::string& v : variants) all += Case(v);
  all += "(case P B 1 " + base.substr(0, base.find("(action")) +
         "(action-sequence (intercept-ball B)))";
  Plan p = WithCases(all);
  absl::StatusOr<Plan> m = MergePlans({&p});
  ASSERT_THAT(m, IsOk());
  EXPECT_EQ(m->steps[0].cases.size(), variants.size() + 1);
}

TEST(MergeTest, ConstellationIsASet) {
  Plan a = WithCases(Case("(opponent-constellation (1 2) (3 4)) (action-sequence (goto-ball A))"));
  Plan b = WithCases(Case("(opponent-constellation (3 4) (1 2)) (action-sequence (goto-ball A))"));
  absl::StatusOr<Plan> m = MergePlans({&a, &b});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->steps[0].cases.size(), 1u);
  EXPECT_EQ(m->steps[0].cases[0].success, 2);
}

TEST(MergeTest, PlanCountsAdd) {
  Plan a = WithCases("", 3, 4);
  Plan b = WithCases("", 10, 20);
  absl::StatusOr<Plan> m = MergePlans({&a, &b});
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->success, 13);
  EXPECT_EQ(m->failure, 24);
}

TEST(MergeTest, ResultIsIndependentOfOrderAndGrouping) {
  std::vector<Plan> plans = {
      WithCases(Case("(rotation 1) (action-sequence (goto-ball A))", 1, 0) +
                Case("(rotation 2.001) (action-sequence (pass-ball A B))", 2, 1)),
      WithCases(Case("(rotation 2.004) (action-sequence (pass-ball A B))", 5, 0) +
                "(case P B 1 (action-sequence (intercept-ball B)))"),
      WithCases(Case("(rotation 1.0001) (action-sequence (goto-ball A))", 0, 7) +
                Case("(rotation -30) (opponent-constellation (2 -1)) "
                     "(action-sequence (dribble-ball-rel A 0.75 -2.25) (pass-ball A B))")),
      WithCases(Case("(rotation 2) (action-sequence (pass-ball A B))", 1, 1), 4, 5),
  };
  std::vector<const Plan*> order;
  for (const Plan& p : plans) order.push_back(&p);
  absl::StatusOr<Plan> reference = MergePlans(order);
  ASSERT_THAT(reference, IsOk());
  const std::string expected = PrintPlan(*reference);
  EXPECT_EQ(reference->steps[0].cases.size(), 4u);

  // Every permutation gives the same bytes.
  std::sort(order.begin(), order.end());
  int permutations = 0;
  do {
    absl::StatusOr<Plan> m = MergePlans(order);
    ASSERT_TRUE(m.ok());
    EXPECT_EQ(PrintPlan(*m), expected);
    ++permutations;
  } while (std::next_permutation(order.begin(), order.end()));
  EXPECT_EQ(permutations, 24);

  // Grouping: merge(merge(0, 1), merge(2, 3)) and merge(0, merge(1, merge(2, 3))).
  absl::StatusOr<Plan> left = MergePlans({&plans[0], &plans[1]});
  absl::StatusOr<Plan> right = MergePlans({&plans[2], &plans[3]});
  ASSERT_TRUE(left.ok() && right.ok());
  absl::StatusOr<Plan> grouped = MergePlans({&*left, &*right});
  ASSERT_TRUE(grouped.ok());
  EXPECT_EQ(PrintPlan(*grouped), expected);
  absl::StatusOr<Plan> inner = MergePlans({&plans[2], &plans[3]});
  absl::StatusOr<Plan> mid = MergePlans({&plans[1], &*inner});
  absl::StatusOr<Plan> outer = MergePlans({&plans[0], &*mid});
  ASSERT_TRUE(outer.ok());
  EXPECT_EQ(PrintPlan(*outer), expected);
}

TEST(MergeTest, MergingAPlanWithItselfDoublesCounts) {
  absl::StatusOr<Plan> b = ParsePlanFile("tests/plans/testdata/givengo_trained_appendix_b.mpl");
  ASSERT_TRUE(b.ok());
  absl::StatusOr<Plan> m = MergePlans({&*b, &*b});
  ASSERT_THAT(m, IsOk());
  EXPECT_EQ(m->CaseCount(), b->CaseCount());
  EXPECT_EQ(m->success, 2 * 685);
  int64_t total = 0, merged_total = 0;
  for (const Step& s : b->steps)
    for (const plans::Case& c : s.cases) total += c.success;
  for (const Step& s : m->steps)
    for (const plans::Case& c : s.cases) merged_total += c.success;
  EXPECT_EQ(merged_total, 2 * total);
  // The merged plan is itself a valid plan.
  EXPECT_TRUE(ParsePlan(PrintPlan(*m), "merged.mpl").ok());
}

TEST(MergeTest, SkeletonsMustAgree) {
  Plan a = WithCases("");
  absl::StatusOr<Plan> other = ParsePlanFile("plans/library/givengo.mpl");
  ASSERT_TRUE(other.ok());
  EXPECT_THAT(MergePlans({&a, &*other}, {"a.mpl", "givengo.mpl"}),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "givengo.mpl is plan Givengo, but a.mpl is plan P"));

  Plan b = a;
  b.steps[0].precondition.timeout = 9;
  EXPECT_THAT(MergePlans({&a, &b}),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "input 2 differs from input 1 in step 1 (its number, goto or conditions)"));
  EXPECT_THAT(MergePlans({}),
              StatusIs(absl::StatusCode::kInvalidArgument, "merge needs at least one plan"));
}

// §6.1 item 3. Grid 3 by hand: 2.25 and 2.0 lie in [0, 3); -0.75, -1.2, -2.25 in [-3, 0);
// 3.75, 4.0, 4.4, 5.25, 5.9 in [3, 6); -3.75, -4.4 in [-6, -3); -6.75, -7.4 in [-9, -6). So
// both dribbles below run through the cells (0,-1) (1,-1) (1,-2) (1,-3), Appendix B's
// visiting (0,-1) and (1,-2) twice in a row.
TEST(GeneralizeTest, TypeIdenticalDribblesWhosePointsShareCellsAreDuplicates) {
  // Appendix B's rotation -15 case of Givengo step 10, and another path through the same cells.
  const std::string appendix_b =
      "(rotation -15) (opponent-constellation (5 -1)) (action-sequence (dribble-ball-rel A "
      "2.25 -0.75 2.25 -2.25 3.75 -2.25 3.75 -3.75 5.25 -3.75 5.25 -6.75) (pass-ball A B))";
  const std::string other =
      "(rotation -15) (opponent-constellation (5 -1)) (action-sequence (dribble-ball-rel A "
      "2.0 -1.2 4.0 -2.0 4.4 -4.4 5.9 -7.4) (pass-ball A B))";
  Plan a = WithCases(Case(appendix_b, 8, 12));
  Plan b = WithCases(Case(other, 1, 2));
  absl::StatusOr<Plan> plain = Merge({&a, &b});
  ASSERT_THAT(plain, IsOk());
  EXPECT_EQ(plain->steps[0].cases.size(), 2u);

  absl::StatusOr<Plan> m = MergePlans({&a, &b}, {}, {.generalize_grid = 3});
  ASSERT_THAT(m, IsOk());
  ASSERT_EQ(m->steps[0].cases.size(), 1u);
  EXPECT_EQ(m->steps[0].cases[0].success, 9);
  EXPECT_EQ(m->steps[0].cases[0].failure, 14);
  // The merged case is a member, the one with the smaller exact values (2.0 < 2.25), not a
  // cell centre; the order of the inputs does not matter.
  EXPECT_EQ(PrintPlan(*m), PrintPlan(WithCases(Case(other, 9, 14))));
  absl::StatusOr<Plan> swapped = MergePlans({&b, &a}, {}, {.generalize_grid = 3});
  ASSERT_THAT(swapped, IsOk());
  EXPECT_EQ(PrintPlan(*swapped), PrintPlan(*m));
}

TEST(GeneralizeTest, PointsInOtherCellsAndRegionsStayApart) {
  auto merged = [](const std::string& x, const std::string& y) {
    Plan a = WithCases(Case("(action-sequence " + x + ")"));
    Plan b = WithCases(Case("(action-sequence " + y + ")"));
    absl::StatusOr<Plan> m = MergePlans({&a, &b}, {}, {.generalize_grid = 1.5});
    EXPECT_THAT(m, IsOk());
    return m.ok() ? m->steps[0].cases.size() : 0u;
  };
  // 6.75 and 6.9 in [6, 7.5), 0.75 and 0.8 in [0, 1.5): one cell; 7.6 is in [7.5, 9).
  EXPECT_EQ(merged("(dribble-ball-rel A 6.75 0.75)", "(dribble-ball-rel A 6.9 0.8)"), 1u);
  EXPECT_EQ(merged("(dribble-ball-rel A 6.75 0.75)", "(dribble-ball-rel A 7.6 0.75)"), 2u);
  // -10.2 and -9.1 in [-10.5, -9), 3.1 and 4.4 in [3, 4.5).
  EXPECT_EQ(merged("(goto-position-abs A -10.2 3.1)", "(goto-position-abs A -9.1 4.4)"), 1u);
  // Type-identical only: a goto-position is not a dribble through the same cell.
  EXPECT_EQ(merged("(goto-position-rel A 0.2 0.2)", "(dribble-ball-rel A 0.2 0.2)"), 2u);
  // Regions are the step's own and compare at two decimals as in the plain merge.
  EXPECT_EQ(merged("(goto-area-rel A 8.71 -0.71 5.79 -4.78 9.86 -7.69 12.77 -3.62)",
                   "(goto-area-rel A 8.81 -0.71 5.79 -4.78 9.86 -7.69 12.77 -3.62)"),
            2u);
}

TEST(GeneralizeTest, AGridThatIsNegativeOrNotFiniteIsRefused) {
  Plan p = WithCases(Case("(action-sequence (dribble-ball-rel A 2.25 -0.75))"));
  for (double grid : {-1.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THAT(MergePlans({&p}, {}, {.generalize_grid = grid}),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         ::testing::HasSubstr("a generalization grid must be 0 (off) or a "
                                              "positive number of metres")));
  }
  EXPECT_THAT(MergePlans({&p}, {}, {.generalize_grid = 0}), IsOk());
}

}  // namespace
}  // namespace mural::plans
