#include "agent/learning/plan_agent.h"

#include <algorithm>
#include <cmath>

#include "agent/learning/selection.h"
#include "agent/learning/similarity.h"
#include "agent/skills/dribble_ball.h"
#include "agent/skills/goto_area.h"
#include "agent/skills/goto_ball.h"
#include "agent/skills/goto_position.h"
#include "agent/skills/look_around.h"
#include "agent/skills/pass_ball.h"
#include "agent/skills/receive_pass.h"
#include "agent/skills/scan_field.h"
#include "agent/skills/watch_ball.h"
#include "agent/world/angles.h"
#include "base/random.h"

namespace mural::agent {
namespace {

using ::mural::SplitMix64;
using ::mural::UnitInterval;

const plans::RolePerspective* Perspective(const plans::ConditionSet& set, const std::string& role) {
  for (const plans::RolePerspective& r : set.roles) {
    if (r.role == role) return &r;
  }
  return nullptr;
}

}  // namespace

PlanAgent::PlanAgent(const plans::Plan& plan, Options options)
    : plan_(plan),
      options_(options),
      agenda_(std::make_unique<WatchBall>()),
      draws_(SplitMix64(options.seed)) {}

void PlanAgent::StartStep(size_t index, int time) {
  step_ = index;
  phase_ = Phase::kPrecondition;
  phase_start_ = time;
  pending_case_.reset();
  // What the last step left running (looking at a region, say) is not this step's: back to
  // the default behaviour, which keeps a received ball that rolled on.
  agenda_.Clear();
}

void PlanAgent::Finish(bool success, int time, Failure why) {
  finished_ = true;
  success_ = success;
  failure_ = success ? Failure::kNone : why;
  finished_time_ = time;
  agenda_.Clear();
}

int PlanAgent::step_number() const {
  if (plan_.steps.empty()) return 0;
  return plan_.steps[std::min(step_, plan_.steps.size() - 1)].number;
}

std::optional<SearchProblem> PlanAgent::ProblemFor(const plans::Step& step, const Situation& s,
                                                   double rotation, std::string* receiver) const {
  const plans::RolePerspective* post = Perspective(step.postcondition, match_->role);
  if (!post) return std::nullopt;
  const double frame = s.gaze + Rad(rotation);
  SearchProblem p;
  p.me = {0, 0};
  p.has_ball = s.has_ball;
  p.gridunit = options_.gridunit;
  p.max_depth = options_.search_depth;
  for (const Situation::Mate& m : s.teammates) {
    p.teammates.push_back(CellOf(GlobalToRel(m.pos, s.pos, frame), p.gridunit));
  }
  for (const plans::GridCell& c :
       ExternalStateOf(step.precondition, match_->role, s, rotation, p.gridunit).opponents) {
    p.opponents.push_back({c.x, c.y});
  }
  for (const plans::Condition& c : post->conditions) {
    if (c.negated || c.args.empty()) continue;
    const std::string& who = c.args[0].symbol;
    if (c.name == "ready-to-receive-pass" && who == match_->role) {
      p.goal = Goal::kReceive;
      return p;
    }
  }
  for (const plans::Condition& c : post->conditions) {
    if (c.negated || c.args.empty()) continue;
    const std::string& who = c.args[0].symbol;
    if ((c.name == "in-rectangle-rel" || c.name == "in-rectangle-abs") && who == match_->role) {
      absl::StatusOr<Quad> q = RegionFromArgs(c.args, 1);
      if (!q.ok()) continue;
      // The search works around the agent itself: the region in the agent's own frame
      // (abs regions from the field, rel ones from where the plan's frame is anchored).
      for (Vec2& v : *q) {
        const Vec2 global = c.name == "in-rectangle-abs"
                                ? AbsToGlobal(v)
                                : RelToGlobal(v, s.frame_origin.value_or(s.pos), frame);
        v = GlobalToRel(global, s.pos, frame);
      }
      p.goal = Goal::kReachArea;
      p.area = *q;
      return p;
    }
    if (c.name == "has-ball" && who != match_->role && s.has_ball) {
      auto it = match_->assignment.find(who);
      if (it == match_->assignment.end()) continue;
      std::optional<Vec2> at = PositionOf(s, it->second);
      if (!at) continue;
      p.goal = Goal::kPass;
      p.receiver = CellOf(GlobalToRel(*at, s.pos, frame), p.gridunit);
      *receiver = who;
      // The receiver's own cell must not block the search.
      std::erase(p.teammates, *p.receiver);
      return p;
    }
  }
  return std::nullopt;  // no critical task: the default behaviour
}

void PlanAgent::PushActions(const std::vector<plans::Action>& actions, const Situation& s,
                            double rotation) {
  const double frame = s.gaze + Rad(rotation);
  auto point = [&](const plans::Action& a, size_t i, bool abs) {
    const Vec2 v(a.args[i].number, a.args[i + 1].number);
    return abs ? AbsToGlobal(v) : RelToGlobal(v, s.pos, frame);
  };
  std::vector<std::unique_ptr<Skill>> skills;
  for (const plans::Action& a : actions) {
    const bool abs = a.name.size() > 4 && a.name.substr(a.name.size() - 4) == "-abs";
    if (a.name == "pass-ball" && a.args.size() == 2) {
      auto it = match_->assignment.find(a.args[1].symbol);
      std::optional<Vec2> to =
          it == match_->assignment.end() ? std::nullopt : PositionOf(s, it->second);
      if (to) skills.push_back(std::make_unique<PassBall>(*to));
    } else if (a.name == "dribble-ball-rel" || a.name == "dribble-ball-abs") {
      std::vector<Vec2> waypoints;
      for (size_t i = 1; i + 1 < a.args.size(); i += 2) waypoints.push_back(point(a, i, abs));
      skills.push_back(
          std::make_unique<DribbleBall>(waypoints, 1.5, 200, options_.dribble_end_speed));
    } else if (a.name == "goto-area-rel" || a.name == "goto-area-abs" ||
               a.name == "pass-ball-to-area-rel" || a.name == "pass-ball-to-area-abs") {
      absl::StatusOr<Quad> q = RegionFromArgs(a.args, 1);
      if (!q.ok()) continue;
      // Relative to the plan's anchor (see Plan).
      Quad g;
      for (int i = 0; i < 4; ++i) {
        g[i] = abs ? AbsToGlobal((*q)[i])
                   : RelToGlobal((*q)[i], s.frame_origin.value_or(s.pos), frame);
      }
      if (a.name.rfind("goto-area", 0) == 0) {
        skills.push_back(std::make_unique<GotoArea>(g));
      } else {
        skills.push_back(PassBall::ToArea(g));
      }
    } else if (a.name == "goto-position-rel" || a.name == "goto-position-abs") {
      skills.push_back(std::make_unique<GotoPosition>(point(a, 1, abs)));
    } else if (a.name == "intercept-ball") {
      skills.push_back(std::make_unique<ReceivePass>());
    } else if (a.name == "goto-ball") {
      skills.push_back(std::make_unique<GotoBall>());
    } else if (a.name == "scan-field") {
      skills.push_back(
          std::make_unique<ScanField>(a.args.size() > 1 && a.args[1].symbol == "use_body"));
    }
  }
  agenda_.Clear();
  // A stack: the first action goes on last.
  for (auto it = skills.rbegin(); it != skills.rend(); ++it) agenda_.Push(std::move(*it));
}

std::optional<Vec2> PlanAgent::WatchPoint(const plans::ConditionSet& set, const Situation& s,
                                          double rotation) const {
  const plans::RolePerspective* r = Perspective(set, match_->role);
  if (!r) return std::nullopt;
  for (const plans::Condition& c : r->conditions) {
    const bool rel = c.name == "in-rectangle-rel";
    if ((!rel && c.name != "in-rectangle-abs") || c.negated || c.args.empty()) continue;
    if (c.args[0].symbol == match_->role) continue;
    absl::StatusOr<Quad> q = RegionFromArgs(c.args, 1);
    if (!q.ok()) continue;
    return rel ? RelToGlobal(Centre(*q), s.frame_origin.value_or(s.pos), s.gaze + Rad(rotation))
               : AbsToGlobal(Centre(*q));
  }
  return std::nullopt;
}

bool PlanAgent::Plan(const Situation& s, double rotation) {
  const plans::Step& step = plan_.steps[step_];
  // The receiver by name, not by matching cells: a teammate in the passer's own cell would
  // otherwise be mistaken for the passer, and the case would pass to itself.
  std::string receiver;
  std::optional<SearchProblem> problem = ProblemFor(step, s, rotation, &receiver);
  if (!problem) {
    // No critical task: the default behaviour, keeping an eye on where the postcondition
    // expects a teammate (its region), since this role must see it get there.
    agenda_.Clear();
    if (std::optional<Vec2> at = WatchPoint(step.postcondition, s, rotation)) {
      agenda_.Push(std::make_unique<WatchBall>(*at));
    }
    return true;
  }
  std::vector<plans::Action> actions;
  if (options_.mode == Mode::kTraining || options_.mode == Mode::kSearch) {
    std::optional<Solution> solution = Search(*problem);
    if (!solution) {
      // Algorithm 3.1, line 46: no sequence within maxSearchDepth fails the step at once
      // (retrieval without a case instead watches the postcondition with an empty solution).
      return false;
    }
    const std::vector<plans::Action> raw = Summarize(*solution, *problem, match_->role, receiver);
    actions = raw;
    AnchorAreas(step, s, rotation, &actions);
    if (options_.mode == Mode::kTraining) {
      pending_case_ = CaseFor(step, rotation, *problem, receiver, raw, actions);
    }
  } else {
    // Retrieval and RL: a similar case of this role, chosen by its record.
    std::optional<size_t> chosen = ChooseCase(step, s, *problem);
    if (!chosen) {
      agenda_.Clear();
      return true;
    }
    actions = step.cases[*chosen].action_sequence;
    outcomes_.push_back({step.number, false, *chosen});  // completed when the step ends
  }
  PushActions(actions, s, rotation);
  return true;
}

void PlanAgent::AnchorAreas(const plans::Step& step, const Situation& s, double rotation,
                            std::vector<plans::Action>* actions) const {
  // A goto-area's region is the plan's (where the step's postcondition wants the role),
  // so it is kept relative to the plan's anchor, not to wherever earlier steps left the
  // player: a case learnt after a long dribble then applies after a short one too.
  const double frame = s.gaze + Rad(rotation);
  const Vec2 anchor = s.frame_origin.value_or(s.pos);
  // An absolute target region stays absolute: the field does not turn with the frame.
  const plans::Condition* abs_area = nullptr;
  if (const plans::RolePerspective* post = Perspective(step.postcondition, match_->role)) {
    for (const plans::Condition& c : post->conditions) {
      if (c.name == "in-rectangle-abs" && !c.negated && !c.args.empty() &&
          c.args[0].symbol == match_->role) {
        abs_area = &c;
        break;
      }
    }
  }
  for (plans::Action& a : *actions) {
    if (a.name == "goto-area-rel" && abs_area) {
      a.name = "goto-area-abs";
      a.args.assign(abs_area->args.begin(), abs_area->args.end());
      continue;
    }
    if (a.name != "goto-area-rel" && a.name != "pass-ball-to-area-rel") continue;
    for (size_t i = 1; i + 1 < a.args.size(); i += 2) {
      const Vec2 v = GlobalToRel(
          RelToGlobal(Vec2(a.args[i].number, a.args[i + 1].number), s.pos, frame), anchor, frame);
      a.args[i].number = v.x();
      a.args[i + 1].number = v.y();
    }
  }
}

plans::Case PlanAgent::CaseFor(const plans::Step& step, double rotation,
                               const SearchProblem& problem, const std::string& receiver,
                               const std::vector<plans::Action>& raw,
                               const std::vector<plans::Action>& actions) const {
  plans::Case c;
  c.plan = plan_.name;
  c.role = match_->role;
  c.step = step.number;
  c.gridunit = options_.gridunit;
  c.rotation = rotation;
  c.action_sequence = actions;
  // Keep the constellation only if the solution depends on it (Algorithm 3.1).
  SearchProblem alone = problem;
  alone.opponents.clear();
  std::optional<Solution> free = Search(alone);
  if (!free || Summarize(*free, alone, match_->role, receiver) != raw) {
    for (const Cell& o : problem.opponents) c.opponent_constellation.push_back({o.x, o.y});
  }
  return c;
}

std::optional<size_t> PlanAgent::ChooseCase(const plans::Step& step, const Situation& s,
                                            const SearchProblem& problem) {
  std::vector<size_t> similar;
  std::vector<std::pair<int64_t, int64_t>> counts;
  std::vector<plans::GridCell> situation;
  for (const Cell& o : problem.opponents) situation.push_back({o.x, o.y});
  for (size_t i = 0; i < step.cases.size(); ++i) {
    const plans::Case& c = step.cases[i];
    if (c.role != match_->role || !Similar(c.opponent_constellation, situation)) continue;
    // A case that starts with the ball (dribble, pass) was learnt by a holder and cannot be
    // carried out without it.
    if (!s.has_ball && !c.action_sequence.empty() &&
        (c.action_sequence[0].name.rfind("dribble-ball", 0) == 0 ||
         c.action_sequence[0].name.rfind("pass-ball", 0) == 0)) {
      continue;
    }
    similar.push_back(i);
    counts.emplace_back(c.success, c.failure);
  }
  if (similar.empty()) return std::nullopt;
  draws_ = SplitMix64(draws_);
  const double u = UnitInterval(draws_);
  return similar[SelectIndex(SelectionProbabilities(counts), u)];
}

std::vector<protocol::PlayerCommand> PlanAgent::Step(const WorldModel& wm) {
  const int t = wm.self().time;
  if (finished_ || t < 0 || !wm.self().localized) return agenda_.Step(wm);
  if (wm.play_mode() == "before_kick_off") {
    // The clock stands until kick-off: look around, so the first match has every teammate
    // (and the ball) in memory.
    if (agenda_.empty()) agenda_.Push(std::make_unique<LookAround>());
    return agenda_.Step(wm);
  }
  if (phase_start_ < 0) phase_start_ = t;
  if (step_ >= plan_.steps.size()) {
    Finish(true, t);
    return agenda_.Step(wm);
  }
  const plans::Step& step = plan_.steps[step_];
  if (step.is_goto()) {
    for (size_t i = 0; i < plan_.steps.size(); ++i) {
      if (plan_.steps[i].number == *step.goto_step) StartStep(i, t);
    }
    return agenda_.Step(wm);
  }
  const Situation s = SituationNow(wm);
  if (phase_ == Phase::kPrecondition) {
    AwaitPrecondition(step, s, t);
  } else {
    AwaitPostcondition(step, s, t);
  }
  return agenda_.Step(wm);
}

Situation PlanAgent::SituationNow(const WorldModel& wm) {
  Situation s = SituationFrom(wm);
  if (match_) Relink(s, &*match_, &last_seen_);
  if (plan_frame_) {
    s.gaze = *plan_frame_;
    s.frame_origin = plan_origin_;
  }
  return s;
}

void PlanAgent::AwaitPrecondition(const plans::Step& step, const Situation& s, int t) {
  const std::optional<double> rotation = MatchPrecondition(step, s);
  if (!rotation) {
    if (t - phase_start_ > step.precondition.timeout) {
      outcomes_.push_back({step.number, false, std::nullopt});
      Finish(false, t, match_ ? Failure::kPreconditionTimeout : Failure::kRoleNeverBound);
    }
    return;
  }
  anchor_origin_ = s.frame_origin.value_or(s.pos);
  anchor_frame_ = s.gaze + Rad(*rotation);
  if (!plan_frame_) FixPlanFrame(step, s);
  if (!Plan(s, *rotation)) {
    outcomes_.push_back({step.number, false, std::nullopt});
    Finish(false, t, Failure::kNoSearchSolution);
    return;
  }
  phase_ = Phase::kExecute;
  phase_start_ = t;
}

std::optional<double> PlanAgent::MatchPrecondition(const plans::Step& step, const Situation& s) {
  if (!match_) {
    std::optional<Match> m = MatchStep(plan_, step.precondition, s, options_.role);
    if (m) {
      match_ = m;
      return m->rotation;
    }
    if (agenda_.empty()) {
      // Nothing to go on yet (no roles, no frame): find the teammates.
      agenda_.Push(std::make_unique<LookAround>());
    }
    return std::nullopt;
  }
  std::optional<double> rotation = MatchRole(plan_, step.precondition, s, *match_);
  // Waiting on a teammate: look where the precondition expects it (else a player who
  // has just dribbled, eyes on the ball, never sees its receiver arrive).
  if (!rotation && agenda_.empty()) {
    if (std::optional<Vec2> at = WatchPoint(step.precondition, s, 0)) {
      agenda_.Push(std::make_unique<WatchBall>(*at));
    }
  }
  return rotation;
}

void PlanAgent::FixPlanFrame(const plans::Step& step, const Situation& s) {
  // Rotations come in coarse steps, so align the frame on the teammates: turn it by the
  // mean angle between where each region the perspective names has its centre and where
  // that role's player actually is.
  double turn = 0;
  int n = 0;
  for (const plans::RolePerspective& r : step.precondition.roles) {
    if (r.role != match_->role) continue;
    for (const plans::Condition& c : r.conditions) {
      if (c.name != "in-rectangle-rel" || c.negated || c.args.empty()) continue;
      auto who = match_->assignment.find(c.args[0].symbol);
      absl::StatusOr<Quad> q = RegionFromArgs(c.args, 1);
      if (who == match_->assignment.end() || !q.ok() || who->second == s.unum) continue;
      std::optional<Vec2> at = PositionOf(s, who->second);
      if (!at) continue;
      const Vec2 expected = RelToGlobal(Centre(*q), s.pos, anchor_frame_);
      turn += Normalize(AngleOf(*at - s.pos) - AngleOf(expected - s.pos));
      ++n;
    }
  }
  if (n > 0) anchor_frame_ = Normalize(anchor_frame_ + turn / n);
  plan_frame_ = anchor_frame_;
  plan_origin_ = s.pos;
}

void PlanAgent::AwaitPostcondition(const plans::Step& step, const Situation& s, int t) {
  Situation anchored = s;
  anchored.frame_origin = anchor_origin_;
  anchored.gaze = anchor_frame_;
  const bool done = RoleHolds(step.postcondition, anchored, *match_);
  if (!done && t - phase_start_ <= step.postcondition.timeout) return;  // still running
  if (!outcomes_.empty() && outcomes_.back().step == step.number && outcomes_.back().used_case &&
      !outcomes_.back().success) {
    outcomes_.back().success = done;  // the retrieved case's outcome
  } else {
    outcomes_.push_back({step.number, done, std::nullopt});
  }
  if (!done) {
    Finish(false, t, Failure::kPostconditionTimeout);
    return;
  }
  if (pending_case_) retained_.push_back(*pending_case_);
  if (step_ + 1 >= plan_.steps.size()) {
    Finish(true, t);
  } else {
    StartStep(step_ + 1, t);
  }
}

}  // namespace mural::agent
