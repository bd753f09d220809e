// Self-localization from two seen landmarks: the two-circle triangulation of the MuRAL
// dissertation's Appendix D, including its tangent case (h = 0) and the collinear, noisy
// case where the circles do not quite meet (h is set to 0), and the symmetric case where
// neither intersection point is right and the two are averaged.
//
// Works in server coordinates (y down, angles clockwise), where a landmark's reported
// direction is its global angle minus the observer's gaze; Appendix D's conversions between
// the Cartesian and server conventions therefore cancel out.
//
//   Triangulation t = *Triangulate({A, rA, dirA}, {B, rB, dirB});
//   t.position, t.gaze  // gaze = body + neck, radians
#ifndef MURAL_AGENT_WORLD_LOCALIZATION_H_
#define MURAL_AGENT_WORLD_LOCALIZATION_H_

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace mural::agent {

struct LandmarkSighting {
  Eigen::Vector2d global;  // where the landmark is (known)
  double distance = 0;     // reported distance
  double direction = 0;    // reported direction, radians, relative to the gaze
};

struct Triangulation {
  Eigen::Vector2d position{0, 0};
  double gaze = 0;  // radians, server convention, in (-pi, pi]
  enum class Case { kTwoPoints, kTangent, kSymmetric } which = Case::kTwoPoints;
};

// Errors: kInvalidArgument when the two landmarks coincide or the circles cannot meet
// (d > rA + rB: inconsistent data, Appendix D aborts there too).
absl::StatusOr<Triangulation> Triangulate(const LandmarkSighting& a, const LandmarkSighting& b);

// The signed difference b - a of two angles, in (-pi, pi].
double AngleDifference(double a, double b);

}  // namespace mural::agent

#endif  // MURAL_AGENT_WORLD_LOCALIZATION_H_
