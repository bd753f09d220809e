// LocateBall (§4.1): turn the body until the ball is in memory.
//
//   agenda.Push(std::make_unique<LocateBall>());
#ifndef MURAL_AGENT_SKILLS_LOCATE_BALL_H_
#define MURAL_AGENT_SKILLS_LOCATE_BALL_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Turn until the ball is in memory (with the body: a full turn in eight steps).
class LocateBall : public Skill {
 public:
  std::string name() const override { return "locate-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  int turns_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_LOCATE_BALL_H_
