// WatchBall: the agenda's default action (Algorithm 3.2, lines 6-8).
//
//   Agenda agenda(std::make_unique<WatchBall>());
#ifndef MURAL_AGENT_SKILLS_WATCH_BALL_H_
#define MURAL_AGENT_SKILLS_WATCH_BALL_H_

#include <memory>
#include <optional>
#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// The default action (Algorithm 3.2, lines 6-8): watch the ball (turn the neck toward
// it, or sweep the neck when it is not in memory), intercept it when it comes this way,
// and (a team player's choice, for a received pass that rolled on) trap a slow loose ball
// within 5 m. With a `look_at` point (where a teammate is expected) the neck turns there
// instead whenever the ball is at the feet or far away.
class WatchBall : public Skill {
 public:
  WatchBall() = default;
  explicit WatchBall(Vec2 look_at) : look_at_(look_at) {}
  // Only a ball approaching the player is intercepted, as §3.6 has the opponents do.
  static std::unique_ptr<WatchBall> ApproachingOnly() {
    auto w = std::make_unique<WatchBall>();
    w->trap_loose_ball_ = false;
    return w;
  }
  std::string name() const override { return "watch-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  std::optional<Vec2> look_at_;
  bool trap_loose_ball_ = true;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_WATCH_BALL_H_
