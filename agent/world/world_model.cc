#include "agent/world/world_model.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <variant>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "agent/world/angles.h"
#include "agent/world/localization.h"
#include "agent/world/velocity.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/field.h"

namespace mural::agent {
namespace {

// Landmark positions by their see-message id ("f r t 10" -> (57.5, -10)).
const std::map<std::string, Vec2>& LandmarkTable() {
  static const auto* table = [] {
    auto* t = new std::map<std::string, Vec2>();
    for (const protocol::Landmark& l : protocol::Landmarks()) {
      (*t)[(l.goal ? "g " : "f ") + l.id] = l.pos;
    }
    return t;
  }();
  return *table;
}

}  // namespace

void WorldModel::Update(const protocol::ServerMessage& message) {
  if (const auto* sb = std::get_if<protocol::SenseBody>(&message)) {
    OnSenseBody(*sb);
  } else if (const auto* see = std::get_if<protocol::See>(&message)) {
    OnSee(*see);
  } else if (const auto* init = std::get_if<protocol::InitReply>(&message)) {
    if (!init->trainer_ok) {
      side_ = init->side;
      if (!init->reconnect) unum_ = init->unum;
      play_mode_ = init->play_mode;
    }
  } else if (const auto* hear = std::get_if<protocol::Hear>(&message)) {
    if (hear->sender == "referee") play_mode_ = hear->message;
  } else if (const auto* param = std::get_if<protocol::ServerParamText>(&message)) {
    OnParamText(param->text);
  }
}

std::optional<PlayerType> ParsePlayerTypeText(absl::string_view text) {
  std::optional<protocol::ParamMessage> m = protocol::ParseParamMessage(text);
  if (!m || m->head != "player_type") return std::nullopt;
  const std::optional<double> id = m->Number("id");
  if (!id) return std::nullopt;
  PlayerType t;
  t.id = static_cast<int>(*id);
  // The fields the agent plans with; the others (stamina, kick_rand, ...) only the server uses.
  static constexpr std::pair<const char*, double PlayerType::*> kFields[] = {
      {"player_speed_max", &PlayerType::player_speed_max},
      {"player_decay", &PlayerType::player_decay},
      {"inertia_moment", &PlayerType::inertia_moment},
      {"dash_power_rate", &PlayerType::dash_power_rate},
      {"player_size", &PlayerType::player_size},
      {"kickable_margin", &PlayerType::kickable_margin},
      {"kick_power_rate", &PlayerType::kick_power_rate},
      {"effort_max", &PlayerType::effort_max},
  };
  for (const auto& [name, member] : kFields) {
    if (std::optional<double> v = m->Number(name)) t.*member = *v;
  }
  return t;
}

std::optional<PlayerTypeChange> ParseChangePlayerTypeText(absl::string_view text) {
  if (!absl::ConsumePrefix(&text, "(change_player_type ") || !absl::ConsumeSuffix(&text, ")")) {
    return std::nullopt;
  }
  std::vector<absl::string_view> words = absl::StrSplit(text, ' ', absl::SkipEmpty());
  PlayerTypeChange c;
  int type = 0;
  if (words.empty() || words.size() > 2 || !absl::SimpleAtoi(words[0], &c.unum)) {
    return std::nullopt;
  }
  if (words.size() == 2) {
    if (!absl::SimpleAtoi(words[1], &type)) return std::nullopt;
    c.type = type;
  }
  return c;
}

void WorldModel::OnParamText(const std::string& text) {
  // (player_type (id N)(name value)...) and (change_player_type UNUM [TYPE]).
  if (std::optional<PlayerTypeChange> c = ParseChangePlayerTypeText(text)) {
    if (c->unum != unum_ || !c->type) return;  // a teammate's, or an opponent's (no type)
    self_type_id_ = *c->type;
  } else if (std::optional<PlayerType> t = ParsePlayerTypeText(text)) {
    types_[t->id] = *t;
  } else {
    return;
  }
  // The own type takes effect once both the change and its parameters are known.
  auto it = types_.find(self_type_id_);
  if (self_type_id_ == 0) {
    self_type_.reset();
  } else if (it != types_.end()) {
    self_type_ = it->second;
  } else {
    return;
  }
  // Others' projections keep the default decay: their types are not known.
  const PlayerType t = self_type_.value_or(PlayerType());
  options_.inertia_moment = t.inertia_moment;
  options_.player_size = t.player_size;
  options_.kickable_margin = t.kickable_margin;
  options_.kick_power_rate = t.kick_power_rate;
}

void WorldModel::NoteSent(const std::vector<protocol::PlayerCommand>& commands) {
  for (const protocol::PlayerCommand& c : commands) {
    if (c.kind == protocol::PlayerCommand::Kind::kKick && ball_) {
      const Vec2 rel = ball_->pos - self_.pos;
      const double kickable = options_.player_size + options_.ball_size + options_.kickable_margin;
      if (rel.norm() > kickable) continue;
      const double dir_diff = std::fabs(Normalize(std::atan2(rel.y(), rel.x()) - self_.body));
      const double dist_ball =
          std::max(0.0, rel.norm() - options_.player_size - options_.ball_size);
      const double power = std::clamp(c.a, -100.0, 100.0);
      const double eff = power * options_.kick_power_rate *
                         (1 - 0.25 * dir_diff / kPi - 0.25 * dist_ball / options_.kickable_margin);
      pending_kick_ += Polar(eff, self_.body + Rad(std::clamp(c.b, -180.0, 180.0)));
    } else if (c.kind == protocol::PlayerCommand::Kind::kTurn) {
      const double moment = std::clamp(c.a, -180.0, 180.0);
      const double turn = Rad(moment) / (1 + options_.inertia_moment * self_.vel.norm());
      self_.body = Normalize(self_.body + turn);
      sent_turn_ += turn;
    } else if (c.kind == protocol::PlayerCommand::Kind::kTurnNeck) {
      // The server turns the neck on arrival, but a see before the next step still shows
      // the committed neck (facts: minneckmoment/maxneckmoment -180/180,
      // minneckang/maxneckang -90/90).
      const double before = self_.neck;
      self_.neck = std::clamp(self_.neck + Rad(std::clamp(c.a, -180.0, 180.0)), Rad(-90), Rad(90));
      sent_neck_ += self_.neck - before;
    }
  }
}

void WorldModel::OnSenseBody(const protocol::SenseBody& sb) {
  self_.time = sb.time;
  self_.neck = Rad(sb.head_angle);
  sent_turn_ = sent_neck_ = 0;  // the step committed them
  self_.stamina = sb.stamina;
  last_speed_ = sb.speed;
  last_speed_dir_ = Rad(sb.speed_dir);
  self_.vel = Polar(last_speed_, self_.gaze() + last_speed_dir_);
  // The reported velocity is after the step's decay: the move itself was vel / decay.
  self_.pos += self_.vel / (self_type_ ? self_type_->player_decay : options_.player_decay);

  // Memory: one cycle forward, less sure.
  if (ball_) {
    if (pending_kick_.norm() > 0) {
      Vec2 accel = pending_kick_;
      if (accel.norm() > options_.ball_accel_max) accel *= options_.ball_accel_max / accel.norm();
      ball_->vel += accel;
      if (ball_->vel.norm() > options_.ball_speed_max) {
        ball_->vel *= options_.ball_speed_max / ball_->vel.norm();
      }
    }
    ball_->pos += ball_->vel;
    ball_->vel *= options_.ball_decay;
    if (sb.collision_ball) {
      // The server pushes a ball that overlaps a player out and multiplies its velocity by
      // -0.1: without this a trap would kick against a velocity the ball no longer has.
      const Vec2 off = ball_->pos - self_.pos;
      const double touch = options_.player_size + options_.ball_size;
      ball_->pos = self_.pos + (off.norm() > 0 ? Vec2(off.normalized()) : Vec2(1, 0)) * touch;
      ball_->vel *= -0.1;
    }
    ball_->confidence *= options_.confidence_decay;
    if (ball_->confidence < options_.forget_threshold) ball_.reset();
  }
  for (PlayerEstimate& p : players_) {
    p.pos += p.vel;
    p.vel *= options_.player_decay;
    p.confidence *= options_.confidence_decay;
  }
  players_.erase(std::remove_if(players_.begin(), players_.end(),
                                [&](const PlayerEstimate& p) {
                                  return p.confidence < options_.forget_threshold;
                                }),
                 players_.end());
  if (ball_) {
    pending_kick_.setZero();
    ball_distance_history_.push_back((ball_->pos - self_.pos).norm());
    if (ball_distance_history_.size() > 50) {
      ball_distance_history_.erase(ball_distance_history_.begin());
    }
  } else {
    pending_kick_.setZero();
    ball_distance_history_.clear();
  }
}

void WorldModel::Localize(const protocol::See& see) {
  std::vector<LandmarkSighting> sightings;
  for (const protocol::SeenObject& o : see.objects) {
    if (!o.dist) continue;
    const bool flag = o.name.kind == protocol::ObjectName::Kind::kFlag;
    const bool goal = o.name.kind == protocol::ObjectName::Kind::kGoal;
    if (!flag && !goal) continue;
    auto it = LandmarkTable().find((flag ? "f " : "g ") + o.name.id);
    if (it == LandmarkTable().end()) continue;
    sightings.push_back({it->second, *o.dist, Rad(o.dir)});
  }
  if (sightings.size() < 2) return;
  // Nearer flags have smaller absolute distance errors (log quantisation), but within a
  // few metres a flag's direction swings with every centimetre of position: prefer the
  // nearest flags beyond kMinFlagDistance. The pair must also be apart in direction, or
  // the circles meet at a grazing angle.
  constexpr double kMinFlagDistance = 3.0;
  std::sort(sightings.begin(), sightings.end(),
            [](const LandmarkSighting& a, const LandmarkSighting& b) {
              const bool a_near = a.distance < kMinFlagDistance;
              const bool b_near = b.distance < kMinFlagDistance;
              if (a_near != b_near) return b_near;
              return a.distance < b.distance;
            });
  const LandmarkSighting* first = &sightings[0];
  const LandmarkSighting* second = nullptr;
  for (size_t i = 1; i < sightings.size(); ++i) {
    if (std::fabs(Normalize(sightings[i].direction - first->direction)) > Rad(10)) {
      second = &sightings[i];
      break;
    }
  }
  if (!second) second = &sightings[1];
  absl::StatusOr<Triangulation> t = Triangulate(*first, *second);
  if (!t.ok()) return;
  self_.pos = t->position;
  // The see's gaze is the committed body and neck; this cycle's turn comes on top.
  self_.body = Normalize(t->gaze - (self_.neck - sent_neck_) + sent_turn_);
  self_.localized = true;
  self_.vel = Polar(last_speed_, SeenGaze() + last_speed_dir_);
}

void WorldModel::OnSee(const protocol::See& see) {
  last_see_time_ = see.time;
  // Where the player reckons it is from its last position and the sensed motion: flag noise
  // moves the fix Localize makes by tenths of a metre from see to see, which is not motion.
  // A fix far from the reckoning is a move (the trainer's, a referee's): then the fix holds.
  constexpr double kMoved = 3.0;
  Vec2 reckoned = self_.pos;
  const bool was_localized = self_.localized;
  Localize(see);
  if (!was_localized || (self_.pos - reckoned).norm() > kMoved) reckoned = self_.pos;
  const double gaze = SeenGaze();
  for (const protocol::SeenObject& o : see.objects) {
    const bool ball = o.name.kind == protocol::ObjectName::Kind::kBall ||
                      o.name.kind == protocol::ObjectName::Kind::kCloseBall;
    if (!ball || !o.dist) continue;
    const double dir = gaze + Rad(o.dir);
    Estimate e;
    e.pos = self_.pos + Polar(*o.dist, dir);
    if (o.dist_chg && o.dir_chg) {
      e.vel = RelativeVelocity(*o.dist, dir, *o.dist_chg, *o.dir_chg) + self_.vel;
    } else if (ball_ && ball_->seen_time == see.time - 1) {
      // The projection's miss, folded in, measured from the reckoned position (a new fix of
      // the player's own position would otherwise read as the ball's velocity).
      e.vel = (reckoned + Polar(*o.dist, dir) - ball_->pos) + ball_->vel;
    } else if (ball_) {
      e.vel = ball_->vel;
    }
    e.confidence = 1.0;
    e.seen_time = see.time;
    ball_ = e;
    if (!ball_distance_history_.empty()) ball_distance_history_.back() = *o.dist;
  }
  ResolvePlayers(see);
}

void WorldModel::ResolvePlayers(const protocol::See& see) {
  const double gaze = SeenGaze();
  std::vector<bool> updated(players_.size(), false);
  for (const protocol::SeenObject& o : see.objects) {
    const bool player = o.name.kind == protocol::ObjectName::Kind::kPlayer ||
                        o.name.kind == protocol::ObjectName::Kind::kClosePlayer;
    if (!player || !o.dist) continue;
    // Step 1: where it is and which way it faces.
    PlayerEstimate seen;
    const double dir = gaze + Rad(o.dir);
    seen.pos = self_.pos + Polar(*o.dist, dir);
    seen.team = o.name.team;
    seen.unum = o.name.unum;
    seen.goalie = o.name.goalie;
    if (o.body_dir) seen.body = Normalize(gaze + Rad(*o.body_dir));
    if (o.dist_chg && o.dir_chg) {
      seen.vel = RelativeVelocity(*o.dist, dir, *o.dist_chg, *o.dir_chg) + self_.vel;
    }
    seen.confidence = 1.0;
    seen.seen_time = see.time;

    // Step 2: the same player in memory: by number, else the nearest compatible one.
    int match = -1;
    if (seen.unum > 0) {
      for (size_t i = 0; i < players_.size(); ++i) {
        if (players_[i].team == seen.team && players_[i].unum == seen.unum)
          match = static_cast<int>(i);
      }
    }
    if (match < 0) {
      double best = std::max(options_.resolve_distance, options_.resolve_fraction * *o.dist);
      for (size_t i = 0; i < players_.size(); ++i) {
        const PlayerEstimate& m = players_[i];
        if (i < updated.size() && updated[i]) continue;
        if (!seen.team.empty() && !m.team.empty() && m.team != seen.team) continue;
        if (seen.unum > 0 && m.unum > 0) continue;  // both numbered and different
        const double d = (m.pos - seen.pos).norm();
        if (d < best) {
          best = d;
          match = static_cast<int>(i);
        }
      }
    }
    if (match >= 0) {
      PlayerEstimate& m = players_[match];
      // Keep what the memory knows that this sighting does not say.
      if (seen.team.empty()) seen.team = m.team;
      if (seen.unum == 0) {
        seen.unum = m.unum;
        seen.goalie = m.goalie;
      }
      if (!seen.body) seen.body = m.body;
      seen.track = m.track;
      if (!(o.dist_chg && o.dir_chg)) {
        seen.vel = m.seen_time == see.time - 1 ? Vec2(seen.pos - m.pos + m.vel) : m.vel;
      }
      m = seen;
      if (static_cast<size_t>(match) < updated.size()) updated[match] = true;
    } else {
      seen.track = next_track_++;
      players_.push_back(seen);
    }
  }
}

std::vector<const PlayerEstimate*> WorldModel::Teammates() const {
  std::vector<const PlayerEstimate*> out;
  for (const PlayerEstimate& p : players_) {
    if (p.team == options_.team) out.push_back(&p);
  }
  return out;
}

std::vector<const PlayerEstimate*> WorldModel::Opponents() const {
  std::vector<const PlayerEstimate*> out;
  for (const PlayerEstimate& p : players_) {
    if (!p.team.empty() && p.team != options_.team) out.push_back(&p);
  }
  return out;
}

const PlayerEstimate* WorldModel::Teammate(int unum) const {
  for (const PlayerEstimate& p : players_) {
    if (p.team == options_.team && p.unum == unum) return &p;
  }
  return nullptr;
}

bool WorldModel::BallKickable(double kickable_area) const {
  return ball_ && ball_->confidence > 0.5 && (ball_->pos - self_.pos).norm() <= kickable_area;
}

bool WorldModel::HasBallSince(int cycles, double radius) const {
  if (static_cast<int>(ball_distance_history_.size()) < cycles) return false;
  for (int i = 0; i < cycles; ++i) {
    if (ball_distance_history_[ball_distance_history_.size() - 1 - i] > radius) return false;
  }
  return true;
}

}  // namespace mural::agent
