// ReceivePass: the receiver's intercept-ball in a plan (wait watching the ball, run for it
// once it comes this way).
//
//   agenda.Push(std::make_unique<ReceivePass>());
#ifndef MURAL_AGENT_SKILLS_RECEIVE_PASS_H_
#define MURAL_AGENT_SKILLS_RECEIVE_PASS_H_

#include <string>

#include "agent/skills/skill.h"

namespace mural::agent {

// The receiver's intercept-ball in a plan: wait for the pass watching the ball, and run for
// it only once it comes this way; succeeds when the ball is kickable.
class ReceivePass : public Skill {
 public:
  explicit ReceivePass(int timeout = 200) : timeout_(timeout) {}
  std::string name() const override { return "receive-pass"; }
  Status Execute(const Context& ctx) override;

 private:
  int timeout_, cycles_ = 0;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_RECEIVE_PASS_H_
