#include "agent/world/velocity.h"

#include <cmath>

namespace mural::agent {

Eigen::Vector2d RelativeVelocity(double distance, double global_direction, double dist_chg,
                                 double dir_chg_deg) {
  const double ex = std::cos(global_direction), ey = std::sin(global_direction);
  const double turn = dir_chg_deg * 3.14159265358979323846 / 180 * distance;
  return Eigen::Vector2d(dist_chg * ex - turn * ey, dist_chg * ey + turn * ex);  // E.8, E.9
}

}  // namespace mural::agent
