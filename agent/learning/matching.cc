#include "agent/learning/matching.h"

#include <algorithm>
#include <cmath>

#include "agent/world/angles.h"

namespace mural::agent {
namespace {

// Where a role's player is and whether it has the ball, given an assignment.
struct Player {
  Vec2 pos;
  bool has_ball;
  int unum;
};

std::optional<Player> Find(const Situation& s, const std::map<std::string, int>& assignment,
                           const std::string& role) {
  auto it = assignment.find(role);
  if (it == assignment.end()) return std::nullopt;
  if (it->second == s.unum) return Player{s.pos, s.has_ball, s.unum};
  for (const Situation::Mate& m : s.teammates) {
    if (MateKey(m) == it->second) return Player{m.pos, m.has_ball, m.unum};
  }
  return std::nullopt;
}

bool IsRegion(const plans::Condition& c) {
  return c.name == "in-rectangle-rel" || c.name == "in-rectangle-abs";
}

std::optional<Quad> GlobalRegion(const plans::Condition& c, const Situation& s, double frame) {
  absl::StatusOr<Quad> q = RegionFromArgs(c.args, 1);
  if (!q.ok()) return std::nullopt;
  if (c.name == "in-rectangle-abs") {
    Quad g;
    for (int i = 0; i < 4; ++i) g[i] = AbsToGlobal((*q)[i]);
    return g;
  }
  return Transform(*q, s.frame_origin.value_or(s.pos), frame);
}

// A condition from the agent's perspective; nullopt when its role is not assigned.
std::optional<bool> Holds(const plans::Condition& c, const Situation& s,
                          const std::map<std::string, int>& assignment, double frame) {
  const std::string& who = c.args.empty() ? "" : c.args[0].symbol;
  bool value = false;
  if (c.name == "true" || c.name == "ready-to-receive-pass") {
    value = true;
  } else if (c.name == "false") {
    value = false;
  } else if (c.name == "play-mode") {
    value = c.args.size() > 1 && c.args[1].symbol == s.play_mode;
  } else {
    std::optional<Player> p = Find(s, assignment, who);
    if (!p) return std::nullopt;
    if (c.name == "has-ball") {
      value = p->has_ball;
    } else if (c.name == "uniform-no") {
      value = c.args.size() > 1 && p->unum == static_cast<int>(c.args[1].number);
    } else if (IsRegion(c)) {
      std::optional<Quad> q = GlobalRegion(c, s, frame);
      value = q && Inside(*q, p->pos);
    }
  }
  return c.negated ? !value : value;
}

// Assigns unassigned roles that this perspective places in regions: the unassigned
// teammate inside the region nearest its centre.
void AssignByRegions(const plans::RolePerspective& r, const Situation& s, double frame,
                     std::map<std::string, int>* assignment) {
  for (const plans::Condition& c : r.conditions) {
    if (!IsRegion(c) || c.negated || c.args.empty()) continue;
    const std::string& who = c.args[0].symbol;
    if (assignment->count(who)) continue;
    std::optional<Quad> q = GlobalRegion(c, s, frame);
    if (!q) continue;
    const Situation::Mate* best = nullptr;
    for (const Situation::Mate& m : s.teammates) {
      bool taken = false;
      for (const auto& [role, key] : *assignment) taken |= key == MateKey(m);
      if (taken || !Inside(*q, m.pos)) continue;
      if (!best || (m.pos - Centre(*q)).norm() < (best->pos - Centre(*q)).norm()) best = &m;
    }
    if (best) (*assignment)[who] = MateKey(*best);
  }
}

bool PerspectiveHolds(const plans::RolePerspective& r, const Situation& s,
                      const std::map<std::string, int>& assignment, double frame) {
  for (const plans::Condition& c : r.conditions) {
    std::optional<bool> h = Holds(c, s, assignment, frame);
    if (!h || !*h) return false;
  }
  return true;
}

std::vector<double> Rotations(const plans::Plan& plan) {
  return plan.rotation_limit
             ? RotationCandidates(plan.rotation_limit->max_rotation, plan.rotation_limit->increment)
             : std::vector<double>{0};
}

}  // namespace

int MateKey(const Situation::Mate& m) { return m.unum > 0 ? m.unum : -m.track; }

std::optional<Vec2> PositionOf(const Situation& s, int key) {
  if (key == s.unum) return s.pos;
  for (const Situation::Mate& m : s.teammates) {
    if (MateKey(m) == key) return m.pos;
  }
  return std::nullopt;
}

void Relink(const Situation& s, Match* m, std::map<std::string, Vec2>* last_seen) {
  auto bound = [&](int key) {
    for (const auto& [role, k] : m->assignment) {
      if (k == key) return true;
    }
    return false;
  };
  for (auto& [role, key] : m->assignment) {
    if (key == s.unum) continue;
    if (key < 0) {
      for (const Situation::Mate& mate : s.teammates) {
        if (mate.track == -key && mate.unum > 0) key = mate.unum;
      }
    }
    if (std::optional<Vec2> at = PositionOf(s, key)) {
      (*last_seen)[role] = *at;
      continue;
    }
    auto last = last_seen->find(role);
    if (key > 0 || last == last_seen->end()) continue;
    const Situation::Mate* best = nullptr;
    for (const Situation::Mate& mate : s.teammates) {
      if (bound(MateKey(mate))) continue;
      if (!best || (mate.pos - last->second).norm() < (best->pos - last->second).norm()) {
        best = &mate;
      }
    }
    if (best) {
      key = MateKey(*best);
      last->second = best->pos;
    }
  }
}

Situation SituationFrom(const WorldModel& wm, double kickable_area) {
  Situation s;
  s.pos = wm.self().pos;
  // The role frames follow the body: the neck looks around (at the ball, scanning) while
  // the body keeps the heading the plan's view angles describe.
  s.gaze = wm.self().body;
  s.unum = wm.unum();
  s.has_ball = wm.BallKickable(kickable_area);
  s.play_mode = wm.play_mode();
  for (const PlayerEstimate* p : wm.Teammates()) {
    if (p->unum == wm.unum()) continue;
    const double seen_from =
        wm.ball() ? std::max((wm.ball()->pos - s.pos).norm(), (p->pos - s.pos).norm()) : 0;
    const bool ball = wm.ball() && (wm.ball()->pos - p->pos).norm() <=
                                       kickable_area + kSeenDistanceError * seen_from;
    s.teammates.push_back({p->unum, p->pos, ball, p->track});
  }
  for (const PlayerEstimate* p : wm.Opponents()) s.opponents.push_back(p->pos);
  return s;
}

std::optional<Match> MatchStep(const plans::Plan& plan, const plans::ConditionSet& conditions,
                               const Situation& s, std::string_view only_role) {
  std::vector<const plans::RolePerspective*> order;
  for (const plans::RolePerspective& r : conditions.roles) {
    if (only_role.empty() || r.role == only_role) order.push_back(&r);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto* a, const auto* b) { return a->priority > b->priority; });
  for (double rotation : Rotations(plan)) {
    const double frame = s.gaze + Rad(rotation);
    for (const plans::RolePerspective* r : order) {
      std::map<std::string, int> assignment = {{r->role, s.unum}};
      AssignByRegions(*r, s, frame, &assignment);
      // Roles the perspective does not place get the remaining teammates in plan order.
      for (const plans::RolePerspective& other : conditions.roles) {
        if (assignment.count(other.role)) continue;
        for (const Situation::Mate& m : s.teammates) {
          bool taken = false;
          for (const auto& [role, key] : assignment) taken |= key == MateKey(m);
          if (!taken) {
            assignment[other.role] = MateKey(m);
            break;
          }
        }
      }
      if (PerspectiveHolds(*r, s, assignment, frame)) return Match{r->role, rotation, assignment};
    }
  }
  return std::nullopt;
}

std::optional<double> MatchRole(const plans::Plan& plan, const plans::ConditionSet& conditions,
                                const Situation& s, const Match& roles) {
  for (const plans::RolePerspective& r : conditions.roles) {
    if (r.role != roles.role) continue;
    for (double rotation : Rotations(plan)) {
      if (PerspectiveHolds(r, s, roles.assignment, s.gaze + Rad(rotation))) return rotation;
    }
  }
  return std::nullopt;
}

bool PerspectiveCheck::all() const {
  if (!perspective) return false;
  for (const std::optional<bool>& h : holds) {
    if (!h || !*h) return false;
  }
  return true;
}

PerspectiveCheck CheckPerspective(const plans::Plan& plan, const plans::ConditionSet& conditions,
                                  const Situation& s, const std::string& role,
                                  const std::map<std::string, int>& assignment) {
  PerspectiveCheck best;
  for (const plans::RolePerspective& r : conditions.roles) {
    if (r.role == role) best.perspective = &r;
  }
  if (!best.perspective) return best;
  int most = -1;
  for (double rotation : Rotations(plan)) {
    PerspectiveCheck c{best.perspective, rotation, {}};
    int held = 0;
    for (const plans::Condition& cond : best.perspective->conditions) {
      c.holds.push_back(Holds(cond, s, assignment, s.gaze + Rad(rotation)));
      held += c.holds.back().value_or(false);
    }
    if (held > most) {
      most = held;
      best = std::move(c);
    }
  }
  return best;
}

bool RoleHolds(const plans::ConditionSet& conditions, const Situation& s, const Match& roles) {
  for (const plans::RolePerspective& r : conditions.roles) {
    if (r.role == roles.role) return PerspectiveHolds(r, s, roles.assignment, s.gaze);
  }
  return false;
}

ExternalState ExternalStateOf(const plans::ConditionSet& conditions, const std::string& role,
                              const Situation& s, double rotation, double gridunit, double margin) {
  ExternalState e;
  const double frame = s.gaze + Rad(rotation);
  bool any = false;
  auto include = [&](const Vec2& rel) {
    if (!any) {
      e.min = e.max = rel;
      any = true;
    }
    e.min = e.min.cwiseMin(rel);
    e.max = e.max.cwiseMax(rel);
  };
  include(Vec2::Zero());  // the agent itself
  for (const plans::RolePerspective& r : conditions.roles) {
    if (r.role != role) continue;
    for (const plans::Condition& c : r.conditions) {
      if (!IsRegion(c)) continue;
      std::optional<Quad> q = GlobalRegion(c, s, frame);
      if (!q) continue;
      for (const Vec2& corner : *q) include(GlobalToRel(corner, s.pos, frame));
    }
  }
  e.min -= Vec2(margin, margin);
  e.max += Vec2(margin, margin);
  for (const Vec2& o : s.opponents) {
    const Vec2 rel = GlobalToRel(o, s.pos, frame);
    if (rel.x() < e.min.x() || rel.y() < e.min.y() || rel.x() > e.max.x() || rel.y() > e.max.y()) {
      continue;
    }
    e.opponents.push_back({static_cast<int>(std::floor(rel.x() / gridunit)),
                           static_cast<int>(std::floor(rel.y() / gridunit))});
  }
  return e;
}

}  // namespace mural::agent
