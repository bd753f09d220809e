#include "agent/world/localization.h"

#include <cmath>

#include "agent/world/angles.h"

namespace mural::agent {
namespace {

// Appendix D's symmetricalAngleMargin: how close the two candidates' angle disagreements
// must be for the pair to count as the symmetric (noisy tangent) case.
constexpr double kSymmetricMargin = 0.5 * kPi / 180;

double AngleTo(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  return std::atan2(to.y() - from.y(), to.x() - from.x());
}

}  // namespace

double AngleDifference(double a, double b) { return Normalize(b - a); }

absl::StatusOr<Triangulation> Triangulate(const LandmarkSighting& A, const LandmarkSighting& B) {
  const Eigen::Vector2d ab = B.global - A.global;
  const double d = ab.norm();
  if (d < 1e-9) return absl::InvalidArgumentError("the two landmarks coincide");
  const double ra = A.distance, rb = B.distance;
  if (d - (ra + rb) > 0) {
    return absl::InvalidArgumentError("the circles around the two landmarks do not meet");
  }
  // D.8 and D.10; noise can make h imaginary (one circle inside the other): h = 0 then.
  const double a = (ra * ra - rb * rb + d * d) / (2 * d);
  const double h2 = ra * ra - a * a;
  const double h = h2 > 0 ? std::sqrt(h2) : 0.0;
  const Eigen::Vector2d m = A.global + a * ab / d;
  const Eigen::Vector2d offset(h * ab.y() / d, -h * ab.x() / d);
  const Eigen::Vector2d i0 = m + offset, i1 = m - offset;

  // Candidate gazes from each intersection point and each landmark.
  const double g0a = Normalize(AngleTo(i0, A.global) - A.direction);
  const double g0b = Normalize(AngleTo(i0, B.global) - B.direction);
  const double g1a = Normalize(AngleTo(i1, A.global) - A.direction);
  const double g1b = Normalize(AngleTo(i1, B.global) - B.direction);
  const double diff0 = AngleDifference(g0a, g0b);
  const double diff1 = AngleDifference(g1a, g1b);

  Triangulation t;
  if (h == 0) {
    t.position = m;
    t.gaze = Normalize(g0a + diff0 / 2);
    t.which = Triangulation::Case::kTangent;
  } else if (std::fabs(std::fabs(diff0) - std::fabs(diff1)) < kSymmetricMargin) {
    // Both points explain the sightings equally badly: take the middle of both.
    t.position = (i0 + i1) / 2;
    const double angle_a = g0a + diff0 / 2;
    const double angle_b = g1a + diff1 / 2;
    t.gaze = Normalize(angle_a + AngleDifference(angle_a, angle_b) / 2);
    t.which = Triangulation::Case::kSymmetric;
  } else if (std::fabs(diff0) < std::fabs(diff1)) {
    t.position = i0;
    t.gaze = Normalize(g0a + diff0 / 2);
  } else {
    t.position = i1;
    t.gaze = Normalize(g1a + diff1 / 2);
  }
  return t;
}

}  // namespace mural::agent
