#include "agent/skills/pass_ball.h"

#include <algorithm>
#include <cmath>

#include "agent/skills/general_modules.h"
#include "agent/skills/intercept_ball.h"

namespace mural::agent {

Skill::Status PassBall::Execute(const Context& ctx) {
  if (++cycles_ > 60) return Status::kFailed;
  const bool kickable = ctx.wm.BallKickable(ctx.body.kickable_area());
  if (kicked_ && !kickable) return Status::kSucceeded;
  if (!kickable) {
    *ctx.push = std::make_unique<InterceptBall>(40);
    return Status::kRunning;
  }
  const Vec2 from = ctx.wm.ball()->pos;
  Vec2 to = target_ - from;
  // Free direction: an opponent near the lane gets less time (a faster ball) and a lane
  // bent away from it by up to 1.5 m at the receiver, who intercepts the ball anyway.
  double end_speed = end_speed_;
  const Vec2 dir = to.normalized();
  for (const PlayerEstimate* o : ctx.wm.Opponents()) {
    const Vec2 rel = o->pos - from;
    const double along = rel.dot(dir);
    const double side = dir.x() * rel.y() - dir.y() * rel.x();
    if (along <= 0 || along >= to.norm() || std::fabs(side) > 5) continue;
    end_speed = std::max(end_speed, 1.8);
    to += Vec2(-dir.y(), dir.x()) * (side > 0 ? -1.5 : 1.5);
  }
  const double speed = PassSpeed(to.norm(), end_speed, ctx.body);
  if (!KickTo(ctx.wm, ctx.body, to.normalized() * speed, ctx.commands)) return Status::kFailed;
  kicked_ = true;
  return Status::kRunning;
}

}  // namespace mural::agent
