// Field geometry of the Soccer Server (facts sheet §1), known to server and clients alike: the 55
// landmarks (53 flags and two goals) in the order the server reports them, and the four boundary
// lines.
#ifndef MURAL_SIM_PROTOCOL_FIELD_H_
#define MURAL_SIM_PROTOCOL_FIELD_H_

#include <string>
#include <vector>

#include "Eigen/Core"

namespace mural::protocol {

inline constexpr double kPitchHalfLength = 52.5;
inline constexpr double kPitchHalfWidth = 34.0;

struct Landmark {
  std::string id;  // "c", "r t 10", ... (for a goal: "r" or "l")
  bool goal = false;
  Eigen::Vector2d pos;
};

// In see-message order: centre flags, corners, goals with their posts, penalty boxes, the
// top and bottom outer flags, then the right and left outer flags (order within a group as
// the real server sends them, e.g. `(f g r b) (g r) (f g r t)`).
const std::vector<Landmark>& Landmarks(double goal_width = 14.02);

struct Line {
  std::string id;  // "l", "r", "t", "b"
  Eigen::Vector2d a, b;
};
// In the order the server tests them: left, right, top, bottom.
const std::vector<Line>& Lines();

}  // namespace mural::protocol

#endif  // MURAL_SIM_PROTOCOL_FIELD_H_
