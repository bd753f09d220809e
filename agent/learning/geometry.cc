#include "agent/learning/geometry.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "agent/skills/goto_area.h"

namespace mural::agent {

std::vector<double> RotationCandidates(double max_rotation, double increment) {
  std::vector<double> out = {0};
  if (increment <= 0 || max_rotation <= 0) return out;
  const double half = max_rotation / 2;
  for (double r = increment; r <= half + 1e-9; r += increment) out.push_back(r);
  const size_t positive = out.size();
  for (size_t i = 1; i < positive; ++i) out.push_back(-out[i]);
  return out;
}

Vec2 RelToGlobal(const Vec2& rel, const Vec2& origin, double frame_angle) {
  const double c = std::cos(frame_angle), s = std::sin(frame_angle);
  return origin + Vec2(c * rel.x() - s * rel.y(), s * rel.x() + c * rel.y());
}

Vec2 GlobalToRel(const Vec2& global, const Vec2& origin, double frame_angle) {
  const Vec2 d = global - origin;
  const double c = std::cos(frame_angle), s = std::sin(frame_angle);
  return Vec2(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}

absl::StatusOr<Quad> RegionFromArgs(const std::vector<plans::Arg>& args, size_t first) {
  const size_t n = args.size() - std::min(args.size(), first);
  std::vector<double> v;
  for (size_t i = first; i < args.size(); ++i) {
    if (!args[i].is_number()) return absl::InvalidArgumentError("a region needs numbers");
    v.push_back(args[i].number);
  }
  if (n == 8) return Quad{Vec2(v[0], v[1]), Vec2(v[2], v[3]), Vec2(v[4], v[5]), Vec2(v[6], v[7])};
  if (n == 4) {
    const double x = v[0], y = v[1], w = v[2], h = v[3];
    return Quad{Vec2(x, y), Vec2(x + w, y), Vec2(x + w, y + h), Vec2(x, y + h)};
  }
  return absl::InvalidArgumentError(absl::StrCat("a region has 4 or 8 numbers, not ", n));
}

Vec2 Centre(const Quad& q) { return (q[0] + q[1] + q[2] + q[3]) / 4; }

// One inside test for the plans' regions and the skill that goes to them.
bool Inside(const Quad& q, const Vec2& p) { return GotoArea::Inside(q, p); }

Quad Transform(const Quad& rel, const Vec2& origin, double frame_angle) {
  Quad out;
  for (int i = 0; i < 4; ++i) out[i] = RelToGlobal(rel[i], origin, frame_angle);
  return out;
}

}  // namespace mural::agent
