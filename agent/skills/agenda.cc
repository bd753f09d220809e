#include "agent/skills/agenda.h"

#include "agent/skills/general_modules.h"

namespace mural::agent {
namespace {

// The neck toward the ball when this cycle's commands do not turn it and the ball is
// beyond the distance at which it is sensed anyway (at the feet the eyes are free).
void TrackBallWithNeck(const WorldModel& wm, const BodyParams& body,
                       std::vector<protocol::PlayerCommand>* out) {
  for (const protocol::PlayerCommand& c : *out) {
    if (c.kind == protocol::PlayerCommand::Kind::kTurnNeck) return;
  }
  const std::optional<Estimate>& ball = wm.ball();
  if (!ball || wm.last_see_time() < 0) return;
  if ((ball->pos - wm.self().pos).norm() <= body.visible_distance) return;
  TurnNeckToward(wm, ball->pos, out);
}

// The body the skills plan with: the agenda's, with this player's type where the server
// gave it a heterogeneous one (facts §2.3).
BodyParams BodyOf(const WorldModel& wm, const BodyParams& base) {
  const std::optional<WorldModel::PlayerType>& t = wm.self_type();
  if (!t) return base;
  BodyParams b = base;
  b.player_size = t->player_size;
  b.kickable_margin = t->kickable_margin;
  b.kick_power_rate = t->kick_power_rate;
  b.player_decay = t->player_decay;
  b.player_speed_max = t->player_speed_max;
  b.dash_power_rate = t->dash_power_rate;
  b.inertia_moment = t->inertia_moment;
  return b;
}

}  // namespace

std::vector<protocol::PlayerCommand> Agenda::Step(const WorldModel& wm,
                                                  std::vector<std::string>* finished) {
  std::vector<protocol::PlayerCommand> out;
  const BodyParams body = BodyOf(wm, body_);
  for (int guard = 0; guard < 8; ++guard) {
    Skill* top = stack_.empty() ? default_.get() : stack_.back().get();
    std::unique_ptr<Skill> pushed;
    const Skill::Status status = top->Execute({wm, body, &out, &pushed});
    if (pushed) {
      // A contingency: the helper runs first, from this very cycle.
      out.clear();
      stack_.push_back(std::move(pushed));
      continue;
    }
    if (status == Skill::Status::kRunning || top == default_.get()) break;
    if (finished) {
      finished->push_back(top->name() + (status == Skill::Status::kSucceeded ? ":ok" : ":failed"));
    }
    stack_.pop_back();
    if (!out.empty()) break;  // the finished action already acted this cycle
  }
  TrackBallWithNeck(wm, body, &out);
  return out;
}

}  // namespace mural::agent
