#include "plans/stats.h"

#include "gtest/gtest.h"
#include "plans/parser.h"

namespace mural::plans {
namespace {

TEST(StatsTest, AppendixBExcerpt) {
  absl::StatusOr<Plan> p = ParsePlanFile("tests/plans/testdata/givengo_trained_appendix_b.mpl");
  ASSERT_TRUE(p.ok()) << p.status();
  PlanStats s = ComputeStats(*p);
  EXPECT_EQ(s.plan, "Givengo");
  EXPECT_EQ(s.success, 685);
  EXPECT_EQ(s.failure, 381);
  EXPECT_EQ(s.cases, 12);
  ASSERT_EQ(s.rows.size(), 6u);  // steps 10, 20, 30 x roles A, B
  // Step 10, role A: successes 753 + 23 + 3 + 8 + 1 + 1, failures 8 + 15 + 9 + 12 + 2 + 0.
  EXPECT_EQ(s.rows[0].step, 10);
  EXPECT_EQ(s.rows[0].role, "A");
  EXPECT_EQ(s.rows[0].cases, 6);
  EXPECT_EQ(s.rows[0].success, 789);
  EXPECT_EQ(s.rows[0].failure, 46);
  EXPECT_EQ(s.rows[1].role, "B");
  EXPECT_EQ(s.rows[1].cases, 0);
  // Step 20, role A: 7 + 1 + 3 + 1 + 1 and 2 + 1 + 0 + 0 + 0.
  EXPECT_EQ(s.rows[2].step, 20);
  EXPECT_EQ(s.rows[2].cases, 5);
  EXPECT_EQ(s.rows[2].success, 13);
  EXPECT_EQ(s.rows[2].failure, 3);
  EXPECT_EQ(s.rows[4].step, 30);
  EXPECT_EQ(s.rows[4].success, 686);
  EXPECT_EQ(s.rows[4].failure, 381);

  EXPECT_EQ(FormatStatsTable(s).substr(0, 56),
            "Plan Givengo: 12 cases, plan success 685, failure 381\nSt");
}

TEST(StatsTest, GotoStepsHaveNoRows) {
  absl::StatusOr<Plan> p = ParsePlanFile("plans/library/interceptball.mpl");
  ASSERT_TRUE(p.ok());
  PlanStats s = ComputeStats(*p);
  ASSERT_EQ(s.rows.size(), 1u);
  EXPECT_EQ(s.rows[0].cases, 1);
}

}  // namespace
}  // namespace mural::plans
