#include "agent/skills/opponent_behaviour.h"

#include "agent/skills/stand.h"
#include "agent/skills/watch_ball.h"

namespace mural::agent {

std::unique_ptr<Skill> OpponentBehaviour(bool application) {
  // §3.6: "If the opponents detect the ball is approaching towards them, they attempt to
  // intercept the ball by moving and blocking the ball. Otherwise, they monitor the
  // environment." A slow ball that is not coming at them (a dribble's end) is watched.
  if (application) return WatchBall::ApproachingOnly();
  return std::make_unique<Stand>();
}

}  // namespace mural::agent
