// GotoArea (§4.1): reach a quadrilateral area (a plan's goto-area region).
//
//   agenda.Push(std::make_unique<GotoArea>(std::array<Vec2, 4>{a, b, c, d}));
#ifndef MURAL_AGENT_SKILLS_GOTO_AREA_H_
#define MURAL_AGENT_SKILLS_GOTO_AREA_H_

#include <array>
#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Reach a quadrilateral area (four corners, any order around it).
class GotoArea : public Skill {
 public:
  explicit GotoArea(std::array<Vec2, 4> corners, int timeout = 100)
      : corners_(corners), timeout_(timeout) {}
  std::string name() const override { return "goto-area"; }
  Status Execute(const Context& ctx) override;
  static bool Inside(const std::array<Vec2, 4>& corners, const Vec2& p);

 private:
  std::array<Vec2, 4> corners_;
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_GOTO_AREA_H_
