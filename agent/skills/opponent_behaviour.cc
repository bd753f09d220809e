#include "agent/skills/opponent_behaviour.h"

#include "agent/skills/stand.h"
#include "agent/skills/watch_ball.h"

namespace mural::agent {

std::unique_ptr<Skill> OpponentBehaviour(bool application) {
  if (application) return std::make_unique<WatchBall>();
  return std::make_unique<Stand>();
}

}  // namespace mural::agent
