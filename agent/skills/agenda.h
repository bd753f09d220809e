// The action agenda (Fig. 4.2, Algorithm 3.2 lines 6-8): runs the reactive action modules
// in order, lets a module push a helper for a contingency, and falls back to a default
// action when empty.
//
//   Agenda agenda(std::make_unique<WatchBall>());
//   agenda.Push(std::make_unique<PassBall>(receiver_pos));
//   std::vector<PlayerCommand> cmds = agenda.Step(world_model);
#ifndef MURAL_AGENT_SKILLS_AGENDA_H_
#define MURAL_AGENT_SKILLS_AGENDA_H_

#include <memory>
#include <string>
#include <vector>

#include "agent/skills/skill.h"

namespace mural::agent {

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
  // The actions plan with the agenda's body, or with the player's type once the server
  // gave it one (WorldModel::self_type).
  std::vector<protocol::PlayerCommand> Step(const WorldModel& wm,
                                            std::vector<std::string>* finished = nullptr);

 private:
  std::unique_ptr<Skill> default_;
  BodyParams body_;
  std::vector<std::unique_ptr<Skill>> stack_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_AGENDA_H_
