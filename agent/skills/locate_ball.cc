#include "agent/skills/locate_ball.h"

#include "agent/skills/general_modules.h"

namespace mural::agent {

Skill::Status LocateBall::Execute(const Context& ctx) {
  if (ctx.wm.ball()) return Status::kSucceeded;
  // 45 degrees a cycle, half the normal view cone (visible_angle 90): a see comes every 1.5
  // cycles and shows the body the last step committed, so 60 a cycle swept 90 per see, the
  // cone's own width, and a ball at the seam was never seen. Eight turns make a full circle.
  if (++turns_ > 8) return Status::kFailed;
  ctx.commands->push_back(
      MakeCommand(protocol::PlayerCommand::Kind::kTurn,
                  45 * (1 + ctx.body.inertia_moment * ctx.wm.self().vel.norm())));
  return Status::kRunning;
}

}  // namespace mural::agent
