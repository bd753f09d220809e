// The statistics of Chapter 5 against numbers checkable by hand and printed in the
// dissertation.
#include "experiment/statistics.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::experiment {
namespace {

using ::mural::testing::StatusIs;

TEST(StatisticsTest, MeanAndSampleStdDev) {
  EXPECT_DOUBLE_EQ(Mean({2, 4, 4, 4, 5, 5, 7, 9}), 5.0);
  // Sum of squared deviations 32 over n - 1 = 7.
  EXPECT_DOUBLE_EQ(SampleStdDev({2, 4, 4, 4, 5, 5, 7, 9}), std::sqrt(32.0 / 7));
  EXPECT_EQ(SampleStdDev({3}), 0);
}

TEST(StatisticsTest, PairedTTestTextbook) {
  // Differences 1, 2, 3, 4, 5: mean 3, sd sqrt(2.5), t = 3 / (sqrt(2.5) / sqrt(5)) = 4.2426;
  // two-sided p with 4 degrees of freedom: 0.01324 (t tables: t_0.01,4 = 3.747, t_0.005,4 =
  // 4.604, so 0.01 < p < 0.02).
  absl::StatusOr<TTest> t = PairedTTest({2, 4, 6, 8, 10}, {1, 2, 3, 4, 5});
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->n, 5);
  EXPECT_EQ(t->df, 4);
  EXPECT_NEAR(t->t, 4.242641, 1e-6);
  EXPECT_NEAR(t->p, 0.013236, 1e-5);
  // Symmetric: the other way round flips the sign and keeps p.
  absl::StatusOr<TTest> back = PairedTTest({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  EXPECT_NEAR(back->t, -t->t, 1e-12);
  EXPECT_NEAR(back->p, t->p, 1e-12);
}

TEST(StatisticsTest, Table58FromTheRatesOfTable56) {
  // Centerpass, Table 5.6 (RL, Retrieval, Search for 1..5 opponents); Table 5.8 prints
  // t = 5.21 (RL vs Search) and 5.37 (Retrieval vs Search); for RL vs Retrieval it prints
  // 1.974, from unrounded rates, where the printed rates give 1.92.
  const std::vector<double> rl = {0.671, 0.517, 0.395, 0.286, 0.221};
  const std::vector<double> retrieval = {0.626, 0.509, 0.347, 0.289, 0.216};
  const std::vector<double> search = {0.042, 0.043, 0.018, 0.013, 0.018};
  EXPECT_NEAR(PairedTTest(rl, search)->t, 5.21, 0.01);
  EXPECT_NEAR(PairedTTest(retrieval, search)->t, 5.37, 0.005);
  EXPECT_NEAR(PairedTTest(rl, retrieval)->t, 1.92, 0.005);
  EXPECT_LT(PairedTTest(rl, search)->p, 0.01);     // "99% confidence"
  EXPECT_GT(PairedTTest(rl, retrieval)->p, 0.05);  // not significant at 95%
  EXPECT_LT(PairedTTest(rl, retrieval)->p, 0.15);  // "still an 85% confidence"
}

TEST(StatisticsTest, DegenerateAndBadInput) {
  // Every pair equal: no difference at all.
  absl::StatusOr<TTest> same = PairedTTest({1, 0, 1}, {1, 0, 1});
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->t, 0);
  EXPECT_EQ(same->p, 1);
  // The same non-zero difference everywhere: infinitely sure.
  absl::StatusOr<TTest> shift = PairedTTest({1, 1, 1}, {0, 0, 0});
  ASSERT_TRUE(shift.ok());
  EXPECT_TRUE(std::isinf(shift->t) && shift->t > 0);
  EXPECT_EQ(shift->p, 0);
  EXPECT_THAT(PairedTTest({1, 2}, {1}), StatusIs(absl::StatusCode::kInvalidArgument,
                                                 "paired samples differ in length: 2 and 1"));
  EXPECT_THAT(PairedTTest({1}, {1}), StatusIs(absl::StatusCode::kInvalidArgument,
                                              "a paired t-test needs at least two pairs"));
}

}  // namespace
}  // namespace mural::experiment
