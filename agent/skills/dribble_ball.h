// DribbleBall (§4.1): take the ball through waypoints with short kicks and chases.
//
//   agenda.Push(std::make_unique<DribbleBall>(std::vector<Vec2>{goal}, /*tolerance=*/1.5));
#ifndef MURAL_AGENT_SKILLS_DRIBBLE_BALL_H_
#define MURAL_AGENT_SKILLS_DRIBBLE_BALL_H_

#include <string>
#include <vector>

#include "agent/skills/skill.h"

namespace mural::agent {

// DribbleBall: take the ball through waypoints with short kicks and chases; succeeds
// when the ball is kickable within `tolerance` of the last waypoint.
class DribbleBall : public Skill {
 public:
  DribbleBall(std::vector<Vec2> waypoints, double tolerance = 1.5, int timeout = 200)
      : waypoints_(std::move(waypoints)), tolerance_(tolerance), timeout_(timeout) {}
  std::string name() const override { return "dribble-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  std::vector<Vec2> waypoints_;
  size_t next_ = 0;
  double tolerance_;
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_DRIBBLE_BALL_H_
