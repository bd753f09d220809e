#include "agent/skills/scan_field.h"

#include <cmath>

#include "agent/skills/general_modules.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status ScanField::Execute(const Context& ctx) {
  if (use_body_) {
    if (step_++ >= 6) return Status::kSucceeded;
    ctx.commands->push_back(
        MakeCommand(protocol::PlayerCommand::Kind::kTurn,
                    60 * (1 + ctx.body.inertia_moment * ctx.wm.self().vel.norm())));
    return Status::kRunning;
  }
  // Neck: to -90, then +90 in two steps of 90, then back to the front.
  static constexpr double kTargets[] = {-90, 0, 90, 0};
  if (step_ >= 4) return Status::kSucceeded;
  const double turn = kTargets[step_++] - Deg(ctx.wm.self().neck);
  if (std::fabs(turn) >= 1) {
    ctx.commands->push_back(MakeCommand(protocol::PlayerCommand::Kind::kTurnNeck, turn));
  }
  return Status::kRunning;
}

}  // namespace mural::agent
