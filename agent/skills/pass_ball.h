// PassBall (§4.1): kick the ball to a point so that it arrives with a chosen end speed; an
// opponent near the lane gets a faster ball on a lane bent away from it.
//
//   agenda.Push(std::make_unique<PassBall>(teammate_pos));
#ifndef MURAL_AGENT_SKILLS_PASS_BALL_H_
#define MURAL_AGENT_SKILLS_PASS_BALL_H_

#include <array>
#include <memory>
#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// PassBall: kick the ball to a point (a teammate's position) so that it arrives at
// `end_speed`; succeeds once the ball has left the kickable area toward the target.
class PassBall : public Skill {
 public:
  explicit PassBall(Vec2 target, double end_speed = 0.8) : target_(target), end_speed_(end_speed) {}
  // pass-ball-to-area: to the centre of a quadrilateral area, with the speed that lets
  // the ball roll out there (end speed 0: it covers v0 / (1 - decay) in all).
  static std::unique_ptr<PassBall> ToArea(const std::array<Vec2, 4>& corners) {
    return std::make_unique<PassBall>((corners[0] + corners[1] + corners[2] + corners[3]) / 4, 0.0);
  }
  std::string name() const override { return "pass-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  Vec2 target_;
  double end_speed_;
  bool kicked_ = false;
  int cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_PASS_BALL_H_
