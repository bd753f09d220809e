#include "agent/skills/more_skills.h"

#include <algorithm>
#include <cmath>

#include "agent/world/angles.h"

namespace mural::agent {
namespace {

protocol::PlayerCommand Cmd(protocol::PlayerCommand::Kind kind, double a, double b = 0) {
  protocol::PlayerCommand c;
  c.kind = kind;
  c.a = a;
  c.b = b;
  c.has_b = kind == protocol::PlayerCommand::Kind::kKick;
  return c;
}

// Turns the body to face `angle` (global); false when already within `tolerance`.
bool TurnToFace(const WorldModel& wm, const BodyParams& body, double angle, double tolerance,
                std::vector<protocol::PlayerCommand>* out) {
  const double diff = Normalize(angle - wm.self().body);
  if (std::fabs(diff) <= tolerance) return false;
  const double moment = Deg(diff) * (1 + body.inertia_moment * wm.self().vel.norm());
  out->push_back(Cmd(protocol::PlayerCommand::Kind::kTurn, std::clamp(moment, -180.0, 180.0)));
  return true;
}

}  // namespace

Skill::Status GotoBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  const SelfState& me = ctx.wm.self();
  const double approach = approach_.value_or(AngleOf(ball->pos - me.pos));
  if (ctx.wm.BallKickable(ctx.body.kickable_area())) {
    const double to_ball = AngleOf(ball->pos - me.pos);
    if (!TurnToFace(ctx.wm, ctx.body, approach_ ? approach : to_ball, Rad(15), ctx.commands)) {
      return Status::kSucceeded;
    }
    return Status::kRunning;
  }
  // A point just behind the ball along the approach, so the player arrives facing it.
  const Vec2 behind = ball->pos + ball->vel - Polar(0.6, approach);
  GoTowards(ctx.wm, ctx.body, behind, 0.3, ctx.commands);
  return Status::kRunning;
}

bool GotoArea::Inside(const std::array<Vec2, 4>& c, const Vec2& p) {
  // Convex quadrilateral: p is on the same side of every edge.
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec2 e = c[(i + 1) % 4] - c[i], q = p - c[i];
    const double cross = e.x() * q.y() - e.y() * q.x();
    const int s = cross > 1e-12 ? 1 : (cross < -1e-12 ? -1 : 0);
    if (s == 0) continue;
    if (sign == 0) sign = s;
    if (s != sign) return false;
  }
  return true;
}

Skill::Status GotoArea::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  if (Inside(corners_, ctx.wm.self().pos)) return Status::kSucceeded;
  const Vec2 centre = (corners_[0] + corners_[1] + corners_[2] + corners_[3]) / 4;
  GoTowards(ctx.wm, ctx.body, centre, 0.3, ctx.commands);
  return Status::kRunning;
}

Skill::Status FollowBall::Execute(const Context& ctx) {
  const std::optional<Estimate>& ball = ctx.wm.ball();
  if (!ball) return Status::kFailed;
  if (--cycles_left_ < 0) return Status::kSucceeded;
  const SelfState& me = ctx.wm.self();
  const Vec2 away = me.pos - ball->pos;
  const Vec2 spot =
      ball->pos + (away.norm() > 1e-9 ? Vec2(away.normalized()) : Vec2(-1, 0)) * distance_;
  if (!GoTowards(ctx.wm, ctx.body, spot, 0.8, ctx.commands)) {
    TurnToFace(ctx.wm, ctx.body, AngleOf(ball->pos - me.pos), Rad(10), ctx.commands);
  }
  return Status::kRunning;
}

Skill::Status GuardGoal::Execute(const Context& ctx) {
  if (--cycles_left_ < 0) return Status::kSucceeded;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  const SelfState& me = ctx.wm.self();
  if (!ball) {
    *ctx.push = std::make_unique<LocateBall>();
    return Status::kRunning;
  }
  if ((ball->pos - me.pos).norm() < 4) {
    *ctx.push = std::make_unique<InterceptBall>(30);
    return Status::kRunning;
  }
  const Vec2 to_ball = ball->pos - goal_;
  const Vec2 spot = goal_ + (to_ball.norm() > 1e-9 ? Vec2(to_ball.normalized()) : Vec2(1, 0)) * 2.0;
  if (!GoTowards(ctx.wm, ctx.body, spot, 0.5, ctx.commands)) {
    TurnToFace(ctx.wm, ctx.body, AngleOf(ball->pos - me.pos), Rad(10), ctx.commands);
  }
  return Status::kRunning;
}

Skill::Status LocateBall::Execute(const Context& ctx) {
  if (ctx.wm.ball()) return Status::kSucceeded;
  if (++turns_ > 7) return Status::kFailed;
  ctx.commands->push_back(Cmd(protocol::PlayerCommand::Kind::kTurn,
                              60 * (1 + ctx.body.inertia_moment * ctx.wm.self().vel.norm())));
  return Status::kRunning;
}

Skill::Status ScanField::Execute(const Context& ctx) {
  if (use_body_) {
    if (step_++ >= 6) return Status::kSucceeded;
    ctx.commands->push_back(Cmd(protocol::PlayerCommand::Kind::kTurn,
                                60 * (1 + ctx.body.inertia_moment * ctx.wm.self().vel.norm())));
    return Status::kRunning;
  }
  // Neck: to -90, then +90 in two steps of 90, then back to the front.
  static constexpr double kTargets[] = {-90, 0, 90, 0};
  if (step_ >= 4) return Status::kSucceeded;
  const double turn = kTargets[step_++] - Deg(ctx.wm.self().neck);
  if (std::fabs(turn) >= 1)
    ctx.commands->push_back(Cmd(protocol::PlayerCommand::Kind::kTurnNeck, turn));
  return Status::kRunning;
}

Skill::Status LookAround::Execute(const Context& ctx) {
  static constexpr double kTargets[] = {-60, 0, 60};
  const double turn = kTargets[(cycles_++ / 2) % 3] - Deg(ctx.wm.self().neck);
  if (std::fabs(turn) >= 1)
    ctx.commands->push_back(Cmd(protocol::PlayerCommand::Kind::kTurnNeck, turn));
  return Status::kRunning;
}

Skill::Status TurnBall::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  if (!ctx.wm.BallKickable(ctx.body.kickable_area())) return Status::kFailed;
  const SelfState& me = ctx.wm.self();
  const Estimate& ball = *ctx.wm.ball();
  const double where = Normalize(AngleOf(ball.pos - me.pos) - me.body);
  if (std::fabs(Normalize(where - direction_)) < Rad(15) && ball.vel.norm() < 0.1) {
    return Status::kSucceeded;
  }
  // Place the ball 0.6 m out in the wanted direction next cycle, at most a quarter turn at
  // a time so it never leaves the kickable area.
  const double step = std::clamp(Normalize(direction_ - where), Rad(-45), Rad(45));
  const Vec2 spot = me.pos + me.vel + Polar(0.55, me.body + where + step);
  // The ball moves by its velocity after the kick, then slows: aim for a velocity that
  // lands it on the spot (and it stops nearly there).
  if (std::optional<KickPlan> k = PlanKick(ctx.wm, ctx.body, spot - ball.pos)) {
    ctx.commands->push_back(Cmd(protocol::PlayerCommand::Kind::kKick, k->power, k->direction));
  }
  return Status::kRunning;
}

Skill::Status ReceivePass::Execute(const Context& ctx) {
  if (++cycles_ > timeout_) return Status::kFailed;
  if (ctx.wm.BallKickable(ctx.body.kickable_area())) return Status::kSucceeded;
  const std::optional<Estimate>& ball = ctx.wm.ball();
  const SelfState& me = ctx.wm.self();
  if (ball && ball->vel.norm() > 0.3 && ball->vel.dot(me.pos - ball->pos) > 0) {
    *ctx.push = std::make_unique<InterceptBall>(60);
    return Status::kRunning;
  }
  if (ball) TurnNeckToward(ctx.wm, ball->pos, ctx.commands);
  return Status::kRunning;
}

std::unique_ptr<Skill> OpponentBehaviour(bool application) {
  if (application) return std::make_unique<WatchBall>();
  return std::make_unique<Stand>();
}

}  // namespace mural::agent
