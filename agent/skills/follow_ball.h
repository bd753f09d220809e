// FollowBall (§4.1): keep a distance from the ball for a while, facing it.
//
//   agenda.Push(std::make_unique<FollowBall>(/*distance=*/3.0, /*cycles=*/50));
#ifndef MURAL_AGENT_SKILLS_FOLLOW_BALL_H_
#define MURAL_AGENT_SKILLS_FOLLOW_BALL_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Stay `distance` metres from the ball for `cycles` cycles (then succeed); fails when the
// ball is lost.
class FollowBall : public Skill {
 public:
  FollowBall(double distance = 3.0, int cycles = 50) : distance_(distance), cycles_left_(cycles) {}
  std::string name() const override { return "follow-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  double distance_;
  int cycles_left_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_FOLLOW_BALL_H_
