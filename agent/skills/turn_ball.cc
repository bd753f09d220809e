#include "agent/skills/turn_ball.h"

#include <algorithm>
#include <cmath>

#include "agent/skills/general_modules.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status TurnBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  if (!ctx.wm.BallKickable(ctx.body.kickable_area())) return Status::kFailed;
  const SelfState& me = ctx.wm.self();
  const Estimate& ball = *ctx.wm.ball();
  const double where = Normalize(AngleOf(ball.pos - me.pos) - me.body);
  if (std::fabs(Normalize(where - direction_)) < Rad(15) && ball.vel.norm() < 0.1) {
    return Status::kSucceeded;
  }
  // Place the ball 0.6 m out in the wanted direction next cycle, at most a quarter turn at
  // a time so it never leaves the kickable area.
  const double step = std::clamp(Normalize(direction_ - where), Rad(-45), Rad(45));
  const Vec2 spot = me.pos + me.vel + Polar(0.55, me.body + where + step);
  // The ball moves by its velocity after the kick, then slows: aim for a velocity that
  // lands it on the spot (and it stops nearly there).
  KickTo(ctx.wm, ctx.body, spot - ball.pos, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
