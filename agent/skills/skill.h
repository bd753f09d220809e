// The interface of the reactive action modules (RAMs, dissertation §4.1): each turns one
// high-level action into a stream of primitive commands, one cycle at a time, and says when
// it has succeeded or failed. The agenda (agent/skills/agenda.h) runs them. One RAM per file
// beside this one, named for what it does (pass_ball.h holds PassBall); the general-purpose
// modules they share are in general_modules.h.
//
//   class Stand : public Skill {  // the smallest RAM (stand.h)
//    public:
//     std::string name() const override { return "stand"; }
//     Status Execute(const Context&) override { return Status::kRunning; }
//   };
#ifndef MURAL_AGENT_SKILLS_SKILL_H_
#define MURAL_AGENT_SKILLS_SKILL_H_

#include <memory>
#include <string>
#include <vector>

#include "agent/world/world_model.h"
#include "sim/protocol/messages.h"

namespace mural::agent {

// Physical constants the skills plan with: the server's defaults for the default player
// type (sim/params.h has the same numbers; the agent does not link the simulator).
struct BodyParams {
  double player_size = 0.3, ball_size = 0.085, kickable_margin = 0.7;
  double kick_power_rate = 0.027, ball_decay = 0.94, ball_speed_max = 3.0;
  double ball_accel_max = 2.7;
  double player_decay = 0.4, player_speed_max = 1.05, dash_power_rate = 0.006;
  double inertia_moment = 5.0, max_power = 100;
  double visible_distance = 3.0;  // objects this close are sensed whichever way one looks
  double kickable_area() const { return player_size + ball_size + kickable_margin; }
};

class Skill {
 public:
  enum class Status { kRunning, kSucceeded, kFailed };

  virtual ~Skill() = default;
  virtual std::string name() const = 0;

  // Appends this cycle's commands (at most one body command). `push` receives a helper
  // module to run first (a contingency), after which this one is asked again.
  struct Context {
    const WorldModel& wm;
    const BodyParams& body;
    std::vector<protocol::PlayerCommand>* commands;
    std::unique_ptr<Skill>* push;
  };
  virtual Status Execute(const Context& ctx) = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_SKILL_H_
