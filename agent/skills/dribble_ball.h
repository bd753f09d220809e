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
//
// Each kick aims the ball at the next waypoint so that it arrives there with `end_speed`
// (m/cycle). The dissertation gives no kick speed (§4.2.2 names only the waypoints): 0, the
// default, stops the ball at the waypoint, so by the ball's decay the last metres shrink by
// 6% a cycle however often the player re-kicks; a positive end speed keeps the ball rolling
// at the player's pace to the end. docs/agent.md has both readings measured.
class DribbleBall : public Skill {
 public:
  DribbleBall(std::vector<Vec2> waypoints, double tolerance = 1.5, int timeout = 200,
              double end_speed = 0)
      : waypoints_(std::move(waypoints)),
        tolerance_(tolerance),
        timeout_(timeout),
        end_speed_(end_speed) {}
  std::string name() const override { return "dribble-ball"; }
  Status Execute(const Context& ctx) override;

  // The first speed of a kick `distance` metres short of the waypoint: PassSpeed's, capped
  // at 1.2 m/cycle (a ball the player can follow at full speed).
  static double KickSpeed(double distance, double end_speed, const BodyParams& body);

 private:
  std::vector<Vec2> waypoints_;
  size_t next_ = 0;
  double tolerance_;
  int timeout_, cycles_ = 0;
  double end_speed_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_DRIBBLE_BALL_H_
