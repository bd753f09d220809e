#include "agent/skills/guard_goal.h"

#include "agent/skills/general_modules.h"
#include "agent/skills/intercept_ball.h"
#include "agent/skills/locate_ball.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status GuardGoal::Execute(const Context& ctx) {
  if (--cycles_left_ < 0) return Status::kSucceeded;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  const SelfState& me = ctx.wm.self();
  if (!ball) {
    *ctx.push = std::make_unique<LocateBall>();
    return Status::kRunning;
  }
  if ((ball->pos - me.pos).norm() < 4) {
    *ctx.push = std::make_unique<InterceptBall>(30);
    return Status::kRunning;
  }
  const Vec2 to_ball = ball->pos - goal_;
  const Vec2 spot = goal_ + (to_ball.norm() > 1e-9 ? Vec2(to_ball.normalized()) : Vec2(1, 0)) * 2.0;
  if (!GoTowards(ctx.wm, ctx.body, spot, 0.5, ctx.commands)) {
    TurnToFace(ctx.wm, ctx.body, AngleOf(ball->pos - me.pos), Rad(10), ctx.commands);
  }
  return Status::kRunning;
}

}  // namespace mural::agent
