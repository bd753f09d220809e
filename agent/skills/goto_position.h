// GotoPosition (§4.1): reach a point within a tolerance, stepping around a remembered player
// in the way (general_modules.h's GoTowards).
//
//   agenda.Push(std::make_unique<GotoPosition>(Vec2(0, 3), /*tolerance=*/0.7));
#ifndef MURAL_AGENT_SKILLS_GOTO_POSITION_H_
#define MURAL_AGENT_SKILLS_GOTO_POSITION_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// GotoPosition: reach a point within `tolerance`; fails after `timeout` cycles.
class GotoPosition : public Skill {
 public:
  GotoPosition(Vec2 target, double tolerance = 1.0, int timeout = 100)
      : target_(target), tolerance_(tolerance), timeout_(timeout) {}
  std::string name() const override { return "goto-position"; }
  Status Execute(const Context& ctx) override;

 private:
  Vec2 target_;
  double tolerance_;
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_GOTO_POSITION_H_
