#include "agent/skills/follow_ball.h"

#include "agent/skills/general_modules.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status FollowBall::Execute(const Context& ctx) {
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  if (--cycles_left_ < 0) return Status::kSucceeded;
  const SelfState& me = ctx.wm.self();
  const Vec2 away = me.pos - ball->pos;
  const Vec2 spot =
      ball->pos + (away.norm() > 1e-9 ? Vec2(away.normalized()) : Vec2(-1, 0)) * distance_;
  if (!GoTowards(ctx.wm, ctx.body, spot, 0.8, ctx.commands)) {
    TurnToFace(ctx.wm, ctx.body, AngleOf(ball->pos - me.pos), Rad(10), ctx.commands);
  }
  return Status::kRunning;
}

}  // namespace mural::agent
