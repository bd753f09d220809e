#include "agent/skills/locate_ball.h"

#include "agent/skills/general_modules.h"

namespace mural::agent {

Skill::Status LocateBall::Execute(const Context& ctx) {
  if (ctx.wm.ball()) return Status::kSucceeded;
  if (++turns_ > 7) return Status::kFailed;
  ctx.commands->push_back(
      MakeCommand(protocol::PlayerCommand::Kind::kTurn,
                  60 * (1 + ctx.body.inertia_moment * ctx.wm.self().vel.norm())));
  return Status::kRunning;
}

}  // namespace mural::agent
