// GuardGoal (§4.1): stand between the ball and the own goal, intercepting a ball that comes
// close (pushes LocateBall or InterceptBall as contingencies).
//
//   agenda.Push(std::make_unique<GuardGoal>(Vec2(-52.5, 0)));  // the left goal
#ifndef MURAL_AGENT_SKILLS_GUARD_GOAL_H_
#define MURAL_AGENT_SKILLS_GUARD_GOAL_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Keep between the ball and the centre of the goal at `goal` (the own goal's centre), a
// little in front of the line; runs until `cycles` pass, intercepting a ball that comes
// close.
class GuardGoal : public Skill {
 public:
  GuardGoal(Vec2 goal, int cycles = 1000) : goal_(goal), cycles_left_(cycles) {}
  std::string name() const override { return "guard-goal"; }
  Status Execute(const Context& ctx) override;

 private:
  Vec2 goal_;
  int cycles_left_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_GUARD_GOAL_H_
