// Angles and vectors in server coordinates (y down, angles clockwise positive, radians),
// shared by the world model, skills and learning.
#ifndef MURAL_AGENT_WORLD_ANGLES_H_
#define MURAL_AGENT_WORLD_ANGLES_H_

#include <cmath>

#include "Eigen/Core"

namespace mural::agent {

inline constexpr double kPi = 3.14159265358979323846;

inline double Rad(double deg) { return deg * kPi / 180.0; }
inline double Deg(double rad) { return rad * 180.0 / kPi; }
// Into (-pi, pi].
inline double Normalize(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}
inline double AngleOf(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }
inline Eigen::Vector2d Polar(double r, double theta) {
  return Eigen::Vector2d(r * std::cos(theta), r * std::sin(theta));
}

}  // namespace mural::agent

#endif  // MURAL_AGENT_WORLD_ANGLES_H_
