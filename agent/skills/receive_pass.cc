#include "agent/skills/receive_pass.h"

#include "agent/skills/general_modules.h"
#include "agent/skills/intercept_ball.h"

namespace mural::agent {

Skill::Status ReceivePass::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  if (ctx.wm.BallKickable(ctx.body.kickable_area())) return Status::kSucceeded;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  const SelfState& me = ctx.wm.self();
  if (ball && ball->vel.norm() > 0.3 && ball->vel.dot(me.pos - ball->pos) > 0) {
    *ctx.push = std::make_unique<InterceptBall>(60);
    return Status::kRunning;
  }
  if (ball) TurnNeckToward(ctx.wm, ball->pos, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
