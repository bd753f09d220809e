#include "agent/skills/intercept_ball.h"

#include <algorithm>
#include <cmath>

#include "agent/skills/general_modules.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status InterceptBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  if (ctx.wm.BallKickable(ctx.body.kickable_area())) {
    TrapBall(ctx.wm, ctx.body, ctx.commands);
    return Status::kSucceeded;
  }
  const SelfState& me = ctx.wm.self();
  // The first point of the ball's path the player can reach in time (about 1 m/cycle
  // running, a cycle to turn, reaching into the kickable area).
  Vec2 target = BallAfter(*ball, 50, ctx.body.ball_decay);
  for (int k = 1; k <= 50; ++k) {
    const Vec2 p = BallAfter(*ball, k, ctx.body.ball_decay);
    const double run = std::max(0.0, (p - me.pos).norm() - 0.8 * ctx.body.kickable_area());
    const double turn = std::fabs(Normalize(AngleOf(p - me.pos) - me.body)) > Rad(20) ? 1 : 0;
    if (run / ctx.body.player_speed_max * 1.05 + turn <= k) {
      target = p;
      break;
    }
  }
  GoTowards(ctx.wm, ctx.body, target, 0.3, ctx.commands);
  return Status::kRunning;
}

}  // namespace mural::agent
