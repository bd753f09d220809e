// The opponents' behaviour of §3.6: the Interceptball plan (A.5) as a default action for an
// opponent's agenda.
//
//   agent::Agenda opponent(OpponentBehaviour(/*application=*/mode != Mode::kTraining));
#ifndef MURAL_AGENT_SKILLS_OPPONENT_BEHAVIOUR_H_
#define MURAL_AGENT_SKILLS_OPPONENT_BEHAVIOUR_H_

#include <memory>

#include "agent/skills/skill.h"

namespace mural::agent {

// Still in training (Stand), and in application watching the ball and intercepting one
// that approaches, and only such a ball (WatchBall::ApproachingOnly).
std::unique_ptr<Skill> OpponentBehaviour(bool application);

}  // namespace mural::agent

#endif  // MURAL_AGENT_SKILLS_OPPONENT_BEHAVIOUR_H_
