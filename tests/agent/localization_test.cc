#include "agent/world/localization.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::agent {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;

constexpr double kPi = 3.14159265358979323846;
double Rad(double d) { return d * kPi / 180; }

// A sighting as an observer at `me` with gaze `gaze` (radians) would report it, exactly.
LandmarkSighting Sight(const Eigen::Vector2d& me, double gaze, const Eigen::Vector2d& flag) {
  const Eigen::Vector2d d = flag - me;
  return {flag, d.norm(), std::remainder(std::atan2(d.y(), d.x()) - gaze, 2 * kPi)};
}

TEST(TriangulateTest, GeneralCasePicksTheRightIntersection) {
  const Eigen::Vector2d me(-10, 5), a(0, -34), b(52.5, 7.01);
  const double gaze = Rad(30);
  absl::StatusOr<Triangulation> t = Triangulate(Sight(me, gaze, a), Sight(me, gaze, b));
  ASSERT_THAT(t, IsOk());
  EXPECT_EQ(t->which, Triangulation::Case::kTwoPoints);
  EXPECT_NEAR(t->position.x(), -10, 1e-9);
  EXPECT_NEAR(t->position.y(), 5, 1e-9);
  EXPECT_NEAR(t->gaze, gaze, 1e-9);
  // The mirror point (the other intersection) is never chosen, whichever flag comes first.
  absl::StatusOr<Triangulation> swapped = Triangulate(Sight(me, gaze, b), Sight(me, gaze, a));
  ASSERT_TRUE(swapped.ok());
  EXPECT_NEAR(swapped->position.x(), -10, 1e-9);
  EXPECT_NEAR(swapped->gaze, gaze, 1e-9);
}

// Appendix D, Figure D.3: O at (0,0), A at (10,2), B at (15,3), t_A = t_B = 0, and r_A
// reported as sqrt(100) instead of sqrt(104). Then a = (100 - 234 + 26) / (2 sqrt 26)
// = -10.59, h^2 = 100 - 112.15 < 0, so h = 0 and the point is M = A + a (B - A) / d.
TEST(TriangulateTest, AppendixDCollinearNoisyCase) {
  const LandmarkSighting a{{10, 2}, std::sqrt(100.0), 0};
  const LandmarkSighting b{{15, 3}, std::sqrt(234.0), 0};
  absl::StatusOr<Triangulation> t = Triangulate(a, b);
  ASSERT_THAT(t, IsOk());
  EXPECT_EQ(t->which, Triangulation::Case::kTangent);
  const double d = std::sqrt(26.0);
  const double aa = (100.0 - 234.0 + 26.0) / (2 * d);
  EXPECT_NEAR(aa, -10.59, 0.005);                       // the appendix's number
  EXPECT_NEAR(t->position.x(), 10 + aa * 5 / d, 1e-9);  // -0.385
  EXPECT_NEAR(t->position.y(), 2 + aa * 1 / d, 1e-9);   // -0.077
  EXPECT_NEAR(t->position.norm(), 0.39, 0.01);          // 0.39 m from the truth
  // Both flags straight ahead: gaze along A - M, about atan2(2, 10) = 11.3 degrees.
  EXPECT_NEAR(t->gaze * 180 / kPi, 11.31, 0.05);
}

// Without noise the same constellation is a true tangent: r_A = sqrt(104), h = 0, O exact.
TEST(TriangulateTest, TangentCaseWithoutNoise) {
  const LandmarkSighting a{{10, 2}, std::sqrt(104.0), 0};
  const LandmarkSighting b{{15, 3}, std::sqrt(234.0), 0};
  absl::StatusOr<Triangulation> t = Triangulate(a, b);
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR(t->position.x(), 0, 1e-6);
  EXPECT_NEAR(t->position.y(), 0, 1e-6);
}

TEST(TriangulateTest, CirclesThatCannotMeetAreAnError) {
  const LandmarkSighting a{{0, 0}, 2, 0}, b{{10, 0}, 3, 0};  // d = 10 > 2 + 3
  EXPECT_THAT(Triangulate(a, b), StatusIs(absl::StatusCode::kInvalidArgument,
                                          "the circles around the two landmarks do not meet"));
  EXPECT_THAT(Triangulate(a, a),
              StatusIs(absl::StatusCode::kInvalidArgument, "the two landmarks coincide"));
}

TEST(TriangulateTest, QuantisedDistancesStayClose) {
  // Distances rounded to 0.1 and directions to a degree, as the server reports them.
  const Eigen::Vector2d me(20, -12), a(36, -20.16), b(52.5, 0);
  const double gaze = Rad(-10);
  LandmarkSighting sa = Sight(me, gaze, a), sb = Sight(me, gaze, b);
  sa.distance = std::round(sa.distance * 10) / 10;
  sb.distance = std::round(sb.distance * 10) / 10;
  sa.direction = Rad(std::round(sa.direction * 180 / kPi));
  sb.direction = Rad(std::round(sb.direction * 180 / kPi));
  absl::StatusOr<Triangulation> t = Triangulate(sa, sb);
  ASSERT_TRUE(t.ok());
  EXPECT_LT((t->position - me).norm(), 0.3);
  EXPECT_LT(std::fabs(AngleDifference(t->gaze, gaze)), Rad(1));
}

TEST(AngleDifferenceTest, SignedShortestWay) {
  // Appendix D's examples, in degrees: from 345 to 15 is +30, from 15 to 345 is -30.
  EXPECT_NEAR(AngleDifference(Rad(345), Rad(15)) * 180 / kPi, 30, 1e-9);
  EXPECT_NEAR(AngleDifference(Rad(15), Rad(345)) * 180 / kPi, -30, 1e-9);
}

}  // namespace
}  // namespace mural::agent
