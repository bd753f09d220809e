#include "arena/skill_arena.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <random>
#include <variant>

#include "agent/skills/dribble_ball.h"
#include "agent/skills/goto_position.h"
#include "agent/skills/intercept_ball.h"
#include "agent/skills/pass_ball.h"
#include "agent/skills/watch_ball.h"
#include "agent/world/angles.h"
#include "arena/in_process_connection.h"
#include "base/random.h"
#include "base/status_macros.h"

namespace mural::arena {
namespace {

using agent::Deg;
using agent::kPi;
using agent::Polar;

// Uniform doubles from a seeded generator, identical on every platform.
class Random {
 public:
  explicit Random(uint64_t seed) : rng_(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * UnitInterval(rng_()); }

 private:
  std::mt19937_64 rng_;
};

bool OnPitch(const Vec2& p, double margin) {
  return std::fabs(p.x()) < 52.5 - margin && std::fabs(p.y()) < 34 - margin;
}

// A trial's run: a start on the pitch and a heading whose end, `length()` metres on, is 3 m
// inside the pitch (all drawn again until it is).
struct Leg {
  Vec2 from, to;
  double heading = 0;
};
Leg OnPitchLeg(Random& r, const std::function<double()>& length) {
  Leg leg;
  do {
    leg.from = Vec2(r.Uniform(-40, 40), r.Uniform(-25, 25));
    leg.heading = r.Uniform(-kPi, kPi);
    leg.to = leg.from + Polar(length(), leg.heading);
  } while (!OnPitch(leg.to, 3));
  return leg;
}

}  // namespace

SkillArena::SkillArena(uint64_t seed, const sim::ServerParams& params)
    : owned_(InProcessField(seed, params)), field_(owned_.get()) {}

SkillArena::SkillArena(Field* field) : field_(field) { Note(field_->ParkAll()); }

bool SkillArena::Note(const absl::Status& s) {
  if (status_.ok() && !s.ok()) status_ = s;
  return status_.ok();
}

Truth SkillArena::Look() {
  if (!status_.ok()) return Truth();  // a lost server would make every look wait it out
  absl::StatusOr<Truth> t = field_->Look();
  return Note(t.status()) ? *std::move(t) : Truth();
}

int SkillArena::AddAgent(const std::string& team, const Vec2& pos, double body_deg) {
  if (!status_.ok()) return -1;
  int index = 0;
  for (const Agent& a : agents_) index += a.team == team ? 1 : 0;
  absl::StatusOr<Field::Player> p = field_->GetPlayer(team, index);
  if (!Note(p.status())) return -1;
  Note(field_->MovePlayer(team, p->unum, pos, body_deg));
  agent::WorldModel::Options options;
  options.team = team;
  agents_.push_back(Agent{p->connection,
                          team,
                          p->unum,
                          agent::WorldModel(options),
                          agent::Agenda(std::make_unique<agent::WatchBall>()),
                          {},
                          {},
                          {}});
  return static_cast<int>(agents_.size() - 1);
}

void SkillArena::PlaceBall(const Vec2& pos, const Vec2& vel) {
  if (status_.ok()) Note(field_->MoveBall(pos, vel));
}

void SkillArena::Start() {
  if (!status_.ok() || !Note(field_->PlayOn())) return;
  // Messages already on their way describe the field before this trial's placement (over
  // UDP the previous cycle's): one idle cycle, its messages dropped, starts clean.
  std::vector<agent::ServerConnection*> active;
  for (Agent& a : agents_) {
    active.push_back(a.connection);
    if (!Note(a.connection->Receive().status()) || !Note(a.connection->Send({}))) return;
  }
  Note(field_->FinishCycle(active));
}

const sim::PlayerState& SkillArena::truth(int agent) {
  sim::World& w = world();
  for (size_t i = 0; i < w.num_players(); ++i) {
    const sim::PlayerState& s = w.player(static_cast<int>(i));
    if (s.team == agents_[agent].team && s.unum == agents_[agent].unum) return s;
  }
  return w.player(0);
}

bool SkillArena::Kickable(int agent) {
  const Truth t = Look();
  auto it = t.players.find({agents_[agent].team, agents_[agent].unum});
  if (it == t.players.end()) return false;
  return (t.ball_pos - it->second.pos).norm() <= 0.3 + 0.085 + 0.7;
}

void SkillArena::Step() {
  if (!status_.ok()) return;
  std::optional<Truth> truth;  // looked up once, when some agent has seen
  std::vector<agent::ServerConnection*> active;
  for (Agent& a : agents_) {
    active.push_back(a.connection);
    absl::StatusOr<std::vector<protocol::ServerMessage>> messages = a.connection->Receive();
    if (!Note(messages.status())) return;
    bool saw = false;
    for (const protocol::ServerMessage& m : *messages) {
      a.wm.Update(m);
      saw |= std::holds_alternative<protocol::See>(m);
    }
    // Ground-truth errors right after a see, while the world is still in the state the
    // see described.
    if (saw && a.wm.self().localized) {
      if (!truth) truth = Look();
      auto it = truth->players.find({a.team, a.unum});
      if (it != truth->players.end()) {
        a.localization_errors.push_back((a.wm.self().pos - it->second.pos).norm());
      }
      const std::optional<agent::Estimate>& ball = a.wm.ball();
      if (ball && ball->seen_time == truth->time && (ball->pos - a.wm.self().pos).norm() < 20) {
        a.ball_velocity_errors.push_back((ball->vel - truth->ball_vel).norm());
      }
    }
    std::vector<protocol::PlayerCommand> commands = a.agenda.Step(a.wm, &a.finished);
    a.wm.NoteSent(commands);
    if (!Note(a.connection->Send(commands))) return;
  }
  Note(field_->FinishCycle(active));
}

namespace {

// A trial's outcome, unless its arena met an error on the way.
absl::StatusOr<bool> Outcome(const SkillArena& arena, bool success) {
  MURAL_RETURN_IF_ERROR(arena.status());
  return success;
}

// An arena on `field`, or on a fresh in-process world with `seed`.
std::unique_ptr<SkillArena> MakeArena(uint64_t seed, Field* field) {
  return field ? std::make_unique<SkillArena>(field) : std::make_unique<SkillArena>(seed);
}

}  // namespace

absl::StatusOr<bool> PassTrial(uint64_t seed, double distance, bool opponent_near_lane,
                               Field* field) {
  Random r(seed);
  const Leg leg = OnPitchLeg(r, [&] { return distance; });
  const Vec2 from = leg.from, to = leg.to;
  const double lane = leg.heading;
  std::unique_ptr<SkillArena> owned = MakeArena(seed, field);
  SkillArena& arena = *owned;
  const double facing = Deg(lane) + r.Uniform(-20, 20);
  const int passer = arena.AddAgent("Ref", from, facing);
  const int receiver = arena.AddAgent("Ref", to, Deg(lane + kPi));
  int opponent = -1;
  if (opponent_near_lane) {
    const double side = r.Uniform(0, 1) < 0.5 ? -1 : 1;
    const Vec2 mid = (from + to) / 2 + Polar(3.0, lane + side * kPi / 2);
    opponent = arena.AddAgent("Opp", mid, Deg(lane - side * kPi / 2));
  }
  MURAL_RETURN_IF_ERROR(arena.status());  // an agent may be missing (-1)
  arena.PlaceBall(from + Polar(0.5, facing * kPi / 180));
  arena.Start();
  arena.Run(3);  // first sightings
  // The receiver as the passer sees it: by number, or (beyond 20 m the server often leaves
  // the number out) the teammate nearest where the scenario put the receiver, as a plan's
  // region would tell the agent.
  const agent::PlayerEstimate* mate = arena.model(passer).Teammate(arena.unum(receiver));
  if (!mate) {
    double best = 5.0;
    for (const agent::PlayerEstimate* p : arena.model(passer).Teammates()) {
      if ((p->pos - to).norm() < best) {
        best = (p->pos - to).norm();
        mate = p;
      }
    }
  }
  if (!mate) return Outcome(arena, false);  // the passer must see its receiver
  arena.agenda(passer).Push(std::make_unique<agent::PassBall>(mate->pos));
  for (int cycle = 0; cycle < 80; ++cycle) {
    arena.Step();
    if (opponent >= 0 && arena.Kickable(opponent)) return Outcome(arena, false);
    if (arena.Kickable(receiver)) return Outcome(arena, true);
  }
  return Outcome(arena, false);
}

absl::StatusOr<bool> InterceptTrial(uint64_t seed, Field* field) {
  Random r(seed);
  const Vec2 me(r.Uniform(-30, 30), r.Uniform(-20, 20));
  const double from_angle = r.Uniform(-kPi, kPi);
  const Vec2 start = me + Polar(r.Uniform(10, 20), from_angle);
  const Vec2 aim = me + Polar(r.Uniform(-6, 6), from_angle + kPi / 2);
  const Vec2 vel = (aim - start).normalized() * r.Uniform(1.2, 2.0);
  std::unique_ptr<SkillArena> owned = MakeArena(seed, field);
  SkillArena& arena = *owned;
  const int a = arena.AddAgent("Ref", me, Deg(from_angle) + r.Uniform(-40, 40));
  if (a < 0) return arena.status();
  arena.PlaceBall(start, vel);
  arena.Start();
  arena.Run(2);
  arena.agenda(a).Push(std::make_unique<agent::InterceptBall>(60));
  for (int cycle = 0; cycle < 60; ++cycle) {
    if (arena.Kickable(a)) return Outcome(arena, true);
    arena.Step();
  }
  return Outcome(arena, arena.Kickable(a));
}

absl::StatusOr<bool> DribbleTrial(uint64_t seed, int* cycles, Field* field, double end_speed) {
  Random r(seed);
  const Leg leg = OnPitchLeg(r, [&] { return r.Uniform(10, 15); });
  const Vec2 me = leg.from, goal = leg.to;
  const double heading = leg.heading;
  std::unique_ptr<SkillArena> owned = MakeArena(seed, field);
  SkillArena& arena = *owned;
  const int a = arena.AddAgent("Ref", me, Deg(heading) + r.Uniform(-30, 30));
  if (a < 0) return arena.status();
  arena.PlaceBall(me + Polar(0.5, heading));
  arena.Start();
  arena.Run(3);
  arena.agenda(a).Push(
      std::make_unique<agent::DribbleBall>(std::vector<Vec2>{goal}, 1.5, 150, end_speed));
  for (int cycle = 1; cycle <= 150; ++cycle) {
    arena.Step();
    for (const std::string& f : arena.finished(a)) {
      if (f == "dribble-ball:ok") {
        *cycles = cycle;
        return Outcome(arena, (arena.Look().ball_pos - goal).norm() < 2.0);
      }
      if (f == "dribble-ball:failed") return Outcome(arena, false);
    }
  }
  return Outcome(arena, false);
}

absl::StatusOr<SkillFigures> RunSkillBench(int trials, uint64_t seed, Field* field) {
  SkillFigures f;
  // Localization and ball velocity: a standing agent watching a rolling ball; errors are
  // taken right after each see, against the world's state that see described.
  std::vector<double> loc, vel;
  for (int t = 0; t < trials; ++t) {
    Random r(seed + t);
    const Vec2 me(r.Uniform(-45, 45), r.Uniform(-28, 28));
    const double body = r.Uniform(-180, 180);
    std::unique_ptr<SkillArena> owned = MakeArena(seed + t, field);
    SkillArena& arena = *owned;
    const int a = arena.AddAgent("Ref", me, body);
    if (a < 0) return arena.status();
    const Vec2 ball = me + Polar(r.Uniform(3, 15), body * kPi / 180 + r.Uniform(-0.5, 0.5));
    arena.PlaceBall(ball, Polar(r.Uniform(0.3, 1.5), r.Uniform(-kPi, kPi)));
    arena.Start();
    arena.agenda(a).Push(std::make_unique<agent::GotoPosition>(me, 100.0));  // stand still
    arena.Run(12);
    MURAL_RETURN_IF_ERROR(arena.status());
    loc.insert(loc.end(), arena.localization_errors(a).begin(), arena.localization_errors(a).end());
    vel.insert(vel.end(), arena.ball_velocity_errors(a).begin(),
               arena.ball_velocity_errors(a).end());
  }
  if (!loc.empty()) {
    std::sort(loc.begin(), loc.end());
    double sum = 0;
    for (double e : loc) sum += e;
    f.localization_error_mean_m = sum / loc.size();
    f.localization_error_p95_m = loc[std::min(loc.size() - 1, loc.size() * 95 / 100)];
  }
  if (!vel.empty()) {
    double sum = 0;
    for (double e : vel) sum += e;
    f.ball_velocity_error_mean = sum / vel.size();
  }
  int ok10 = 0, ok20 = 0, ok30 = 0, ok20o = 0, intercepts = 0, dribbles = 0;
  int64_t dribble_cycles = 0;
  for (int t = 0; t < trials; ++t) {
    MURAL_ASSIGN_OR_RETURN(const bool pass10, PassTrial(seed + 1000 + t, 10, false, field));
    MURAL_ASSIGN_OR_RETURN(const bool pass20, PassTrial(seed + 2000 + t, 20, false, field));
    MURAL_ASSIGN_OR_RETURN(const bool pass30, PassTrial(seed + 3000 + t, 30, false, field));
    MURAL_ASSIGN_OR_RETURN(const bool pass20o, PassTrial(seed + 4000 + t, 20, true, field));
    MURAL_ASSIGN_OR_RETURN(const bool intercepted, InterceptTrial(seed + 5000 + t, field));
    ok10 += pass10;
    ok20 += pass20;
    ok30 += pass30;
    ok20o += pass20o;
    intercepts += intercepted;
    int cycles = 0;
    MURAL_ASSIGN_OR_RETURN(const bool dribbled, DribbleTrial(seed + 6000 + t, &cycles, field));
    if (dribbled) {
      ++dribbles;
      dribble_cycles += cycles;
    }
  }
  const double n = std::max(1, trials);
  f.pass_completion_10m = ok10 / n;
  f.pass_completion_20m = ok20 / n;
  f.pass_completion_30m = ok30 / n;
  f.pass_completion_20m_one_opponent = ok20o / n;
  f.interception_success = intercepts / n;
  f.dribble_success = dribbles / n;
  f.dribble_mean_cycles = dribbles > 0 ? static_cast<double>(dribble_cycles) / dribbles : 0;
  return f;
}

}  // namespace mural::arena
