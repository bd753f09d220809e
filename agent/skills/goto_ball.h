// GotoBall (§4.1): reach the ball from an approach direction, facing it.
//
//   agenda.Push(std::make_unique<GotoBall>(/*approach=*/0.0));  // from the west, facing east
#ifndef MURAL_AGENT_SKILLS_GOTO_BALL_H_
#define MURAL_AGENT_SKILLS_GOTO_BALL_H_

#include <optional>
#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// Reach the ball from `approach` (global radians: the direction the player should face
// when it gets there), e.g. from behind for a shot; succeeds when kickable and facing it.
class GotoBall : public Skill {
 public:
  explicit GotoBall(std::optional<double> approach = std::nullopt, int timeout = 100)
      : approach_(approach), timeout_(timeout) {}
  std::string name() const override { return "goto-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  std::optional<double> approach_;
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_GOTO_BALL_H_
