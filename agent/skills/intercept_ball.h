// InterceptBall (§4.1): run to where the ball's free path can be met in time, and trap it.
//
//   agenda.Push(std::make_unique<InterceptBall>(/*timeout=*/60));
#ifndef MURAL_AGENT_SKILLS_INTERCEPT_BALL_H_
#define MURAL_AGENT_SKILLS_INTERCEPT_BALL_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// InterceptBall: predict the ball's path and run to the first point of it the player can
// reach in time; succeeds when the ball is kickable (and stops it), fails when the ball
// is lost from memory or after `timeout` cycles.
class InterceptBall : public Skill {
 public:
  explicit InterceptBall(int timeout = 100) : timeout_(timeout) {}
  std::string name() const override { return "intercept-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_INTERCEPT_BALL_H_
