#include "agent/world/velocity.h"

#include <cmath>

#include "gtest/gtest.h"

namespace mural::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The server's change values for a relative velocity v seen at distance a in direction
// theta (E.1, E.2), then E.8/E.9 must give v back.
void RoundTrip(double vx, double vy, double a, double theta) {
  const double ex = std::cos(theta), ey = std::sin(theta);
  const double dist_chg = vx * ex + vy * ey;                      // E.1
  const double dir_chg = (-(vx * ey) + vy * ex) / a * 180 / kPi;  // E.2
  const Eigen::Vector2d v = RelativeVelocity(a, theta, dist_chg, dir_chg);
  EXPECT_NEAR(v.x(), vx, 1e-12);
  EXPECT_NEAR(v.y(), vy, 1e-12);
}

TEST(VelocityTest, InvertsTheServerFormulas) {
  RoundTrip(1.0, 0.0, 10, 0);           // moving away along the line of sight
  RoundTrip(0.0, 0.5, 10, 0);           // crossing
  RoundTrip(-0.3, 0.7, 23.4, 2.1);      // anything
  RoundTrip(1.2, -2.5, 4.0, -kPi / 2);  // straight "up" the field
}

TEST(VelocityTest, HandComputedExample) {
  // Ball 10 m straight ahead (theta 0), dist_chg -0.5, dir_chg +2 degrees:
  // v_x = -0.5 * 1 - 2 * pi/180 * 10 * 0 = -0.5; v_y = -0.5 * 0 + 2 * pi/180 * 10 = 0.349.
  const Eigen::Vector2d v = RelativeVelocity(10, 0, -0.5, 2);
  EXPECT_NEAR(v.x(), -0.5, 1e-12);
  EXPECT_NEAR(v.y(), 0.3490658503988659, 1e-12);
}

}  // namespace
}  // namespace mural::agent
