#include "agent/skills/goto_area.h"

#include "agent/skills/general_modules.h"

namespace mural::agent {

bool GotoArea::Inside(const std::array<Vec2, 4>& c, const Vec2& p) {
  // Convex quadrilateral: p is on the same side of every edge.
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec2 e = c[(i + 1) % 4] - c[i], q = p - c[i];
    const double cross = e.x() * q.y() - e.y() * q.x();
    const int s = cross > 1e-12 ? 1 : (cross < -1e-12 ? -1 : 0);
    if (s == 0) continue;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

Skill::Status GotoArea::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  if (Inside(corners_, ctx.wm.self().pos)) return Status::kSucceeded;
  const Vec2 centre = (corners_[0] + corners_[1] + corners_[2] + corners_[3]) / 4;
  GoTowards(ctx.wm, ctx.body, centre, 0.3, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
