#include "agent/skills/watch_ball.h"

#include <cmath>

#include "agent/skills/general_modules.h"
#include "agent/skills/intercept_ball.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status WatchBall::Execute(const Context& ctx) {
  const SelfState& me = ctx.wm.self();
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (ctx.wm.last_see_time() < 0) return Status::kRunning;  // nothing seen yet: look first
  if (!ball) {
    // Scan with the neck, keeping the body's heading: sweep from -90 to +90 degrees.
    const double next = me.neck + Rad(60) > Rad(90) ? Rad(-90) : me.neck + Rad(60);
    ctx.commands->push_back(
        MakeCommand(protocol::PlayerCommand::Kind::kTurnNeck, Deg(next - me.neck)));
    return Status::kRunning;
  }
  // Intercept a ball that will pass within reach.
  const Vec2 rel = me.pos - ball->pos;
  if (ball->vel.norm() > 0.3 && ball->vel.dot(rel) > 0) {
    const Vec2 dir = ball->vel.normalized();
    const double miss = std::fabs(dir.x() * rel.y() - dir.y() * rel.x());
    if (miss < 5) {
      *ctx.push = std::make_unique<InterceptBall>();
      return Status::kRunning;
    }
  }
  // A loose ball close by is ours to keep: go and trap it (a received pass that rolled on).
  if (trap_loose_ball_ && rel.norm() < 5 && rel.norm() > ctx.body.kickable_area() &&
      ball->vel.norm() <= 0.3 && ball->confidence > 0.5) {
    *ctx.push = std::make_unique<InterceptBall>(20);
    return Status::kRunning;
  }
  const bool ball_needs_eyes = rel.norm() < 5 && rel.norm() > ctx.body.kickable_area();
  TurnNeckToward(ctx.wm, look_at_ && !ball_needs_eyes ? *look_at_ : ball->pos, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
