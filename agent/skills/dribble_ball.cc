#include "agent/skills/dribble_ball.h"

#include <algorithm>

#include "agent/skills/general_modules.h"

namespace mural::agent {

double DribbleBall::KickSpeed(double distance, double end_speed, const BodyParams& body) {
  return std::min(1.2, PassSpeed(distance, end_speed, body));
}

Skill::Status DribbleBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_ || waypoints_.empty()) return Status::kFailed;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  while (next_ + 1 < waypoints_.size() && (ball->pos - waypoints_[next_]).norm() < tolerance_) {
    ++next_;
  }
  const Vec2& wp = waypoints_[next_];
  const bool kickable = ctx.wm.BallKickable(ctx.body.kickable_area());
  const bool last = next_ + 1 == waypoints_.size();
  if (last && kickable && (ball->pos - wp).norm() < tolerance_) {
    TrapBall(ctx.wm, ctx.body, ctx.commands);
    return Status::kSucceeded;
  }
  if (kickable) {
    // A short kick ahead that the player can follow at full speed.
    const Vec2 to = wp - ball->pos;
    const double speed = KickSpeed(to.norm(), end_speed_, ctx.body);
    if (KickTo(ctx.wm, ctx.body, to.normalized() * speed, ctx.commands)) return Status::kRunning;
  }
  GoTowards(ctx.wm, ctx.body, BallAfter(*ball, 1, ctx.body.ball_decay), 0.5, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
