// The geometry of plan matching (§3.3.6, §4.2, DESIGN §3): the rotations an agent tries,
// and the plans' coordinate frames.
//
// * `*-rel` coordinates are in the role's frame: origin at the agent, x along its
//   (rotated) view direction, y 90 degrees from x in the server's rotational sense.
// * `*-abs` coordinates have the origin at the corner of the own goal line:
//   abs = server + (52.5, 34).
// * Regions are quadrilaterals given by four corners, or (in -abs form) x y width height.
//
//   for (double r : RotationCandidates(80, 15)) ...   // 0, 15, 30, -15, -30
//   Vec2 g = RelToGlobal({9.43, -3.33}, agent_pos, Deg2Rad(56.31));
#ifndef MURAL_AGENT_LEARNING_GEOMETRY_H_
#define MURAL_AGENT_LEARNING_GEOMETRY_H_

#include <array>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "plans/model.h"

namespace mural::agent {

using Vec2 = Eigen::Vector2d;
using Quad = std::array<Vec2, 4>;

// The rotations (degrees) to try, in order (Fig. 4.5): 0, then +inc, +2 inc, ... and
// -inc, -2 inc, ... as long as they stay within half of `max_rotation` on each side:
// max 80, step 15 gives 0, 15, 30, -15, -30 (45 would leave the 40-degree half).
std::vector<double> RotationCandidates(double max_rotation, double increment);

// A point of the role's frame in global (server) coordinates; `frame_angle` is the view
// direction plus the rotation being tried, radians.
Vec2 RelToGlobal(const Vec2& rel, const Vec2& origin, double frame_angle);
Vec2 GlobalToRel(const Vec2& global, const Vec2& origin, double frame_angle);
inline Vec2 AbsToGlobal(const Vec2& abs) { return abs - Vec2(52.5, 34); }
inline Vec2 GlobalToAbs(const Vec2& g) { return g + Vec2(52.5, 34); }

// The region of an in-rectangle-* / goto-area-* argument list (after the role): 8
// numbers are four corners, 4 numbers are x y width height. Errors for other counts.
absl::StatusOr<Quad> RegionFromArgs(const std::vector<plans::Arg>& args, size_t first);

Vec2 Centre(const Quad& q);
// Inside or on the boundary of the convex quadrilateral.
bool Inside(const Quad& q, const Vec2& p);
Quad Transform(const Quad& rel, const Vec2& origin, double frame_angle);

}  // namespace mural::agent

#endif  // MURAL_AGENT_LEARNING_GEOMETRY_H_
