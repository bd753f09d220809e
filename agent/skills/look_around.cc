#include "agent/skills/look_around.h"

#include <cmath>

#include "agent/skills/general_modules.h"
#include "agent/world/angles.h"

namespace mural::agent {

Skill::Status LookAround::Execute(const Context& ctx) {
  static constexpr double kTargets[] = {-60, 0, 60};
  const double turn = kTargets[(cycles_++ / 2) % 3] - Deg(ctx.wm.self().neck);
  if (std::fabs(turn) >= 1) {
    ctx.commands->push_back(MakeCommand(protocol::PlayerCommand::Kind::kTurnNeck, turn));
  }
  return Status::kRunning;
}

}  // namespace mural::agent
