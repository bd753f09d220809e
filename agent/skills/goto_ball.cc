#include "agent/skills/goto_ball.h"

#include "agent/skills/general_modules.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status GotoBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  const SelfState& me = ctx.wm.self();
  const double approach = approach_.value_or(AngleOf(ball->pos - me.pos));
  if (ctx.wm.BallKickable(ctx.body.kickable_area())) {
    const double to_ball = AngleOf(ball->pos - me.pos);
    if (!TurnToFace(ctx.wm, ctx.body, approach_ ? approach : to_ball, Rad(15), ctx.commands)) {
      return Status::kSucceeded;
    }
    return Status::kRunning;
  }
  // A point just behind the ball along the approach, so the player arrives facing it.
  const Vec2 behind = ball->pos + ball->vel - Polar(0.6, approach);
  GoTowards(ctx.wm, ctx.body, behind, 0.3, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
