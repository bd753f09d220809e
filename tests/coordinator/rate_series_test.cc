#include "coordinator/rate_series.h"

#include <algorithm>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mural::coordinator {
namespace {

using Point = RateSeries::Point;
using ::testing::ElementsAre;

TEST(RateSeriesTest, KeepsEveryPointUntilFull) {
  RateSeries s(4);
  s.Add(1, 1);
  s.Add(2, 1);
  s.Add(2, 2);  // the same count again: its successes move, no new point
  s.Add(1, 0);  // back in time: ignored
  s.Add(4, 3);
  EXPECT_THAT(s.points(), ElementsAre(Point{1, 1}, Point{2, 2}, Point{4, 3}));
}

TEST(RateSeriesTest, StaysBoundedAndSpreadOverTheWholeRun) {
  RateSeries s(128);
  int successes = 0;
  for (int done = 1; done <= 10000; ++done) {
    successes += done % 3 == 0 ? 1 : 0;
    s.Add(done, successes);
    ASSERT_LE(s.points().size(), 128u) << done;
  }
  const std::vector<Point>& p = s.points();
  ASSERT_GE(p.size(), 32u);
  EXPECT_EQ(p.front(), (Point{1, 0}));
  EXPECT_EQ(p.back(), (Point{10000, 3333}));
  int widest = 0;
  for (size_t i = 1; i < p.size(); ++i) {
    ASSERT_GT(p[i].done, p[i - 1].done);
    widest = std::max(widest, p[i].done - p[i - 1].done);
  }
  // No stretch of the run is left without points: the widest gap is a few spacings.
  EXPECT_LE(widest, 10000 / 32);
}

TEST(RateSeriesTest, LargeStepsKeepTheirPoints) {
  // A chain whose results come a round of 50 at a time: every round is a point.
  RateSeries s(128);
  for (int round = 1; round <= 20; ++round) s.Add(50 * round, 10 * round);
  ASSERT_EQ(s.points().size(), 20u);
  EXPECT_EQ(s.points()[6], (Point{350, 70}));
}

}  // namespace
}  // namespace mural::coordinator
