#include "agent/skills/general_modules.h"

#include <algorithm>
#include <cmath>

#include "agent/world/angles.h"

namespace mural::agent {
namespace {

// The turn command that turns the body by `angle` (radians) at the player's speed, within
// the server's moment bounds.
protocol::PlayerCommand TurnBy(const WorldModel& wm, const BodyParams& body, double angle) {
  const double moment = Deg(angle) * (1 + body.inertia_moment * wm.self().vel.norm());
  return MakeCommand(protocol::PlayerCommand::Kind::kTurn, std::clamp(moment, -180.0, 180.0));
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

}  // namespace

protocol::PlayerCommand MakeCommand(protocol::PlayerCommand::Kind kind, double a, double b) {
  protocol::PlayerCommand c;
  c.kind = kind;
  c.a = a;
  c.b = b;
  c.has_b = kind == protocol::PlayerCommand::Kind::kKick;
  return c;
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
    out->push_back(TurnBy(wm, body, diff));
  } else {
    // Near the target, dash only as hard as needed to arrive (accel = power * rate).
    const double needed = (dist - me.vel.norm()) / body.dash_power_rate;
    out->push_back(
        MakeCommand(protocol::PlayerCommand::Kind::kDash, std::clamp(needed, 20.0, dash_power)));
  }
  return true;
}

bool TurnToFace(const WorldModel& wm, const BodyParams& body, double angle, double tolerance,
                std::vector<protocol::PlayerCommand>* out) {
  const double diff = Normalize(angle - wm.self().body);
  if (std::fabs(diff) <= tolerance) return false;
  out->push_back(TurnBy(wm, body, diff));
  return true;
}

void TurnNeckToward(const WorldModel& wm, const Vec2& point,
                    std::vector<protocol::PlayerCommand>* out) {
  const SelfState& me = wm.self();
  const double want = std::clamp(Normalize(AngleOf(point - me.pos) - me.body), Rad(-90), Rad(90));
  const double turn = Deg(want - me.neck);
  if (std::fabs(turn) >= 1) {
    out->push_back(MakeCommand(protocol::PlayerCommand::Kind::kTurnNeck, turn));
  }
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

bool KickTo(const WorldModel& wm, const BodyParams& body, const Vec2& velocity,
            std::vector<protocol::PlayerCommand>* out) {
  const std::optional<KickPlan> k = PlanKick(wm, body, velocity);
  if (!k) return false;
  out->push_back(MakeCommand(protocol::PlayerCommand::Kind::kKick, k->power, k->direction));
  return true;
}

void TrapBall(const WorldModel& wm, const BodyParams& body,
              std::vector<protocol::PlayerCommand>* out) {
  if (wm.ball() && wm.ball()->vel.norm() > 0.1) KickTo(wm, body, Vec2::Zero(), out);
}

double PassSpeed(double distance, double end_speed, const BodyParams& body) {
  return std::min(body.ball_speed_max, distance * (1 - body.ball_decay) + end_speed);
}

Vec2 BallAfter(const Estimate& ball, int cycles, double decay) {
  Vec2 p = ball.pos, v = ball.vel;
  for (int i = 0; i < cycles; ++i) {
    p += v;
    v *= decay;
  }
  return p;
}

}  // namespace mural::agent
