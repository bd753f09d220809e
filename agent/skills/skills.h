// The reactive action modules built so far, and the movement helpers they share.
//
// Movement (GoTowards): turn only when the target is off by more than the angle the
// remaining distance can tolerate (no needless small turns far from the target), else
// dash; turn moments account for inertia (moment = angle * (1 + inertia * speed)).
#ifndef MURAL_AGENT_SKILLS_SKILLS_H_
#define MURAL_AGENT_SKILLS_SKILLS_H_

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "agent/skills/skill.h"

namespace mural::agent {

// Appends one body command that moves the player toward `target`, stepping around a
// remembered player that blocks the way; false when it is already within `tolerance`.
bool GoTowards(const WorldModel& wm, const BodyParams& body, const Vec2& target, double tolerance,
               std::vector<protocol::PlayerCommand>* out, double dash_power = 100);

// Appends a turn_neck that points the neck at `point` (within the neck's +-90 degrees of
// the body), unless it is already within a degree.
void TurnNeckToward(const WorldModel& wm, const Vec2& point,
                    std::vector<protocol::PlayerCommand>* out);

// The kick (power, direction relative to body, degrees) that gives the ball `velocity`
// next cycle, given its current state; nullopt when the ball is not kickable. The power
// is capped at max_power: `*achieved` tells whether the full velocity is reachable.
struct KickPlan {
  double power = 0, direction = 0;
  bool full = true;
};
std::optional<KickPlan> PlanKick(const WorldModel& wm, const BodyParams& body,
                                 const Vec2& velocity);

// The first ball speed for a pass of `distance` metres that arrives with `end_speed`
// (ball decay d: the ball covers (v0 - v_end) / (1 - d) before slowing to v_end).
double PassSpeed(double distance, double end_speed, const BodyParams& body);

// GotoPosition: reach a point within `tolerance`.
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

// InterceptBall: predict the ball's path and run to the first point of it the player can
// reach in time; succeeds when the ball is kickable (and stops it), fails when the ball
// is lost from memory or after `timeout` cycles.
class InterceptBall : public Skill {
 public:
  explicit InterceptBall(int timeout = 100) : timeout_(timeout) {}
  std::string name() const override { return "intercept-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  int timeout_, cycles_ = 0;
};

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

// The default action (Algorithm 3.2, lines 6-8): watch the ball (turn the neck toward
// it, or sweep the neck when it is not in memory), intercept it when it comes this way,
// and trap a slow loose ball within 5 m. With a `look_at` point (where a teammate is
// expected) the neck turns there instead whenever the ball is at the feet or far away.
class WatchBall : public Skill {
 public:
  WatchBall() = default;
  explicit WatchBall(Vec2 look_at) : look_at_(look_at) {}
  std::string name() const override { return "watch-ball"; }
  Status Execute(const Context& ctx) override;

 private:
  std::optional<Vec2> look_at_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_SKILLS_H_
