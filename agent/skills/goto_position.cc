#include "agent/skills/goto_position.h"

#include "agent/skills/general_modules.h"

namespace mural::agent {

Skill::Status GotoPosition::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  return GoTowards(ctx.wm, ctx.body, target_, tolerance_, ctx.commands) ? Status::kRunning
                                                                        : Status::kSucceeded;
}

}  // namespace mural::agent
