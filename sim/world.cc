#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "base/random.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/field.h"

namespace mural::sim {
namespace {

using protocol::kPitchHalfLength;
using protocol::kPitchHalfWidth;
using protocol::Landmark;
using protocol::Landmarks;
using protocol::Line;
using protocol::Lines;
using protocol::ObjectName;
using protocol::PlayerCommand;
using protocol::SeenObject;
using protocol::TrainerCommand;
using protocol::ViewQuality;
using protocol::ViewWidth;

constexpr double kPi = 3.14159265358979323846;
constexpr double kEpsilon = 1e-10;

constexpr const char* kPlayModeNames[] = {
    "before_kick_off", "time_over",   "play_on",     "kick_off_l",  "kick_off_r",
    "kick_in_l",       "kick_in_r",   "free_kick_l", "free_kick_r", "corner_kick_l",
    "corner_kick_r",   "goal_kick_l", "goal_kick_r", "goal_l",      "goal_r",
    "drop_ball",       "offside_l",   "offside_r",
};

double Quantize(double v, double q) { return std::rint(v / q) * q; }

// A value the player reads, quantised to q (0.1, 0.02 or 0.01): the server's rint(v / q)
// steps, divided by 1 / q instead of multiplied by q. The server prints rint(v / q) * q
// with 6 significant digits (12.3 for 12.300000000000001), and a client reads that text;
// the division gives the very double the text parses to, so an in-process player reads
// what a player over UDP reads, bit for bit.
double QuantizeAsRead(double v, double q) { return std::rint(v / q) / std::round(1.0 / q); }

// The server's log-quantised distance (facts sheet §4.3), then one decimal.
double QuantizedDistance(double d, double q) {
  return QuantizeAsRead(std::exp(Quantize(std::log(d + kEpsilon), q)), 0.1);
}

double Clamp(double v, double lo, double hi) { return std::max(lo, std::min(hi, v)); }

Vec2 Polar(double r, double theta) { return Vec2(r * std::cos(theta), r * std::sin(theta)); }
// The server's PVector::th(): 0 for a zero vector, negative zeros included, where atan2
// gives +-180 degrees for (-0, +-0).
double Angle(const Vec2& v) {
  return v.x() == 0.0 && v.y() == 0.0 ? 0.0 : std::atan2(v.y(), v.x());
}

// Directions in see messages: rounded degrees from protocol 7, truncated before.
// They are integers, so never "-0".
double ReportedDirection(double rad, int version) {
  const double deg = Rad2Deg(rad);
  return static_cast<int>(version >= 7 ? std::rint(deg) : std::trunc(deg));
}

// The look's body and neck: rounded integer degrees.
double LookDegrees(double rad) { return static_cast<int>(std::rint(Rad2Deg(rad))); }

double ViewWidthFactor(ViewWidth w) {
  switch (w) {
    case ViewWidth::kNarrow:
      return 0.5;
    case ViewWidth::kNormal:
      return 1.0;
    case ViewWidth::kWide:
      return 2.0;
  }
  return 1.0;
}

// The commands of which the server takes one a cycle; later ones in the cycle drop.
bool IsBodyCommand(PlayerCommand::Kind k) {
  using K = PlayerCommand::Kind;
  return k == K::kDash || k == K::kTurn || k == K::kKick || k == K::kMove || k == K::kCatch ||
         k == K::kTackle;
}

// The change fields of a seen object at offset `rel` (distance a); rel_v: its velocity
// relative to the observer. An exactly zero direction change prints as "0" (the server
// keeps 0 as 0; a tiny negative one rounds to "-0"). An object at distance 0 (a flag the
// player stands on) has changes 0 and 0 (QuantizeObservation::calcVel), not none.
void SetChange(SeenObject& o, const Vec2& rel, double a, const Vec2& rel_v) {
  if (a <= 0) {
    o.dist_chg = 0.0;
    o.dir_chg = 0.0;
    return;
  }
  const Vec2 e = rel / a;
  const double dist_chg = rel_v.dot(e);
  const double dir_chg = Rad2Deg((rel_v.y() * e.x() - rel_v.x() * e.y()) / a);
  o.dir_chg = dir_chg == 0 ? 0.0 : QuantizeAsRead(dir_chg, 0.1);
  // The distance (tenths) times the relative change (fiftieths), as the integer count of
  // 1/500 it is: what the server's product prints as (at most 6 digits) reads back as.
  o.dist_chg = std::rint(*o.dist * 10) * std::rint(dist_chg / a / 0.02) / 500;
}

}  // namespace

const char* PlayModeName(PlayMode m) { return kPlayModeNames[static_cast<int>(m)]; }

std::optional<PlayMode> PlayModeFromName(const std::string& name) {
  for (size_t i = 0; i < std::size(kPlayModeNames); ++i) {
    if (name == kPlayModeNames[i]) return static_cast<PlayMode>(i);
  }
  return std::nullopt;
}

double NormalizeAngle(double rad) {
  while (rad > kPi) rad -= 2 * kPi;
  while (rad <= -kPi) rad += 2 * kPi;
  return rad;
}

double ServerNormalizeAngle(double rad) {
  if (std::fabs(rad) > 2 * kPi) rad = std::fmod(rad, 2 * kPi);
  if (rad < -kPi) rad += 2 * kPi;
  if (rad > kPi) rad -= 2 * kPi;
  return rad;
}

World::World(const ServerParams& params, uint64_t seed, Options options)
    : params_(params),
      options_(options),
      types_(DrawPlayerTypes(params, seed)),
      rng_state_(seed ^ 0x6a09e667f3bcc909ULL) {}

// splitmix64 (base/random.h): the same on every platform (std:: distributions are not).
double World::Uniform() {
  const uint64_t z = SplitMix64(rng_state_);
  rng_state_ += kSplitMixGamma;
  return UnitInterval(z);
}

protocol::ServerMessage World::ChangePlayerType(const std::string& team, int unum, int type) {
  // The trainer's substitution, with rcssserver's replies (Coach::change_player_type): the
  // player gets the type and fresh stamina, and every player hears of it (teammates the
  // type, opponents only the uniform number).
  auto reply = [](protocol::Reply::Kind kind, std::string text) {
    return protocol::ServerMessage(protocol::Reply{kind, std::move(text)});
  };
  if (team.empty() || (team != left_team_ && team != right_team_)) {
    return reply(protocol::Reply::Kind::kWarning, "no_team_found");
  }
  if (type < 0 || type >= static_cast<int>(types_.size())) {
    return reply(protocol::Reply::Kind::kError, "out_of_range_player_type");
  }
  Player* target = nullptr;
  for (Player& p : players_) {
    if (p.state.team == team && p.state.unum == unum) target = &p;
  }
  if (!target) return reply(protocol::Reply::Kind::kWarning, "no_such_player");
  PlayerState& s = target->state;
  s.type = type;
  s.stamina = params_.stamina_max;
  s.recovery = 1.0;
  s.effort = types_[type].effort_max;
  for (Player& p : players_) {
    p.outbox.push_back(protocol::ServerMessage(protocol::ServerParamText{
        p.state.team == team ? absl::StrCat("(change_player_type ", unum, " ", type, ")")
                             : absl::StrCat("(change_player_type ", unum, ")")}));
  }
  return reply(protocol::Reply::Kind::kOk,
               absl::StrCat("change_player_type ", team, " ", unum, " ", type));
}

void World::Recover(PlayerState& s) const {
  s.stamina = params_.stamina_max;
  s.effort = params_.effort_init;
  s.recovery = params_.recover_init;
  s.capacity = params_.stamina_capacity;
}

absl::StatusOr<int> World::Connect(const std::string& team, bool goalie, int version) {
  if (team.empty() || team.size() > 15) return absl::InvalidArgumentError("illegal_teamname");
  protocol::Side side;
  if (left_team_.empty() || left_team_ == team) {
    left_team_ = team;
    side = protocol::Side::kLeft;
  } else if (right_team_.empty() || right_team_ == team) {
    right_team_ = team;
    side = protocol::Side::kRight;
  } else {
    return absl::ResourceExhaustedError("no_more_team");
  }
  int count = 0;
  for (const Player& p : players_) {
    if (p.state.team != team) continue;
    ++count;
    if (goalie && p.state.goalie) {
      return absl::ResourceExhaustedError("no_more_player_or_goalie_or_illegal_client_version");
    }
  }
  if (count >= 11) {
    return absl::ResourceExhaustedError("no_more_player_or_goalie_or_illegal_client_version");
  }
  Player p;
  p.state.team = team;
  p.state.side = side;
  p.state.unum = count + 1;
  p.state.goalie = goalie;
  p.state.version = version;
  // Players wait off the pitch until moved, as the server places them.
  p.state.pos = Vec2(-3.0 * (count + 1), side == protocol::Side::kLeft ? -37.0 : 37.0);
  Recover(p.state);
  players_.push_back(std::move(p));
  const int id = static_cast<int>(players_.size() - 1);
  // rcssserver senses a player the moment it connects: sense_body of the current cycle
  // (sense_body 0 before kick-off), before any think (facts §7; issue 17).
  players_.back().outbox.push_back(SenseBody(id));
  return id;
}

absl::Status World::Command(int id, const PlayerCommand& cmd) {
  if (id < 0 || id >= static_cast<int>(players_.size())) {
    return absl::NotFoundError("no such player");
  }
  Player& p = players_[id];
  PlayerState& s = p.state;
  if (IsBodyCommand(cmd.kind)) {
    if (p.body_done) return absl::OkStatus();  // one body command per cycle; later ones drop
    p.body_done = true;
  }
  using K = PlayerCommand::Kind;
  switch (cmd.kind) {
    case K::kDash:
      p.dash_power = cmd.a;
      p.dash_dir = cmd.has_b ? cmd.b : 0;
      p.dash_pending = true;
      ++s.dash_count;
      break;
    case K::kTurn:
      ApplyTurn(s, cmd.a);
      ++s.turn_count;
      break;
    case K::kTurnNeck:
      if (p.neck_done) break;  // one turn_neck per cycle, too
      p.neck_done = true;
      ApplyTurnNeck(s, cmd.a);
      ++s.turn_neck_count;
      break;
    case K::kKick:
      if (Kick(p, cmd.a, cmd.b)) ++s.kick_count;
      break;
    case K::kMove:
      ApplyMove(s, cmd.a, cmd.b);
      ++s.move_count;
      break;
    case K::kCatch:
      ++s.catch_count;  // catching is not simulated for these scenarios: never succeeds
      break;
    case K::kTackle:
      break;
    case K::kChangeView:
      if (p.view_done) break;  // and one change_view
      p.view_done = true;
      s.view_width = cmd.width;
      if (cmd.quality) s.view_quality = *cmd.quality;
      ++s.change_view_count;
      break;
    case K::kSay:
      ++s.say_count;
      break;
    case K::kAttentionTo:
    case K::kPointTo:
    case K::kSenseBody:
    case K::kDone:
    case K::kBye:
    case K::kSynchSee:
    case K::kScore:
    case K::kEar:
      break;
  }
  return absl::OkStatus();
}

void World::ApplyTurn(PlayerState& s, double moment) {
  moment = Clamp(moment, params_.minmoment, params_.maxmoment);
  const double noise = 1.0 + (2 * Uniform() - 1) * params_.player_rand;
  s.body = NormalizeAngle(s.body + noise * Deg2Rad(moment) /
                                       (1.0 + TypeOf(s).inertia_moment * s.vel.norm()));
}

void World::ApplyTurnNeck(PlayerState& s, double moment) const {
  moment = Clamp(moment, params_.minneckmoment, params_.maxneckmoment);
  s.neck =
      Clamp(s.neck + Deg2Rad(moment), Deg2Rad(params_.minneckang), Deg2Rad(params_.maxneckang));
}

void World::ApplyMove(PlayerState& s, double x, double y) {
  // Players may only move themselves before kick-off or after a goal.
  if (play_mode_ != PlayMode::kBeforeKickOff && play_mode_ != PlayMode::kGoalL &&
      play_mode_ != PlayMode::kGoalR) {
    return;
  }
  const double sign = s.side == protocol::Side::kLeft ? 1.0 : -1.0;
  s.pos = Vec2(sign * x, sign * y);
  s.vel.setZero();
  s.accel.setZero();
  ResolveCollisions();
}

bool World::Kick(Player& p, double power, double dir_deg) {
  PlayerState& s = p.state;
  if (play_mode_ == PlayMode::kBeforeKickOff || play_mode_ == PlayMode::kTimeOver ||
      play_mode_ == PlayMode::kGoalL || play_mode_ == PlayMode::kGoalR) {
    return false;
  }
  const PlayerType& type = TypeOf(s);
  const Vec2 rel = ball_.pos - s.pos;
  const double kickable = type.player_size + params_.ball_size + type.kickable_margin;
  if (rel.norm() > kickable) return false;
  power = Clamp(power, params_.minpower, params_.maxpower);
  const double dir = Deg2Rad(Clamp(dir_deg, params_.minmoment, params_.maxmoment));
  const double dir_diff = std::fabs(NormalizeAngle(Angle(rel) - s.body));
  const double dist_ball = rel.norm() - type.player_size - params_.ball_size;
  const double eff = power * type.kick_power_rate *
                     (1.0 - 0.25 * dir_diff / kPi - 0.25 * dist_ball / type.kickable_margin);
  Vec2 accel = Polar(eff, s.body + dir);
  if (type.kick_rand > 0) {
    const double pos_rate = 0.5 + 0.25 * (dir_diff / kPi + dist_ball / type.kickable_margin);
    const double speed_rate =
        0.5 + 0.5 * (ball_.vel.norm() / (params_.ball_speed_max * params_.ball_decay));
    const double max_rand = type.kick_rand * (power / params_.maxpower) * (pos_rate + speed_rate);
    accel += Polar(max_rand * Uniform(), kPi * (2 * Uniform() - 1));
  }
  ball_.accel += accel;
  s.kicked_this_cycle = true;
  last_kicker_side_ = s.side == protocol::Side::kLeft ? 1 : -1;
  return true;
}

void World::ApplyDash(Player& p) {
  PlayerState& s = p.state;
  double power = Clamp(p.dash_power, params_.min_dash_power, params_.max_dash_power);
  double dir = Clamp(p.dash_dir, params_.min_dash_angle, params_.max_dash_angle);
  if (params_.dash_angle_step > 0)
    dir = params_.dash_angle_step * std::rint(dir / params_.dash_angle_step);
  // Stamina: forward power costs itself, backward (only if min_dash_power < 0) twice.
  const bool back = power < 0;
  double cost = back ? -2 * power : power;
  cost = std::min(cost, s.stamina + TypeOf(s).extra_stamina);
  s.stamina = std::max(0.0, s.stamina - cost);
  power = back ? -cost / 2 : cost;
  const double a = std::fabs(dir);
  double rate = a <= 90
                    ? params_.side_dash_rate + (1 - params_.side_dash_rate) * (1 - a / 90)
                    : params_.back_dash_rate -
                          (params_.back_dash_rate - params_.side_dash_rate) * (1 - (a - 90) / 90);
  rate = Clamp(rate, 0, 1);
  const double accel = std::fabs(s.effort * power * rate * TypeOf(s).dash_power_rate);
  const double heading = s.body + Deg2Rad(dir) + (power < 0 ? kPi : 0);
  s.accel += Polar(accel, heading);
}

void World::MoveObject(Vec2& pos, Vec2& vel, Vec2& accel, double accel_max, double speed_max,
                       double rand, double decay) {
  // The acceleration is added even when it is zero, as the server does: that turns a
  // velocity of -0 (a standing player's after a collision, 0 * -0.1) back into +0, which
  // the trainer's look prints differently (traces-v15-noise-off-2.txt, kick_moving_ball:
  // "-0 -0" in the cycle of the collision, "0 0" the cycle after).
  const double a = accel.norm();
  if (a > accel_max) accel *= accel_max / a;
  vel += accel;
  if (a > 0) {
    const double v = vel.norm();
    if (v > speed_max) vel *= speed_max / v;
  }
  if (rand > 0) {
    const double r = rand * vel.norm() * Uniform();
    vel += Polar(r, kPi * (2 * Uniform() - 1));
  }
  pos += vel;
  vel *= decay;
  accel.setZero();
}

void World::ResolveCollisions() {
  const double ball_r = params_.ball_size, player_r = params_.player_size;
  // Objects that collide in this resolution (the sense_body flags persist for the cycle,
  // but the velocity bounce applies once, here).
  std::vector<bool> hit(players_.size(), false);
  bool ball_hit = false;
  for (int pass = 0; pass < 10; ++pass) {
    const size_t n = players_.size();
    std::vector<Vec2> sum(n + 1, Vec2::Zero());
    std::vector<int> count(n + 1, 0);
    bool any = false;
    auto push = [&](size_t i, const Vec2& target) {
      sum[i] += target;
      ++count[i];
    };
    auto pos_of = [&](size_t i) -> Vec2& { return i == n ? ball_.pos : players_[i].state.pos; };
    for (size_t i = 0; i < n; ++i) {
      PlayerState& a = players_[i].state;
      // Ball-player.
      const Vec2 d = ball_.pos - a.pos;
      const double dist = d.norm();
      if (dist < ball_r + player_r) {
        any = true;
        a.collided_ball = true;
        hit[i] = true;
        ball_hit = true;
        const Vec2 dir = dist > 0 ? Vec2(d / dist) : Vec2(1, 0);
        const double need = ball_r + player_r;
        if (play_mode_ == PlayMode::kPlayOn) {
          const Vec2 mid = (ball_.pos + a.pos) / 2;
          push(n, mid + dir * (need / 2 + kEpsilon));
          push(i, mid - dir * (need / 2 + kEpsilon));
        } else {
          push(i, ball_.pos - dir * (need + kEpsilon));
        }
      }
      // Player-player.
      for (size_t j = i + 1; j < n; ++j) {
        PlayerState& b = players_[j].state;
        const Vec2 e = b.pos - a.pos;
        const double de = e.norm();
        if (de >= 2 * player_r) continue;
        any = true;
        a.collided_player = b.collided_player = true;
        hit[i] = hit[j] = true;
        const Vec2 dir = de > 0 ? Vec2(e / de) : Polar(1, kPi * (2 * Uniform() - 1));
        const Vec2 mid = (a.pos + b.pos) / 2;
        push(i, mid - dir * (player_r + kEpsilon));
        push(j, mid + dir * (player_r + kEpsilon));
      }
    }
    if (!any) break;
    for (size_t i = 0; i <= n; ++i) {
      if (count[i] > 0) pos_of(i) = sum[i] / count[i];
    }
  }
  for (size_t i = 0; i < players_.size(); ++i) {
    if (hit[i]) players_[i].state.vel *= -0.1;
  }
  if (ball_hit && play_mode_ == PlayMode::kPlayOn) ball_.vel *= -0.1;
}

void World::Referee() {
  if (play_mode_ != PlayMode::kPlayOn) return;
  const Vec2& b = ball_.pos;
  const double half_goal = params_.goal_width / 2;
  if (std::fabs(b.x()) > kPitchHalfLength + params_.ball_size) {
    const bool right = b.x() > 0;
    if (std::fabs(b.y()) < half_goal && std::fabs(b.x()) < kPitchHalfLength + 2.44 + 0.085) {
      SetPlayMode(right ? PlayMode::kGoalL : PlayMode::kGoalR);
      ++(right ? score_left_ : score_right_);
    } else if ((right && last_kicker_side_ == -1) || (!right && last_kicker_side_ == 1)) {
      SetPlayMode(right ? PlayMode::kCornerKickL : PlayMode::kCornerKickR);
    } else {
      SetPlayMode(right ? PlayMode::kGoalKickR : PlayMode::kGoalKickL);
    }
  } else if (std::fabs(b.y()) > kPitchHalfWidth + params_.ball_size) {
    SetPlayMode(last_kicker_side_ == 1 ? PlayMode::kKickInR : PlayMode::kKickInL);
    ball_.pos.y() = std::copysign(kPitchHalfWidth, b.y());
  } else {
    return;
  }
  ball_.vel.setZero();
  ball_.accel.setZero();
}

void World::UpdateStamina(PlayerState& s) {
  const double max = params_.stamina_max;
  if (s.stamina <= params_.recover_dec_thr * max) {
    s.recovery = std::max(params_.recover_min, s.recovery - params_.recover_dec);
  }
  if (s.stamina <= params_.effort_dec_thr * max) {
    s.effort = std::max(TypeOf(s).effort_min, s.effort - params_.effort_dec);
  }
  if (s.stamina >= params_.effort_inc_thr * max) {
    s.effort = std::min(TypeOf(s).effort_max, s.effort + params_.effort_inc);
  }
  double inc = std::min(s.recovery * TypeOf(s).stamina_inc_max, max - s.stamina);
  if (params_.stamina_capacity >= 0) {
    inc = std::min(inc, s.capacity);
    s.capacity -= inc;
  }
  s.stamina += inc;
}

int World::VisualPeriodTicks(const PlayerState& s) const {
  // send_step (150 ms) in ticks of a quarter send_step, scaled by view width and quality.
  double ticks = 4 * ViewWidthFactor(s.view_width);
  if (s.view_quality == ViewQuality::kLow) ticks /= 2;
  return std::max(1, static_cast<int>(std::lround(ticks)));
}

void World::VisualTicks(int ticks) {
  for (size_t i = 0; i < players_.size(); ++i) {
    Player& p = players_[i];
    const int period = VisualPeriodTicks(p.state);
    for (int t = 0; t < ticks; ++t) {
      if (++p.visual_count >= period) {
        p.visual_count = 0;
        p.outbox.push_back(See(static_cast<int>(i)));
      }
    }
  }
}

void World::Step() {
  // The visual tick that falls after the players' (done) for this cycle: what it sends
  // carries this cycle's time and the state the cycle's commands left (a neck turned, a
  // view changed), and reaches the player before the next sense_body. See the tick table
  // below.
  VisualTicks(1);
  Advance();
  // Visual ticks come every 37.5 ms, 8 in each 300 ms, and rcssserver's synch timer
  // (SyncTimer::run: a step at 100, 200 and 300 ms, think at 60, 160 and 260 ms, visuals at
  // multiples of 37.5 ms taken on its 10 ms clock: 40, 80, 120, 150, 190, 230, 270, 300)
  // puts 2, 2 and 1 of them between a cycle's sense_body and its think, and one after
  // the think (sent at the start of the next Step). The recordings show the late ones:
  // traces-v15-noise-off-2.txt, see_3, lists "(see 410" after p0's commands for 410 and
  // before "(sense_body 411".
  static constexpr int kTicksBeforeThink[3] = {2, 2, 1};
  VisualTicks(kTicksBeforeThink[(steps_ - 1 + options_.window_phase) % 3]);
}

std::string PlayerTypeText(const PlayerType& type, const ServerParams& params, size_t fields_sent) {
  std::string out = absl::StrCat("(player_type (id ", type.id, ")");
  const auto fields = PlayerTypeFields(type, params);
  for (size_t i = 0; i < std::min(fields_sent, fields.size()); ++i) {
    absl::StrAppend(&out, "(", fields[i].first, " ", protocol::FormatNumber(fields[i].second), ")");
  }
  return out + ")";
}

bool IsStepTick(int tick) { return tick % 10 == 0; }

bool IsVisualTick(int tick) {
  // The c-th visual tick of a sequence comes at the first multiple of 10 ms at or after
  // c * 37.5 ms (StandardTimer::run).
  for (int c = 1; c <= 8; ++c) {
    if (tick == (c * 375 + 99) / 100) return true;
  }
  return false;
}

void World::VisualTick() { VisualTicks(1); }

void World::Advance() {
  for (Player& p : players_) {
    // The step commits the cycle's turns (Player::turnImpl / updateAngle, before kick-off
    // too): from now on sees show them.
    p.state.committed_body = p.state.body;
    p.state.committed_neck = p.state.neck;
    if (p.dash_pending) ApplyDash(p);
    p.dash_pending = false;
    p.body_done = p.neck_done = p.view_done = false;
    p.state.collided_ball = p.state.collided_player = false;
    p.state.kicked_last_step = p.state.kicked_this_cycle;
    p.state.kicked_this_cycle = false;
  }
  const bool frozen = play_mode_ == PlayMode::kBeforeKickOff;
  if (frozen) {
    ball_.vel.setZero();
    ball_.accel.setZero();
    for (Player& p : players_) {
      p.state.vel.setZero();
      p.state.accel.setZero();
    }
  } else if (play_mode_ != PlayMode::kTimeOver) {
    // The server moves objects in a random order; the order only matters through the
    // random draws, so a fixed order keeps the world deterministic just the same.
    MoveObject(ball_.pos, ball_.vel, ball_.accel, params_.ball_accel_max, params_.ball_speed_max,
               params_.ball_rand, params_.ball_decay);
    for (Player& p : players_) {
      PlayerState& s = p.state;
      const PlayerType& type = TypeOf(s);
      MoveObject(s.pos, s.vel, s.accel, params_.player_accel_max, type.player_speed_max,
                 params_.player_rand, type.player_decay);
    }
    ++time_;
  }
  ResolveCollisions();
  if (options_.referee) Referee();
  for (Player& p : players_) UpdateStamina(p.state);
  ++steps_;

  // Every cycle ends with each player's sense_body.
  for (size_t i = 0; i < players_.size(); ++i) {
    players_[i].outbox.push_back(SenseBody(static_cast<int>(i)));
  }
}

void World::SetPlayMode(PlayMode m) {
  if (m == play_mode_) return;
  play_mode_ = m;
  // The referee announces every change to every player at once, as the server does.
  for (Player& p : players_) {
    p.outbox.push_back(protocol::ServerMessage(protocol::Hear{time_, "referee", PlayModeName(m)}));
  }
}

std::vector<protocol::ServerMessage> World::TakeMessages(int id) {
  std::vector<protocol::ServerMessage> out;
  out.swap(players_[id].outbox);
  return out;
}

protocol::SenseBody World::SenseBody(int id) const {
  const PlayerState& s = players_[id].state;
  protocol::SenseBody sb;
  sb.time = time_;
  sb.view_quality = s.view_quality;
  sb.view_width = s.view_width;
  sb.stamina = s.stamina;
  sb.effort = s.effort;
  sb.capacity = s.capacity;
  sb.speed = QuantizeAsRead(s.vel.norm(), 0.01);
  sb.speed_dir = static_cast<int>(Rad2Deg(ServerNormalizeAngle(Angle(s.vel) - (s.body + s.neck))));
  sb.head_angle = static_cast<int>(Rad2Deg(s.neck));
  sb.kick = s.kick_count;
  sb.dash = s.dash_count;
  sb.turn = s.turn_count;
  sb.say = s.say_count;
  sb.turn_neck = s.turn_neck_count;
  sb.catch_count = s.catch_count;
  sb.move = s.move_count;
  sb.change_view = s.change_view_count;
  sb.collision_ball = s.collided_ball;
  sb.collision_player = s.collided_player;
  return sb;
}

// Where an object lies for an observer: its offset and distance, its direction from the
// gaze, and whether it is in the view cone or (outside it) in the close range that
// reports it nameless.
struct World::Sighting {
  Vec2 rel;
  double dist;
  double dir;
  bool in_cone;
  bool close;
};

// The observer the steps of See share: who looks, along which gaze, how wide and how well.
struct World::Viewer {
  int id;
  const PlayerState& me;
  double gaze;       // body + neck, radians
  double half_cone;  // half the view width, radians
  bool high;         // high quality: distances (and changes) are reported
  int version;       // the observer's protocol version
  double max_observation_length, visible_distance;

  Sighting Sight(const Vec2& pos) const {
    const Vec2 rel = pos - me.pos;
    const double a = rel.norm();
    const double dir = ServerNormalizeAngle(Angle(rel) - gaze);
    return {rel, a, dir, std::fabs(dir) < half_cone && a < max_observation_length,
            a <= visible_distance};
  }

  // What a see tells of any object in the close range outside the cone (the caller gives
  // it its nameless kind): distance and direction.
  void ReportClose(const Sighting& at, double quantize_step, SeenObject* o) const {
    o->dist = QuantizedDistance(at.dist, quantize_step);
    o->dir = ReportedDirection(at.dir, version);
  }
};

void World::ReportInCone(const Viewer& v, const Sighting& at, double quantize_step, const Vec2& vel,
                         SeenObject* o) {
  o->dir = ReportedDirection(at.dir, v.version);
  if (!v.high) return;
  o->dist = QuantizedDistance(at.dist, quantize_step);
  if (Survives(*o->dist, params_.unum_far_length, params_.unum_too_far_length)) {
    SetChange(*o, at.rel, at.dist, Vec2(vel - v.me.vel));
  }
}

protocol::See World::See(int id) {
  const PlayerState& me = players_[id].state;
  const Viewer v{id,
                 me,
                 me.committed_body + me.committed_neck,
                 Deg2Rad(params_.visible_angle * ViewWidthFactor(me.view_width)) / 2,
                 me.view_quality == ViewQuality::kHigh,
                 me.version,
                 params_.max_observation_length,
                 params_.visible_distance};
  protocol::See see;
  see.time = time_;
  // In the server's order, which the draws of the random identification follow too.
  SeeLandmarks(v, &see);
  SeeBall(v, &see);
  SeePlayers(v, &see);
  SeeLines(v, &see);
  return see;
}

bool World::Survives(double d, double near, double far) {
  const double p = Clamp((d - near) / (far - near), 0, 1);
  return p <= 0 || (p < 1 && Uniform() >= p);
}

void World::SeeLandmarks(const Viewer& v, protocol::See* see) {
  for (const Landmark& l : Landmarks(params_.goal_width)) {
    const Sighting at = v.Sight(l.pos);
    SeenObject o;
    o.name.kind = l.goal ? ObjectName::Kind::kGoal : ObjectName::Kind::kFlag;
    o.name.id = l.id;
    if (at.in_cone) {
      ReportInCone(v, at, params_.quantize_step_l, Vec2::Zero(), &o);
    } else if (at.close) {
      o.name.kind = l.goal ? ObjectName::Kind::kCloseGoal : ObjectName::Kind::kCloseFlag;
      o.name.id.clear();
      v.ReportClose(at, params_.quantize_step_l, &o);
    } else {
      continue;
    }
    see->objects.push_back(std::move(o));
  }
}

void World::SeeBall(const Viewer& v, protocol::See* see) {
  const Sighting at = v.Sight(ball_.pos);
  SeenObject o;
  o.name.kind = ObjectName::Kind::kBall;
  if (at.in_cone) {
    ReportInCone(v, at, params_.quantize_step, ball_.vel, &o);
  } else if (at.close) {
    o.name.kind = ObjectName::Kind::kCloseBall;
    v.ReportClose(at, params_.quantize_step, &o);
  } else {
    return;
  }
  see->objects.push_back(std::move(o));
}

void World::SeePlayers(const Viewer& v, protocol::See* see) {
  for (size_t j = 0; j < players_.size(); ++j) {  // in connection order
    if (static_cast<int>(j) == v.id) continue;
    const PlayerState& other = players_[j].state;
    const Sighting at = v.Sight(other.pos);
    SeenObject o;
    o.name.kind = ObjectName::Kind::kPlayer;
    if (at.in_cone) {
      o.dir = ReportedDirection(at.dir, v.version);
      if (v.high) {
        o.dist = QuantizedDistance(at.dist, params_.quantize_step);
        // The team is told up to a longer distance than the uniform number and the rest.
        if (Survives(*o.dist, params_.team_far_length, params_.team_too_far_length)) {
          o.name.team = other.team;
          if (Survives(*o.dist, params_.unum_far_length, params_.unum_too_far_length)) {
            o.name.unum = other.unum;
            o.name.goalie = other.goalie;
            SetChange(o, at.rel, at.dist, Vec2(other.vel - v.me.vel));
            o.body_dir =
                ReportedDirection(NormalizeAngle(other.committed_body - v.gaze), v.version);
            o.head_dir = ReportedDirection(
                NormalizeAngle(other.committed_body + other.committed_neck - v.gaze), v.version);
          }
        }
      }
      if (v.version >= 13 && other.kicked_last_step) o.kicked = true;
    } else if (at.close) {
      o.name.kind = ObjectName::Kind::kClosePlayer;
      v.ReportClose(at, params_.quantize_step, &o);
    } else {
      continue;
    }
    see->objects.push_back(std::move(o));
  }
}

void World::SeeLines(const Viewer& v, protocol::See* see) const {
  // Where the line of sight meets the pitch boundary; one line from inside the pitch, up
  // to two from outside.
  const bool inside =
      std::fabs(v.me.pos.x()) <= kPitchHalfLength && std::fabs(v.me.pos.y()) <= kPitchHalfWidth;
  int lines_seen = 0;
  const Vec2 sight = Polar(1, v.gaze);
  for (const Line& line : Lines()) {
    if (lines_seen >= (inside ? 1 : 2)) break;
    const Vec2 seg = line.b - line.a;
    const double denom = sight.x() * seg.y() - sight.y() * seg.x();
    if (std::fabs(denom) < kEpsilon) continue;
    const Vec2 w = line.a - v.me.pos;
    const double t = (w.x() * seg.y() - w.y() * seg.x()) / denom;      // along the sight
    const double u = (w.x() * sight.y() - w.y() * sight.x()) / denom;  // along the segment
    if (t <= 0 || u < 0 || u > 1) continue;
    double rel = NormalizeAngle(Angle(seg) - v.gaze);
    if (rel > kPi / 2) rel -= kPi;
    if (rel <= -kPi / 2) rel += kPi;
    SeenObject o;
    o.name.kind = ObjectName::Kind::kLine;
    o.name.id = line.id;
    if (v.high) o.dist = QuantizedDistance(t, params_.quantize_step_l);
    o.dir = ReportedDirection(rel, v.version);
    see->objects.push_back(std::move(o));
    ++lines_seen;
  }
}

protocol::GlobalView World::Look(bool look) const {
  protocol::GlobalView v;
  v.look = look;
  v.time = time_;
  for (const char* side : {"r", "l"}) {
    protocol::GlobalObject g;
    g.kind = protocol::GlobalObject::Kind::kGoal;
    g.goal_side = side;
    g.x = side[0] == 'r' ? kPitchHalfLength : -kPitchHalfLength;
    v.objects.push_back(g);
  }
  protocol::GlobalObject b;
  b.kind = protocol::GlobalObject::Kind::kBall;
  b.x = ball_.pos.x(), b.y = ball_.pos.y(), b.vx = ball_.vel.x(), b.vy = ball_.vel.y();
  v.objects.push_back(b);
  for (const Player& p : players_) {
    const PlayerState& s = p.state;
    protocol::GlobalObject g;
    g.kind = protocol::GlobalObject::Kind::kPlayer;
    g.team = s.team;
    g.unum = s.unum;
    g.goalie = s.goalie;
    g.x = s.pos.x(), g.y = s.pos.y(), g.vx = s.vel.x(), g.vy = s.vel.y();
    g.body = LookDegrees(s.body);
    g.neck = LookDegrees(s.neck);
    // The look's `k` marks a kick since the last step (the trace shows none after it).
    g.kicked = s.kicked_this_cycle;
    v.objects.push_back(g);
  }
  return v;
}

protocol::ServerMessage World::Trainer(const TrainerCommand& cmd) {
  using K = TrainerCommand::Kind;
  auto ok = [](std::string text) {
    return protocol::ServerMessage(protocol::Reply{protocol::Reply::Kind::kOk, std::move(text)});
  };
  auto error = [](std::string text) {
    return protocol::ServerMessage(protocol::Reply{protocol::Reply::Kind::kError, std::move(text)});
  };
  switch (cmd.kind) {
    case K::kStart:
      SetPlayMode(PlayMode::kKickOffL);
      return ok("start");
    case K::kChangeMode: {
      std::optional<PlayMode> m = PlayModeFromName(cmd.text);
      if (!m) return error("illegal_mode");
      SetPlayMode(*m);
      return ok("change_mode");
    }
    case K::kMoveBall:
      ball_.pos = Vec2(cmd.x, cmd.y);
      ball_.vel = cmd.vx && cmd.vy ? Vec2(*cmd.vx, *cmd.vy) : Vec2::Zero();
      ball_.accel.setZero();
      return ok("move");
    case K::kMovePlayer: {
      for (Player& p : players_) {
        PlayerState& s = p.state;
        if (s.team != cmd.team || s.unum != cmd.unum) continue;
        s.pos = Vec2(cmd.x, cmd.y);
        // The trainer's move commits the body it gives (Player::place).
        if (cmd.angle) s.body = s.committed_body = Deg2Rad(Clamp(*cmd.angle, -180, 180));
        s.vel = cmd.vx && cmd.vy ? Vec2(*cmd.vx, *cmd.vy) : Vec2::Zero();
        s.accel.setZero();
        ResolveCollisions();
        return ok("move");
      }
      return error("illegal_object_form");
    }
    case K::kLook:
      return Look(true);
    case K::kRecover:
      for (Player& p : players_) Recover(p.state);
      return ok("recover");
    case K::kCheckBall: {
      const char* where = "in_field";
      if (play_mode_ == PlayMode::kGoalL) {
        where = "goal_l";
      } else if (play_mode_ == PlayMode::kGoalR) {
        where = "goal_r";
      } else if (std::fabs(ball_.pos.x()) > kPitchHalfLength + params_.ball_size ||
                 std::fabs(ball_.pos.y()) > kPitchHalfWidth + params_.ball_size) {
        where = "out_of_field";
      }
      return ok(absl::StrCat("check_ball ", time_, " ", where));
    }
    case K::kTeamNames: {
      std::string text = "team_names";
      if (!left_team_.empty()) absl::StrAppend(&text, " (team l ", left_team_, ")");
      if (!right_team_.empty()) absl::StrAppend(&text, " (team r ", right_team_, ")");
      return ok(text);
    }
    case K::kEye:
      return ok(cmd.on ? "eye on" : "eye off");
    case K::kEar:
      return ok(cmd.on ? "ear on" : "ear off");
    case K::kSay:
      return ok("say");
    case K::kDone:
      return ok("done");
    case K::kChangePlayerType:
      return ChangePlayerType(cmd.team, cmd.unum, cmd.player_type);
  }
  return error("unknown_command");
}

}  // namespace mural::sim
