#include "agent/skills/skills.h"

#include <algorithm>
#include <cmath>

#include "agent/world/angles.h"

namespace mural::agent {
namespace {

protocol::PlayerCommand Command(protocol::PlayerCommand::Kind kind, double a, double b = 0,
                                bool has_b = false) {
  protocol::PlayerCommand c;
  c.kind = kind;
  c.a = a;
  c.b = b;
  c.has_b = has_b;
  return c;
}

// Where the ball will be after `cycles` cycles if nobody touches it.
Vec2 BallAfter(const Estimate& ball, int cycles, double decay) {
  Vec2 p = ball.pos, v = ball.vel;
  for (int i = 0; i < cycles; ++i) {
    p += v;
    v *= decay;
  }
  return p;
}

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

}  // namespace

void TurnNeckToward(const WorldModel& wm, const Vec2& point,
                    std::vector<protocol::PlayerCommand>* out) {
  const SelfState& me = wm.self();
  const double want = std::clamp(Normalize(AngleOf(point - me.pos) - me.body), Rad(-90), Rad(90));
  const double turn = Deg(want - me.neck);
  if (std::fabs(turn) >= 1) out->push_back(Command(protocol::PlayerCommand::Kind::kTurnNeck, turn));
}

// Obstacle avoidance in the spirit of the vector-field histogram: of the players the model
// remembers, the nearest one standing in the corridor toward the goal (within kLookAhead
// metres, closer than kClearance to the path) turns the heading to pass beside it.
Vec2 AvoidObstacles(const WorldModel& wm, const Vec2& goal) {
  constexpr double kLookAhead = 6.0, kClearance = 1.2, kDetour = 1.6;
  const SelfState& me = wm.self();
  const Vec2 path = goal - me.pos;
  const double length = path.norm();
  if (length < 1e-9) return goal;
  const Vec2 dir = path / length;
  const PlayerEstimate* block = nullptr;
  double block_along = kLookAhead, block_side = 0;
  for (const PlayerEstimate& p : wm.players()) {
    const Vec2 rel = p.pos - me.pos;
    const double along = rel.dot(dir);
    const double side = dir.x() * rel.y() - dir.y() * rel.x();
    if (along <= 0 || along >= std::min(length, block_along) || std::fabs(side) >= kClearance) {
      continue;
    }
    block = &p;
    block_along = along;
    block_side = side;
  }
  if (!block) return goal;
  // Pass on the side away from the obstacle (left when dead ahead).
  const Vec2 normal(-dir.y(), dir.x());
  return block->pos + normal * (block_side > 0 ? -kDetour : kDetour);
}

bool GoTowards(const WorldModel& wm, const BodyParams& body, const Vec2& goal, double tolerance,
               std::vector<protocol::PlayerCommand>* out, double dash_power) {
  const SelfState& me = wm.self();
  if ((goal - me.pos).norm() <= tolerance) return false;
  const Vec2 target = AvoidObstacles(wm, goal);
  const Vec2 d = target - me.pos;
  const double dist = d.norm();
  const double diff = Normalize(AngleOf(d) - me.body);
  // Far from the target a small heading error still arrives within tolerance.
  const double allowed = std::max(std::atan2(tolerance, dist), Rad(5));
  if (std::fabs(diff) > allowed) {
    const double moment = Deg(diff) * (1 + body.inertia_moment * me.vel.norm());
    out->push_back(
        Command(protocol::PlayerCommand::Kind::kTurn, std::clamp(moment, -180.0, 180.0)));
  } else {
    // Near the target, dash only as hard as needed to arrive (accel = power * rate).
    const double needed = (dist - me.vel.norm()) / body.dash_power_rate;
    out->push_back(
        Command(protocol::PlayerCommand::Kind::kDash, std::clamp(needed, 20.0, dash_power)));
  }
  return true;
}

std::optional<KickPlan> PlanKick(const WorldModel& wm, const BodyParams& body,
                                 const Vec2& velocity) {
  if (!wm.ball()) return std::nullopt;
  const SelfState& me = wm.self();
  const Estimate& ball = *wm.ball();
  const Vec2 rel = ball.pos - me.pos;
  if (rel.norm() > body.kickable_area()) return std::nullopt;
  const Vec2 accel = velocity - ball.vel;
  const double dir_diff = std::fabs(Normalize(AngleOf(rel) - me.body));
  const double dist_ball = std::max(0.0, rel.norm() - body.player_size - body.ball_size);
  const double eff =
      body.kick_power_rate * (1 - 0.25 * dir_diff / kPi - 0.25 * dist_ball / body.kickable_margin);
  KickPlan plan;
  plan.power = accel.norm() / eff;
  if (plan.power > body.max_power) {
    plan.power = body.max_power;
    plan.full = false;
  }
  plan.direction = Deg(Normalize(AngleOf(accel) - me.body));
  return plan;
}

double PassSpeed(double distance, double end_speed, const BodyParams& body) {
  return std::min(body.ball_speed_max, distance * (1 - body.ball_decay) + end_speed);
}

Skill::Status GotoPosition::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  return GoTowards(ctx.wm, ctx.body, target_, tolerance_, ctx.commands) ? Status::kRunning
                                                                        : Status::kSucceeded;
}

Skill::Status InterceptBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  if (ctx.wm.BallKickable(ctx.body.kickable_area())) {
    // Trap the ball: cancel its velocity.
    if (ball->vel.norm() > 0.1) {
      if (std::optional<KickPlan> k = PlanKick(ctx.wm, ctx.body, Vec2::Zero())) {
        ctx.commands->push_back(
            Command(protocol::PlayerCommand::Kind::kKick, k->power, k->direction, true));
      }
    }
    return Status::kSucceeded;
  }
  const SelfState& me = ctx.wm.self();
  // The first point of the ball's path the player can reach in time (about 1 m/cycle
  // running, a cycle to turn, reaching into the kickable area).
  Vec2 target = BallAfter(*ball, 50, ctx.body.ball_decay);
  for (int k = 1; k <= 50; ++k) {
    const Vec2 p = BallAfter(*ball, k, ctx.body.ball_decay);
    const double run = std::max(0.0, (p - me.pos).norm() - 0.8 * ctx.body.kickable_area());
    const double turn = std::fabs(Normalize(AngleOf(p - me.pos) - me.body)) > Rad(20) ? 1 : 0;
    if (run / ctx.body.player_speed_max * 1.05 + turn <= k) {
      target = p;
      break;
    }
  }
  GoTowards(ctx.wm, ctx.body, target, 0.3, ctx.commands);
  return Status::kRunning;
}

Skill::Status PassBall::Execute(const Context& ctx) {
  if (++cycles_ > 60) return Status::kFailed;
  const bool kickable = ctx.wm.BallKickable(ctx.body.kickable_area());
  if (kicked_ && !kickable) return Status::kSucceeded;
  if (!kickable) {
    *ctx.push = std::make_unique<InterceptBall>(40);
    return Status::kRunning;
  }
  const Vec2 from = ctx.wm.ball()->pos;
  Vec2 to = target_ - from;
  // Free direction: an opponent near the lane gets less time (a faster ball) and a lane
  // bent away from it by up to 1.5 m at the receiver, who intercepts the ball anyway.
  double end_speed = end_speed_;
  const Vec2 dir = to.normalized();
  for (const PlayerEstimate* o : ctx.wm.Opponents()) {
    const Vec2 rel = o->pos - from;
    const double along = rel.dot(dir);
    const double side = dir.x() * rel.y() - dir.y() * rel.x();
    if (along <= 0 || along >= to.norm() || std::fabs(side) > 5) continue;
    end_speed = std::max(end_speed, 1.8);
    to += Vec2(-dir.y(), dir.x()) * (side > 0 ? -1.5 : 1.5);
  }
  const double speed = PassSpeed(to.norm(), end_speed, ctx.body);
  std::optional<KickPlan> k = PlanKick(ctx.wm, ctx.body, to.normalized() * speed);
  if (!k) return Status::kFailed;
  ctx.commands->push_back(
      Command(protocol::PlayerCommand::Kind::kKick, k->power, k->direction, true));
  kicked_ = true;
  return Status::kRunning;
}

Skill::Status DribbleBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_ || waypoints_.empty()) return Status::kFailed;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  while (next_ + 1 < waypoints_.size() && (ball->pos - waypoints_[next_]).norm() < tolerance_) {
    ++next_;
  }
  const Vec2& wp = waypoints_[next_];
  const bool kickable = ctx.wm.BallKickable(ctx.body.kickable_area());
  const bool last = next_ + 1 == waypoints_.size();
  if (last && kickable && (ball->pos - wp).norm() < tolerance_) {
    if (ball->vel.norm() > 0.1) {
      if (std::optional<KickPlan> k = PlanKick(ctx.wm, ctx.body, Vec2::Zero())) {
        ctx.commands->push_back(
            Command(protocol::PlayerCommand::Kind::kKick, k->power, k->direction, true));
      }
    }
    return Status::kSucceeded;
  }
  if (kickable) {
    // A short kick ahead that the player can follow at full speed.
    const Vec2 to = wp - ball->pos;
    const double speed = std::min(1.2, PassSpeed(to.norm(), 0.0, ctx.body));
    if (std::optional<KickPlan> k = PlanKick(ctx.wm, ctx.body, to.normalized() * speed)) {
      ctx.commands->push_back(
          Command(protocol::PlayerCommand::Kind::kKick, k->power, k->direction, true));
      return Status::kRunning;
    }
  }
  GoTowards(ctx.wm, ctx.body, BallAfter(*ball, 1, ctx.body.ball_decay), 0.5, ctx.commands);
  return Status::kRunning;
}

Skill::Status WatchBall::Execute(const Context& ctx) {
  const SelfState& me = ctx.wm.self();
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (ctx.wm.last_see_time() < 0) return Status::kRunning;  // nothing seen yet: look first
  if (!ball) {
    // Scan with the neck, keeping the body's heading: sweep from -90 to +90 degrees.
    const double next = me.neck + Rad(60) > Rad(90) ? Rad(-90) : me.neck + Rad(60);
    ctx.commands->push_back(Command(protocol::PlayerCommand::Kind::kTurnNeck, Deg(next - me.neck)));
    return Status::kRunning;
  }
  // Intercept a ball that will pass within reach.
  const Vec2 rel = me.pos - ball->pos;
  if (ball->vel.norm() > 0.3 && ball->vel.dot(rel) > 0) {
    const Vec2 dir = ball->vel.normalized();
    const double miss = std::fabs(dir.x() * rel.y() - dir.y() * rel.x());
    if (miss < 5) {
      *ctx.push = std::make_unique<InterceptBall>();
      return Status::kRunning;
    }
  }
  // A loose ball close by is ours to keep: go and trap it (a received pass that rolled on).
  if (rel.norm() < 5 && rel.norm() > ctx.body.kickable_area() && ball->vel.norm() <= 0.3 &&
      ball->confidence > 0.5) {
    *ctx.push = std::make_unique<InterceptBall>(20);
    return Status::kRunning;
  }
  const bool ball_needs_eyes = rel.norm() < 5 && rel.norm() > ctx.body.kickable_area();
  TurnNeckToward(ctx.wm, look_at_ && !ball_needs_eyes ? *look_at_ : ball->pos, ctx.commands);
  return Status::kRunning;
}

std::vector<protocol::PlayerCommand> Agenda::Step(const WorldModel& wm,
                                                  std::vector<std::string>* finished) {
  std::vector<protocol::PlayerCommand> out;
  for (int guard = 0; guard < 8; ++guard) {
    Skill* top = stack_.empty() ? default_.get() : stack_.back().get();
    std::unique_ptr<Skill> pushed;
    const Skill::Status status = top->Execute({wm, body_, &out, &pushed});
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
  TrackBallWithNeck(wm, body_, &out);
  return out;
}

}  // namespace mural::agent
