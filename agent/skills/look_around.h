// LookAround: a plan agent's neck sweep while it waits (before kick-off, before its first
// match).
//
//   agenda.Push(std::make_unique<LookAround>());  // runs until popped
#ifndef MURAL_AGENT_SKILLS_LOOK_AROUND_H_
#define MURAL_AGENT_SKILLS_LOOK_AROUND_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Sweep the neck over -60, 0 and +60 degrees, two cycles at each (a see comes every 1.5
// cycles), running until popped: with the 90-degree view cone every direction within 105
// degrees of the body is seen every six cycles, teammates at the cone's edges included.
class LookAround : public Skill {
 public:
  std::string name() const override { return "look-around"; }
  Status Execute(const Context& ctx) override;

 private:
  int cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_LOOK_AROUND_H_
