// Reactive action modules (RAMs, dissertation §4.1): each turns one high-level action into
// a stream of primitive commands, one cycle at a time, and says when it has succeeded or
// failed. The agenda (Fig. 4.2, Algorithm 3.2 lines 6-8) runs them in order, lets a module
// push a helper for a contingency, and falls back to a default action when empty.
//
//   Agenda agenda(std::make_unique<WatchBall>());
//   agenda.Push(std::make_unique<PassBall>(receiver_pos));
//   std::vector<PlayerCommand> cmds = agenda.Step(world_model);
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

class Agenda {
 public:
  explicit Agenda(std::unique_ptr<Skill> default_action, BodyParams body = {})
      : default_(std::move(default_action)), body_(body) {}

  // Actions run last-pushed first (a stack).
  Agenda(Agenda&&) = default;
  Agenda& operator=(Agenda&&) = default;

  void Push(std::unique_ptr<Skill> skill) { stack_.push_back(std::move(skill)); }
  bool empty() const { return stack_.empty(); }
  void Clear() { stack_.clear(); }

  // One cycle: runs the top action (popping finished ones, running pushed helpers at
  // once); the default action when the stack is empty. `finished` (optional) receives the
  // outcome of each action that ended this cycle, as "name:ok" / "name:failed".
  // When the actions leave the neck alone, the neck keeps the ball in view (turn_neck goes
  // with any body command in a cycle): a player running into space still sees the pass
  // it waits for, instead of an estimate that drifted since it last looked.
  std::vector<protocol::PlayerCommand> Step(const WorldModel& wm,
                                            std::vector<std::string>* finished = nullptr);

 private:
  std::unique_ptr<Skill> default_;
  BodyParams body_;
  std::vector<std::unique_ptr<Skill>> stack_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_SKILL_H_
