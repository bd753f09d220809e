// TurnBall (§4.1): move the ball around the player with small kicks, keeping it kickable.
//
//   agenda.Push(std::make_unique<TurnBall>(/*direction=*/-kPi / 2));  // to the left
#ifndef MURAL_AGENT_SKILLS_TURN_BALL_H_
#define MURAL_AGENT_SKILLS_TURN_BALL_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Move the ball around the player to `direction` (radians relative to the body) with
// small kicks (at most 45 degrees a cycle), keeping it kickable; succeeds when it lies there,
// still.
class TurnBall : public Skill {
 public:
  explicit TurnBall(double direction, int timeout = 20)
      : direction_(direction), timeout_(timeout) {}
  std::string name() const override { return "turn-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  double direction_;
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_TURN_BALL_H_
