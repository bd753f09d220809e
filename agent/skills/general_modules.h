// The general-purpose modules of §4.1 that the reactive action modules share: movement with
// obstacle avoidance, turning the body and the neck, kick planning, the pass speed and the
// ball's free path, and the one way they all build a primitive command.
//
// Movement (GoTowards): turn only when the target is off by more than the angle the
// remaining distance can tolerate (no needless small turns far from the target), else
// dash; turn moments account for inertia (moment = angle * (1 + inertia * speed)).
//
//   std::vector<protocol::PlayerCommand> out;
//   if (!GoTowards(wm, body, target, 0.5, &out)) TurnNeckToward(wm, ball, &out);
#ifndef MURAL_AGENT_SKILLS_GENERAL_MODULES_H_
#define MURAL_AGENT_SKILLS_GENERAL_MODULES_H_

#include <optional>
#include <vector>

#include "agent/skills/skill.h"

namespace mural::agent {

// A primitive command with its first argument and, for a kick, its direction (a kick is
// the only command the skills send with a second argument).
protocol::PlayerCommand MakeCommand(protocol::PlayerCommand::Kind kind, double a, double b = 0);

// Appends one body command that moves the player toward `target`, stepping around a
// remembered player that blocks the way; false when it is already within `tolerance`.
bool GoTowards(const WorldModel& wm, const BodyParams& body, const Vec2& target, double tolerance,
               std::vector<protocol::PlayerCommand>* out, double dash_power = 100);

// Appends a turn that makes the body face `angle` (global radians); false when it already
// does within `tolerance`.
bool TurnToFace(const WorldModel& wm, const BodyParams& body, double angle, double tolerance,
                std::vector<protocol::PlayerCommand>* out);

// Appends a turn_neck that points the neck at `point` (within the neck's +-90 degrees of
// the body), unless it is already within a degree.
void TurnNeckToward(const WorldModel& wm, const Vec2& point,
                    std::vector<protocol::PlayerCommand>* out);

// The kick (power, direction relative to body, degrees) that gives the ball `velocity`
// next cycle, given its current state; nullopt when the ball is not kickable. The power
// is capped at max_power: `full` tells whether the whole velocity is reachable.
struct KickPlan {
  double power = 0, direction = 0;
  bool full = true;
};
std::optional<KickPlan> PlanKick(const WorldModel& wm, const BodyParams& body,
                                 const Vec2& velocity);

// Appends the kick PlanKick plans for `velocity`; false (nothing appended) when the ball is
// not kickable.
bool KickTo(const WorldModel& wm, const BodyParams& body, const Vec2& velocity,
            std::vector<protocol::PlayerCommand>* out);

// Traps a kickable ball that still rolls (faster than 0.1 m/cycle): a kick that cancels
// its velocity.
void TrapBall(const WorldModel& wm, const BodyParams& body,
              std::vector<protocol::PlayerCommand>* out);

// The first ball speed for a pass of `distance` metres that arrives with `end_speed`
// (ball decay d: the ball covers (v0 - v_end) / (1 - d) before slowing to v_end).
double PassSpeed(double distance, double end_speed, const BodyParams& body);

// Where the ball will be after `cycles` cycles if nobody touches it.
Vec2 BallAfter(const Estimate& ball, int cycles, double decay);

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_GENERAL_MODULES_H_
