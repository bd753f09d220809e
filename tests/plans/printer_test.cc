#include "plans/printer.h"

#include <string>

#include "gtest/gtest.h"
#include "plans/parser.h"

namespace mural::plans {
namespace {

const char* const kPlanFiles[] = {
    "plans/library/centerpass.mpl",    "plans/library/givengo.mpl",
    "plans/library/singlepass.mpl",    "plans/library/uefa_fourwaypass.mpl",
    "plans/library/interceptball.mpl", "tests/plans/testdata/givengo_trained_appendix_b.mpl",
};

class PrinterFixedPointTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PrinterFixedPointTest, PrintParseIsAFixedPoint) {
  absl::StatusOr<Plan> plan = ParsePlanFile(GetParam());
  ASSERT_TRUE(plan.ok()) << plan.status();
  const std::string once = PrintPlan(*plan);
  absl::StatusOr<Plan> again = ParsePlan(once, "printed.mpl");
  ASSERT_TRUE(again.ok()) << again.status() << "\n" << once;
  EXPECT_EQ(*again, *plan);
  EXPECT_EQ(PrintPlan(*again), once);
  EXPECT_EQ(PlanHash(*again), PlanHash(*plan));
}

INSTANTIATE_TEST_SUITE_P(Library, PrinterFixedPointTest, ::testing::ValuesIn(kPlanFiles));

TEST(PrinterTest, NumbersUseTheShortestExactForm) {
  EXPECT_EQ(FormatNumber(120), "120");
  EXPECT_EQ(FormatNumber(1.5), "1.5");
  EXPECT_EQ(FormatNumber(-69.4121), "-69.4121");
  EXPECT_EQ(FormatNumber(8.71123), "8.71123");
  EXPECT_EQ(FormatNumber(-0.0), "0");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.30000000000000004");  // exact, not rounded
  EXPECT_EQ(FormatNumber(1e21), "1e+21");
}

TEST(PrinterTest, CanonicalLayout) {
  absl::StatusOr<Plan> plan = ParsePlan(
      "(plan P (success 2) (failure 1) (rotation-limit 80 15) (step 1 "
      "(precondition (timeout 5) (role A -1 (has-ball A) (in-rectangle-rel A 1 2 3 4)) (role B 3))"
      "(postcondition (role A -1 (not has-ball A)) (role B 3 (true B)))"
      "(application-knowledge (case P A 1 (action-sequence (pass-ball A B)) "
      "(opponent-constellation (1 -2) (0 0)) (rotation 15.5)))))",
      "t.mpl");
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(PrintPlan(*plan), R"((plan P
  (success 2)
  (failure 1)
  (rotation-limit 80 15)
  (step 1
    (precondition
      (timeout 5)
      (role A -1
        (has-ball A)
        (in-rectangle-rel A 1 2 3 4)
      ) ;; end role A
      (role B 3)
    ) ;; end precondition
    (postcondition
      (timeout 0)
      (role A -1
        (not has-ball A)
      ) ;; end role A
      (role B 3
        (true B)
      ) ;; end role B
    ) ;; end postcondition
    (application-knowledge
      (case P A 1
        (gridunit 1.5)
        (success 0)
        (failure 0)
        (rotation 15.5)
        (opponent-constellation (1 -2) (0 0))
        (action-sequence
          (pass-ball A B)
        ) ;; end action-sequence
      ) ;; end case
    ) ;; end application-knowledge
  ) ;; end step 1
) ;; end plan P
)");
}

TEST(PrinterTest, HashIdentifiesContent) {
  absl::StatusOr<Plan> a = ParsePlanFile("plans/library/givengo.mpl");
  ASSERT_TRUE(a.ok());
  Plan b = *a;
  // Same content, different locations: same hash.
  b.steps[0].loc = {99, 99};
  EXPECT_EQ(PlanHash(*a), PlanHash(b));
  EXPECT_EQ(PlanHash(*a).rfind("sha256:", 0), 0u);
  EXPECT_EQ(PlanHash(*a).size(), 7u + 64u);
  b.steps[0].precondition.timeout += 1;
  EXPECT_NE(PlanHash(*a), PlanHash(b));
}

TEST(PrinterTest, HashOfAKnownText) {
  // sha256 of the canonical text, checkable with `mural plan fmt F | sha256sum`.
  absl::StatusOr<Plan> p = ParsePlan(
      "(plan P (step 1 (precondition (role A -1)) (postcondition (role A -1))))", "t.mpl");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(PrintPlan(*p),
            "(plan P\n  (step 1\n    (precondition\n      (timeout 0)\n      (role A -1)\n"
            "    ) ;; end precondition\n    (postcondition\n      (timeout 0)\n"
            "      (role A -1)\n    ) ;; end postcondition\n    (application-knowledge)\n"
            "  ) ;; end step 1\n) ;; end plan P\n");
  EXPECT_EQ(PlanHash(*p),
            "sha256:085a27d11791147bf33cc307243f1ffb0fd2a30c3a9b8a1727e0b2931ee95970");
}

}  // namespace
}  // namespace mural::plans
