// Matching a plan step's conditions to what the agent perceives (§3.3.6, Fig. 3.10, Fig.
// 4.5): rotations within the plan's rotation-limit, role perspectives in priority order,
// role assignment on the first step (the agent takes the first perspective it satisfies;
// the other roles go to the teammates that satisfy their part of it; never communicated),
// and the external state: the opponents inside the step's influence area.
//
//   Situation s = SituationFrom(world_model);
//   std::optional<Match> m = MatchStep(plan, step.precondition, s);
//   // m->role == "A", m->rotation == -30, m->assignment["B"] == 7 (B's uniform number)
#ifndef MURAL_AGENT_LEARNING_MATCHING_H_
#define MURAL_AGENT_LEARNING_MATCHING_H_

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agent/learning/geometry.h"
#include "agent/world/world_model.h"
#include "plans/model.h"

namespace mural::agent {

// What matching needs of the agent's beliefs.
struct Situation {
  Vec2 pos{0, 0};
  double gaze = 0;  // radians: the direction the role frames are relative to (the body's)
  int unum = 0;
  bool has_ball = false;
  struct Mate {
    int unum;  // 0 while its number has not been seen
    Vec2 pos;
    bool has_ball;
    int track = 0;  // the world model's track, for a mate not yet numbered
  };
  std::vector<Mate> teammates;
  std::vector<Vec2> opponents;
  std::string play_mode = "play_on";
  // Where relative regions are anchored, when not at the agent: a step's postcondition is
  // judged in the frame the step started in (else a role's own target region would move
  // with it).
  std::optional<Vec2> frame_origin;
};

// A teammate has the ball when the ball is within the kickable area of it, widened by
// what one observation's distance can be off: the server quantizes a seen distance d on a
// log scale (quantize_step 0.1), so it may be off by d (e^0.05 - 1), about 5%. Seen from
// 12 m, a teammate holding the ball 0.4 m away can look 1.2 m from it; without the
// allowance an onlooker missed the passes it had to see (UEFA_Fourwaypass B, step 1).
inline constexpr double kSeenDistanceError = 0.05127;  // e^0.05 - 1
Situation SituationFrom(const WorldModel& wm, double kickable_area = 1.085);

// Who a role is bound to: the uniform number, or for a teammate whose number has not been
// seen (beyond unum_too_far_length the server never shows it) minus its world-model track.
int MateKey(const Situation::Mate& m);
// Where the player with this key (the agent's own number included) is; nullopt if unseen.
std::optional<Vec2> PositionOf(const Situation& s, int key);

struct Match {
  std::string role;
  double rotation = 0;                    // degrees
  std::map<std::string, int> assignment;  // role -> MateKey (own role: own uniform number)
};

// Keeps role bindings to teammates seen without a number alive: a role bound to a track
// whose number has since been seen is re-keyed to the number; a role whose anonymous track
// the world model has forgotten (unseen too long) goes to the teammate bound to no role
// nearest where it was last seen. `last_seen` (role -> position) is the caller's memory.
void Relink(const Situation& s, Match* m, std::map<std::string, Vec2>* last_seen);

// The first rotation (in RotationCandidates order) and perspective (higher priority
// first, then plan order) that the situation satisfies; roles are assigned afresh. A
// non-empty `only_role` tries that role's perspective alone (an agent told its role).
std::optional<Match> MatchStep(const plans::Plan& plan, const plans::ConditionSet& conditions,
                               const Situation& s, std::string_view only_role = {});

// With roles already assigned (later steps): the first rotation at which the agent's own
// role's perspective holds; nullopt when none does.
std::optional<double> MatchRole(const plans::Plan& plan, const plans::ConditionSet& conditions,
                                const Situation& s, const Match& roles);

// The agent's own perspective at exactly the situation's frame (no rotations tried).
bool RoleHolds(const plans::ConditionSet& conditions, const Situation& s, const Match& roles);

// Each condition of `role`'s perspective, evaluated under a given role assignment at the
// rotation (of the plan's candidates, in order) where most of them hold: what
// `mural spec check` explains a start with. A condition whose role is unassigned is
// nullopt; `perspective` is null when the conditions give the role none.
struct PerspectiveCheck {
  const plans::RolePerspective* perspective = nullptr;
  double rotation = 0;                     // degrees
  std::vector<std::optional<bool>> holds;  // per condition, in the perspective's order
  bool all() const;
};
PerspectiveCheck CheckPerspective(const plans::Plan& plan, const plans::ConditionSet& conditions,
                                  const Situation& s, const std::string& role,
                                  const std::map<std::string, int>& assignment);

// The step's influence area for the agent's role at a rotation: the smallest rectangle,
// in the rotated relative frame, holding every region the perspective names, expanded by
// `margin` metres; and the opponents inside it as grid cells of `gridunit`.
struct ExternalState {
  Vec2 min{0, 0}, max{0, 0};  // relative frame
  std::vector<plans::GridCell> opponents;
};
ExternalState ExternalStateOf(const plans::ConditionSet& conditions, const std::string& role,
                              const Situation& s, double rotation, double gridunit,
                              double margin = 3.0);

}  // namespace mural::agent

#endif  // MURAL_AGENT_LEARNING_MATCHING_H_
