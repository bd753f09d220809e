// Stand: do nothing, every cycle (the still opponents of training, §3.6).
//
//   arena.SetDefault(a, std::make_unique<Stand>());  // nobody runs after the ball
#ifndef MURAL_AGENT_SKILLS_STAND_H_
#define MURAL_AGENT_SKILLS_STAND_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Do nothing: the opponents of training (§3.6, Interceptball "still").
class Stand : public Skill {
 public:
  std::string name() const override { return "stand"; }
  Status Execute(const Context&) override { return Status::kRunning; }
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_STAND_H_
