// Physics, stamina, referee and determinism of the simulated world (sim/world.h).
//
// Every expected number below is computed by hand from the formulas of
// shared/reference/soccer-server-facts.md (section numbers in the comments), with noise off
// (ball_rand = player_rand = kick_rand = 0) except in the determinism tests. The hand
// computation is written next to each assertion. Conventions (facts sheet header): x toward
// the right goal, y positive = "bottom", angles clockwise positive; positions are metres,
// velocities metres per cycle.
#include "sim/world.h"

#include <cmath>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/params.h"
#include "sim/protocol/codec.h"
#include "sim/protocol/messages.h"

namespace mural::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kTol = 1e-9;

ServerParams NoNoise() { return ServerParams::NoiseOff(); }

class WorldTest : public ::testing::Test {
 protected:
  void SetUp() override { Make(NoNoise()); }

  // Three players as in the reference traces: p0 = Ref 1, p1 = Ref 2, o1 = Opp 1; play_on;
  // p0 at the centre facing 0, everyone else and the ball far away (no collisions).
  void Make(const ServerParams& params, World::Options options = World::Options()) {
    world_.emplace(params, /*seed=*/1, options);
    p0_ = *world_->Connect("Ref", false, 15);
    p1_ = *world_->Connect("Ref", false, 15);
    o1_ = *world_->Connect("Opp", false, 15);
    world_->Trainer(ChangeMode("play_on"));
    world_->Trainer(MoveBall(30, 30));
    world_->Trainer(MovePlayer("Ref", 1, 0, 0, 0));
    world_->Trainer(MovePlayer("Ref", 2, -40, 30, 0));
    world_->Trainer(MovePlayer("Opp", 1, -40, -30, 0));
  }

  World& w() { return *world_; }
  const PlayerState& P0() { return world_->player(p0_); }

  void Cmd(int id, const protocol::PlayerCommand& c) { ASSERT_TRUE(world_->Command(id, c).ok()); }

  // Steps once and returns the sense_body queued for `id` in that step.
  protocol::SenseBody StepAndSense(int id) {
    world_->Step();
    std::optional<protocol::SenseBody> sb;
    for (const protocol::ServerMessage& m : world_->TakeMessages(id)) {
      if (const auto* s = std::get_if<protocol::SenseBody>(&m)) sb = *s;
    }
    EXPECT_TRUE(sb.has_value()) << "no sense_body after a step";
    return sb.value_or(protocol::SenseBody());
  }

  std::optional<World> world_;
  int p0_ = 0, p1_ = 0, o1_ = 0;
};

// --- Dash (facts §3.4, §3.2) -----------------------------------------------------------------

TEST_F(WorldTest, DashFromRest) {
  Cmd(p0_, Dash(100));
  const protocol::SenseBody sb = StepAndSense(p0_);
  // accel = effort 1 * power 100 * rate 1 (D = 0) * dash_power_rate 0.006 = 0.6 along body 0;
  // vel = 0 + 0.6; pos = 0 + 0.6 = 0.6; vel *= decay 0.4 -> 0.24.
  EXPECT_NEAR(P0().pos.x(), 0.6, kTol);
  EXPECT_NEAR(P0().pos.y(), 0.0, kTol);
  EXPECT_NEAR(P0().vel.x(), 0.24, kTol);
  EXPECT_NEAR(P0().vel.y(), 0.0, kTol);
  // sense_body speed = |vel| rounded to 0.01 = 0.24, direction 0 relative to the head.
  EXPECT_NEAR(sb.speed, 0.24, kTol);
  EXPECT_EQ(sb.speed_dir, 0);
  EXPECT_EQ(sb.dash, 1);
  EXPECT_EQ(w().time(), 1);
}

// A velocity of zero has direction 0 for the server (PVector::th() is 0 when x and y are 0,
// negative zeros too), so its sense_body direction is minus the head's: facing -90, that is
// 90. atan2(0, -0.0) is 180 degrees, and we printed (speed 0 -90) where rcssserver prints
// (speed 0 90) (issue 28, a held-out real-server scenario).
TEST_F(WorldTest, AZeroSpeedPointsAlongTheServersZeroDirection) {
  world_->Trainer(MovePlayer("Ref", 1, 0, 0, -90, -0.0, 0.0));
  ASSERT_TRUE(std::signbit(P0().vel.x()));
  const protocol::SenseBody sb = w().SenseBody(p0_);
  EXPECT_EQ(sb.speed, 0);
  EXPECT_EQ(sb.speed_dir, 90);
  world_->Trainer(MovePlayer("Ref", 1, 0, 0, -90, -0.0, -0.0));
  EXPECT_EQ(w().SenseBody(p0_).speed_dir, 90);
}

// rcssserver counts a kick in sense_body only when it takes effect (Player::kick increments
// M_kick_count after the mode and reach checks), and only one body command per cycle.
TEST_F(WorldTest, OnlyAKickThatTakesEffectIsCounted) {
  Cmd(p0_, Kick(100, 0));  // the ball is at (30, 30), out of reach
  EXPECT_EQ(StepAndSense(p0_).kick, 0);
  world_->Trainer(MoveBall(0.5, 0));
  Cmd(p0_, Kick(100, 0));
  Cmd(p0_, Kick(100, 0));  // a second one in the cycle is dropped
  EXPECT_EQ(StepAndSense(p0_).kick, 1);
}

// A turn_neck (or turn) changes the neck on arrival, but sees show the body and neck the last
// step committed (rcssserver: VisualSenderPlayer::calcRadDir subtracts angleNeckCommitted,
// Player::angleFromBody uses M_angle_body_committed); the step commits them. p0 at the centre
// facing 0: the right goal straight ahead, and 90 degrees to the side after the neck turns.
TEST_F(WorldTest, SeesShowTheBodyAndNeckTheLastStepCommitted) {
  auto goal_dir = [](const protocol::See& see) -> std::optional<double> {
    for (const protocol::SeenObject& o : see.objects) {
      if (o.name.kind == protocol::ObjectName::Kind::kGoal && o.name.id == "r") return o.dir;
    }
    return std::nullopt;
  };
  Cmd(p0_, TurnNeck(90));
  EXPECT_NEAR(P0().neck, Deg2Rad(90), kTol);  // on arrival
  ASSERT_TRUE(goal_dir(w().See(p0_)).has_value());
  EXPECT_EQ(*goal_dir(w().See(p0_)), 0);  // still the committed gaze
  w().Step();
  EXPECT_FALSE(goal_dir(w().See(p0_)).has_value());  // now out of the view cone
  Cmd(p0_, Turn(-90));
  EXPECT_FALSE(goal_dir(w().See(p0_)).has_value());
  w().Step();
  ASSERT_TRUE(goal_dir(w().See(p0_)).has_value());
  EXPECT_EQ(*goal_dir(w().See(p0_)), 0);  // body -90 + neck 90
}

TEST_F(WorldTest, DashIsAppliedAtTheNextStepNotOnArrival) {
  Cmd(p0_, Dash(100));
  // Dash is only recorded on arrival (facts §3.1): nothing moved yet.
  EXPECT_EQ(P0().pos.x(), 0.0);
  EXPECT_EQ(P0().vel.x(), 0.0);
  EXPECT_EQ(P0().stamina, 8000);
}

TEST_F(WorldTest, RepeatedDashApproachesSteadySpeedAndNeverExceedsTheCap) {
  // Pre-decay speed (the per-cycle displacement) u_n = 0.4 * u_(n-1) + 0.6, u_0 = 0, so
  // u_n = 1 - 0.4^n -> 1.0 = 100 * 0.006 * effort 1 / (1 - 0.4) (facts §3.4 "max steady
  // speed"), below player_speed_max 1.05. Stamina: -100 + 45 per cycle, 8000 - 30*55 = 6350
  // after 30 cycles, always >= 4800, so effort stays 1.
  double last_x = P0().pos.x();
  for (int n = 1; n <= 30; ++n) {
    Cmd(p0_, Dash(100));
    const protocol::SenseBody sb = StepAndSense(p0_);
    const double step = P0().pos.x() - last_x;
    last_x = P0().pos.x();
    EXPECT_NEAR(step, 1.0 - std::pow(0.4, n), 1e-9) << "cycle " << n;
    EXPECT_LE(step, 1.05) << "cycle " << n;
    EXPECT_LE(sb.speed, 1.05) << "cycle " << n;
    // Reported (post-decay) speed = 0.4 * u_n, rounded to 0.01.
    EXPECT_NEAR(sb.speed, std::round(0.4 * (1.0 - std::pow(0.4, n)) * 100) / 100, 1e-9)
        << "cycle " << n;
  }
  EXPECT_NEAR(P0().stamina, 6350, kTol);
  EXPECT_EQ(P0().effort, 1.0);
  // 0.4^30 ~ 1e-12: the steady state, u = 1.0, reported speed 0.4.
  EXPECT_NEAR(P0().vel.x(), 0.4, 1e-9);
}

TEST_F(WorldTest, SpeedIsClampedToPlayerSpeedMax) {
  // Player already moving at 1.0: vel = 1.0 + 0.6 = 1.6 > 1.05 -> scaled to 1.05 (facts
  // §3.2 step 1); pos += 1.05; vel = 1.05 * 0.4 = 0.42.
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 1.0, 0.0));
  Cmd(p0_, Dash(100));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 1.05, kTol);
  EXPECT_NEAR(P0().vel.x(), 0.42, kTol);
}

TEST_F(WorldTest, SpeedIsOnlyClampedInACycleWithAcceleration) {
  // No dash: no acceleration, so no speed clamp (facts §3.2 step 1): a trainer-given 2.0
  // stays 2.0 for this cycle: pos += 2.0, vel = 2.0 * 0.4 = 0.8.
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 2.0, 0.0));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 2.0, kTol);
  EXPECT_NEAR(P0().vel.x(), 0.8, kTol);
}

TEST_F(WorldTest, PlayerAccelerationIsClampedToPlayerAccelMax) {
  ServerParams p = NoNoise();
  p.dash_power_rate = 0.02;
  Make(p);
  // accel = 100 * 0.02 = 2.0 > player_accel_max 1.0 -> 1.0; vel 1.0 (<= 1.05); pos 1.0;
  // vel 0.4.
  Cmd(p0_, Dash(100));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 1.0, kTol);
  EXPECT_NEAR(P0().vel.x(), 0.4, kTol);
}

TEST_F(WorldTest, SideDash90) {
  // D = 90: rate = side_dash_rate 0.4 + 0.6 * (1 - 90/90) = 0.4; accel = 100 * 0.4 * 0.006
  // = 0.24 toward body + 90 deg = +y ("bottom"). pos = (0, 0.24), vel = (0, 0.096).
  // Stamina cost is still the power: 8000 - 100 + 45 = 7945.
  Cmd(p0_, Dash(100, 90));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_NEAR(P0().pos.x(), 0.0, kTol);
  EXPECT_NEAR(P0().pos.y(), 0.24, kTol);
  EXPECT_NEAR(P0().vel.y(), 0.096, kTol);
  EXPECT_NEAR(P0().stamina, 7945, kTol);
  // sense_body: |vel| = 0.096 -> 0.1; direction 90 relative to head (truncated int).
  EXPECT_NEAR(sb.speed, 0.1, kTol);
  EXPECT_EQ(sb.speed_dir, 90);
}

TEST_F(WorldTest, SideDashMinus45) {
  // D = -45: rate = 0.4 + 0.6 * (1 - 45/90) = 0.7; accel = 100 * 0.7 * 0.006 = 0.42 toward
  // -45 deg: (0.42 cos45, -0.42 sin45) = (0.296985, -0.296985).
  Cmd(p0_, Dash(100, -45));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 0.42 * std::sqrt(0.5), kTol);
  EXPECT_NEAR(P0().pos.y(), -0.42 * std::sqrt(0.5), kTol);
}

TEST_F(WorldTest, BackDashWithDirection180) {
  // `(dash 100 180)`: |D| = 180 > 90: rate = back_dash_rate 0.7 - (0.7 - 0.4) * (1 - 90/90)
  // = 0.7; accel = 100 * 0.7 * 0.006 = 0.42 toward body + 180 = -x. pos = -0.42,
  // vel = -0.168. Forward power: cost 100, stamina 7945.
  Cmd(p0_, Dash(100, 180));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), -0.42, kTol);
  EXPECT_NEAR(P0().pos.y(), 0.0, kTol);
  EXPECT_NEAR(P0().vel.x(), -0.168, kTol);
  EXPECT_NEAR(P0().stamina, 7945, kTol);
}

TEST_F(WorldTest, BackDash135) {
  // |D| = 135: rate = 0.7 - 0.3 * (1 - 45/90) = 0.55; accel = 100 * 0.55 * 0.006 = 0.33
  // toward 135 deg: (-0.33 cos45, 0.33 sin45) = (-0.233345, 0.233345).
  Cmd(p0_, Dash(100, 135));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), -0.33 * std::sqrt(0.5), kTol);
  EXPECT_NEAR(P0().pos.y(), 0.33 * std::sqrt(0.5), kTol);
}

TEST_F(WorldTest, NegativeDashPowerIsClampedToZero) {
  // min_dash_power = 0 (facts §2.1): `(dash -100)` becomes power 0: no motion, no cost
  // (stamina 8000 - 0, recovery inc = min(45, 8000 - 8000) = 0), but it counts as a dash.
  Cmd(p0_, Dash(-100));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_EQ(P0().pos.x(), 0.0);
  EXPECT_EQ(P0().vel.x(), 0.0);
  EXPECT_EQ(P0().stamina, 8000);
  EXPECT_EQ(sb.dash, 1);
}

TEST_F(WorldTest, DashPowerAbove100IsClamped) {
  // power 150 -> 100: same as dash 100: pos 0.6, stamina 7945.
  Cmd(p0_, Dash(150));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 0.6, kTol);
  EXPECT_NEAR(P0().stamina, 7945, kTol);
}

TEST_F(WorldTest, OneBodyCommandPerCycle) {
  // The second body command of a cycle is dropped (facts §3.1): the turn does nothing.
  Cmd(p0_, Dash(100));
  Cmd(p0_, Turn(90));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_EQ(P0().body, 0.0);
  EXPECT_EQ(sb.turn, 0);
  EXPECT_EQ(sb.dash, 1);
  EXPECT_NEAR(P0().pos.x(), 0.6, kTol);
}

// --- Ball movement (facts §3.2) ----------------------------------------------------------------

TEST_F(WorldTest, BallDecay) {
  // Ball at (0, 0) moving at (1, 0), no acceleration: pos += vel, then vel *= 0.94.
  // x_1 = 1.0, x_2 = 1.0 + 0.94 = 1.94, x_3 = 1.94 + 0.8836 = 2.8236,
  // x_4 = 2.8236 + 0.830584 = 3.654184; vel_4 = 0.94^4 = 0.78074896.
  w().Trainer(MoveBall(0, 0, 1.0, 0.0));
  const double expected_x[] = {1.0, 1.94, 2.8236, 3.654184};
  for (int n = 0; n < 4; ++n) {
    w().Step();
    EXPECT_NEAR(w().ball().pos.x(), expected_x[n], kTol) << "cycle " << n + 1;
    EXPECT_NEAR(w().ball().vel.x(), std::pow(0.94, n + 1), kTol) << "cycle " << n + 1;
    EXPECT_EQ(w().ball().pos.y(), 0.0);
  }
}

TEST_F(WorldTest, BallSpeedIsClampedTo3) {
  // Ball 0.5 m ahead of p0 and already moving at (2, 0). Kick 100 0:
  // dist_ball = 0.5 - 0.385 = 0.115; eff = 100 * 0.027 * (1 - 0 - 0.25 * 0.115 / 0.7)
  // = 2.7 * 0.958929 = 2.589107 (< 2.7, not accel-clamped). vel = 2 + 2.589107 = 4.589107
  // > ball_speed_max 3.0 -> 3.0; pos = 0.5 + 3.0 = 3.5; vel = 3.0 * 0.94 = 2.82.
  w().Trainer(MoveBall(0.5, 0, 2.0, 0.0));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), 3.5, kTol);
  EXPECT_NEAR(w().ball().vel.x(), 2.82, kTol);
}

TEST_F(WorldTest, BallAccelerationIsClampedTo2_7) {
  // Two kickers in one cycle add their accelerations (facts §3.6). p0 at (0, 0) facing 0,
  // p1 at (1, 0) facing 180, ball at (0.5, 0) between them: for both dir_diff = 0,
  // dist_ball = 0.115, eff = 2.589107. p0 kicks 100 0 (toward +x), p1 kicks 100 180
  // (body 180 + 180 = +x). Sum 5.178214 > ball_accel_max 2.7 -> 2.7; vel 2.7 (< 3);
  // pos = 0.5 + 2.7 = 3.2; vel = 2.7 * 0.94 = 2.538.
  w().Trainer(MovePlayer("Ref", 2, 1.0, 0, 180));
  w().Trainer(MoveBall(0.5, 0));
  Cmd(p0_, Kick(100, 0));
  Cmd(p1_, Kick(100, 180));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), 3.2, 1e-9);
  EXPECT_NEAR(w().ball().pos.y(), 0.0, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), 2.538, 1e-9);
}

// --- Turn and neck (facts §3.5) ----------------------------------------------------------------

TEST_F(WorldTest, TurnAtRest) {
  // At rest: body += 60 / (1 + 5 * 0) = 60 deg, applied at once.
  Cmd(p0_, Turn(60));
  EXPECT_NEAR(P0().body, Deg2Rad(60), kTol);
  w().Step();
  // The look prints the body as rounded integer degrees: 60.
  EXPECT_THAT(protocol::FormatGlobalView(w().Look()), HasSubstr("((p \"Ref\" 1) 0 0 0 0 60 0)"));
}

TEST_F(WorldTest, TurnWithInertia) {
  // Moving at 0.4: 60 / (1 + inertia_moment 5 * 0.4) = 60 / 3 = 20 deg.
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 0.4, 0.0));
  Cmd(p0_, Turn(60));
  EXPECT_NEAR(Rad2Deg(P0().body), 20.0, 1e-9);
}

TEST_F(WorldTest, TurnWithInertiaNegativeMoment) {
  // Moving at |(0.6, 0.8)| = 1.0: -90 / (1 + 5 * 1.0) = -15 deg.
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 0.6, 0.8));
  Cmd(p0_, Turn(-90));
  EXPECT_NEAR(Rad2Deg(P0().body), -15.0, 1e-9);
}

TEST_F(WorldTest, TurnMomentIsClampedTo180) {
  // 250 -> maxmoment 180: body 180 deg (= -180; the server keeps (-pi, pi]).
  Cmd(p0_, Turn(250));
  EXPECT_NEAR(std::fabs(Rad2Deg(P0().body)), 180.0, 1e-9);
}

TEST_F(WorldTest, TurnNeckIsClampedTo90) {
  // neck = clamp(neck + clamp(M, +-180), +-90) (facts §3.5).
  Cmd(p0_, TurnNeck(60));  // 0 + 60 = 60
  EXPECT_NEAR(Rad2Deg(P0().neck), 60.0, 1e-9);
  protocol::SenseBody sb = StepAndSense(p0_);
  // head_angle is truncated (facts §5): 60 deg through the server's degree/radian
  // conversions reads back as 59.999999999999993 -> 59 (the trace shows 30 -> 29 likewise).
  EXPECT_EQ(sb.head_angle, 59);
  EXPECT_EQ(sb.turn_neck, 1);
  Cmd(p0_, TurnNeck(60));  // 60 + 60 = 120 -> 90
  EXPECT_NEAR(Rad2Deg(P0().neck), 90.0, 1e-9);
  sb = StepAndSense(p0_);
  EXPECT_EQ(sb.head_angle, 90);
  Cmd(p0_, TurnNeck(-200));  // moment -200 -> -180; 90 - 180 = -90
  EXPECT_NEAR(Rad2Deg(P0().neck), -90.0, 1e-9);
  w().Step();
  Cmd(p0_, TurnNeck(-10));  // -90 - 10 = -100 -> -90
  EXPECT_NEAR(Rad2Deg(P0().neck), -90.0, 1e-9);
  // The neck never moves the body.
  EXPECT_EQ(P0().body, 0.0);
}

TEST_F(WorldTest, TurnNeckIsAllowedWithABodyCommand) {
  // turn_neck is not a body command (facts §3.1): turn 30 and turn_neck 30 in one cycle.
  Cmd(p0_, Turn(30));
  Cmd(p0_, TurnNeck(30));
  EXPECT_NEAR(Rad2Deg(P0().body), 30.0, 1e-9);
  EXPECT_NEAR(Rad2Deg(P0().neck), 30.0, 1e-9);
}

// --- Kick (facts §3.6) ---------------------------------------------------------------------------

TEST_F(WorldTest, KickBallStraightAheadAt0_5) {
  // Ball 0.5 m straight ahead: dir_diff 0; dist_ball = 0.5 - 0.385 = 0.115;
  // eff = 100 * 0.027 * (1 - 0 - 0.25 * 0.115 / 0.7) = 2.7 * (1 - 0.0410714) = 2.5891071.
  // After the step: pos = 0.5 + 2.5891071 = 3.0891071; vel = 2.5891071 * 0.94 = 2.4337607
  // (the trace's kick_d0.5_a0_p100_k0 shows 2.43376).
  w().Trainer(MoveBall(0.5, 0));
  Cmd(p0_, Kick(100, 0));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_NEAR(w().ball().pos.x(), 3.0891071428571, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), 2.4337607142857, 1e-9);
  EXPECT_NEAR(w().ball().vel.y(), 0.0, 1e-12);
  EXPECT_EQ(sb.kick, 1);
}

TEST_F(WorldTest, KickWithPowerAndDirection) {
  // Ball 0.5 ahead, kick 60 30: eff = 60 * 0.027 * 0.9589286 = 1.5534643 toward 30 deg.
  // vel after step = 1.5534643 * 0.94 * (cos 30, sin 30) = (1.2646192, 0.7301282)
  // (trace kick_d0.5_a0_p60_k30: 1.26462 0.730128);
  // pos = (0.5 + 1.5534643 cos 30, 1.5534643 sin 30) = (1.8453395, 0.7767321).
  w().Trainer(MoveBall(0.5, 0));
  Cmd(p0_, Kick(60, 30));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), 1.8453395, 1e-6);
  EXPECT_NEAR(w().ball().pos.y(), 0.7767321, 1e-6);
  EXPECT_NEAR(w().ball().vel.x(), 1.2646192, 1e-6);
  EXPECT_NEAR(w().ball().vel.y(), 0.7301282, 1e-6);
}

TEST_F(WorldTest, KickBallAt0_7) {
  // dist_ball = 0.7 - 0.385 = 0.315; eff = 2.7 * (1 - 0.25 * 0.315 / 0.7) = 2.7 * 0.8875
  // = 2.39625; vel = 2.39625 * 0.94 = 2.252475 (trace: 2.25248); pos = 0.7 + 2.39625.
  w().Trainer(MoveBall(0.7, 0));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), 3.09625, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), 2.252475, 1e-9);
}

TEST_F(WorldTest, KickBallAt45DegreesOffBody) {
  // Ball at distance 0.7, 45 deg right of the body: (0.7 cos45, 0.7 sin45).
  // dir_diff = pi/4 -> 0.25 * 0.25 = 0.0625; dist_ball 0.315 -> 0.1125;
  // eff = 2.7 * (1 - 0.0625 - 0.1125) = 2.7 * 0.825 = 2.2275, along the body (kick dir 0):
  // vel = (2.2275 * 0.94, 0) = (2.09385, 0); pos = (0.494975 + 2.2275, 0.494975).
  const double c = 0.7 * std::sqrt(0.5);
  w().Trainer(MoveBall(c, c));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), c + 2.2275, 1e-9);
  EXPECT_NEAR(w().ball().pos.y(), c, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), 2.09385, 1e-9);
  EXPECT_NEAR(w().ball().vel.y(), 0.0, 1e-12);
}

TEST_F(WorldTest, KickBallAt90DegreesOffBody) {
  // Ball 0.5 m on the left (-y) side: dir_diff = pi/2 -> 0.125; dist_ball 0.115 -> 0.0410714;
  // eff = 2.7 * (1 - 0.125 - 0.0410714) = 2.7 * 0.8339286 = 2.2516071, kick dir 0 (+x).
  // vel = 2.2516071 * 0.94 = 2.1165107.
  w().Trainer(MoveBall(0, -0.5));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_NEAR(w().ball().vel.x(), 2.1165107142857, 1e-9);
  EXPECT_NEAR(w().ball().pos.x(), 2.2516071428571, 1e-9);
  EXPECT_NEAR(w().ball().pos.y(), -0.5, 1e-9);
}

TEST_F(WorldTest, KickBallBehind) {
  // Ball 0.5 m behind: dir_diff = pi -> 0.25; factor = 1 - 0.25 - 0.0410714 = 0.7089286;
  // eff = 2.7 * 0.7089286 = 1.9141071; kick 100 180 -> toward -x.
  // pos = -0.5 - 1.9141071 = -2.4141071; vel = -1.9141071 * 0.94 = -1.7992607.
  w().Trainer(MoveBall(-0.5, 0));
  Cmd(p0_, Kick(100, 180));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), -2.4141071428571, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), -1.7992607142857, 1e-9);
}

TEST_F(WorldTest, KickDirectionIsRelativeToBody) {
  // Body 90 (facing +y), ball 0.5 m ahead at (0, 0.5): dir_diff 0, eff 2.5891071; kick
  // direction -90 -> global 0 (+x). vel = (2.4337607, 0); pos = (2.5891071, 0.5).
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 90));
  w().Trainer(MoveBall(0, 0.5));
  Cmd(p0_, Kick(100, -90));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), 2.5891071428571, 1e-9);
  EXPECT_NEAR(w().ball().pos.y(), 0.5, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), 2.4337607142857, 1e-9);
}

TEST_F(WorldTest, KickAtTheEdgeOfTheKickableArea) {
  // Ball at 1.08 (< kickable_area 1.085): dist_ball = 0.695;
  // eff = 2.7 * (1 - 0.25 * 0.695 / 0.7) = 2.7 * 0.7517857 = 2.0298214;
  // vel = 2.0298214 * 0.94 = 1.9080321.
  w().Trainer(MoveBall(1.08, 0));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_NEAR(w().ball().vel.x(), 1.9080321428571, 1e-9);
}

TEST_F(WorldTest, KickOutOfKickableAreaHasNoEffect) {
  // Ball at 1.1 > kickable_area 0.3 + 0.085 + 0.7 = 1.085: the kick fails; ball stays at
  // rest. rcssserver does not count it in sense_body (M_kick_count grows only after the
  // kick took effect).
  w().Trainer(MoveBall(1.1, 0));
  Cmd(p0_, Kick(100, 0));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_EQ(w().ball().pos.x(), 1.1);
  EXPECT_EQ(w().ball().vel.x(), 0.0);
  EXPECT_EQ(sb.kick, 0);
}

TEST_F(WorldTest, KickPowerIsClampedTo100) {
  // 150 -> 100: same as KickBallStraightAheadAt0_5: vel 2.4337607.
  w().Trainer(MoveBall(0.5, 0));
  Cmd(p0_, Kick(150, 0));
  w().Step();
  EXPECT_NEAR(w().ball().vel.x(), 2.4337607142857, 1e-9);
}

TEST_F(WorldTest, KickFailsBeforeKickOff) {
  // Kicks fail in before_kick_off (facts §3.6); nothing moves in that mode anyway.
  w().Trainer(ChangeMode("before_kick_off"));
  w().Trainer(MoveBall(0.5, 0));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_EQ(w().ball().pos.x(), 0.5);
  EXPECT_EQ(w().ball().vel.x(), 0.0);
}

// --- Collisions (facts §3.3) ---------------------------------------------------------------------

TEST_F(WorldTest, TrainerPlacingTwoPlayersOverlappingSeparatesThem) {
  // p0 at (0, 0) moving (0.5, 0); p1 placed at (0.2, 0) moving (-0.3, 0): 0.2 < 2 * 0.3.
  // Midpoint (0.1, 0), axis +x: p0 -> 0.1 - 0.3 = -0.2, p1 -> 0.1 + 0.3 = 0.4 (+-1e-10).
  // Velocities * -0.1: p0 0.5 -> -0.05, p1 -0.3 -> 0.03.
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 0.5, 0.0));
  w().Trainer(MovePlayer("Ref", 2, 0.2, 0, 180, -0.3, 0.0));
  EXPECT_NEAR(P0().pos.x(), -0.2, 1e-9);
  EXPECT_NEAR(w().player(p1_).pos.x(), 0.4, 1e-9);
  EXPECT_NEAR(P0().pos.y(), 0.0, 1e-12);
  EXPECT_NEAR(P0().vel.x(), -0.05, 1e-12);
  EXPECT_NEAR(w().player(p1_).vel.x(), 0.03, 1e-12);
  // Now exactly 0.6 (+2e-10) apart: no overlap left.
  EXPECT_GE(w().player(p1_).pos.x() - P0().pos.x(), 0.6);
}

TEST_F(WorldTest, AMoveThatCausesNoOverlapDoesNotBounceEarlierColliders) {
  // As above, p0 ends at vel -0.05 after the overlap is resolved. A later trainer move of
  // a far player overlaps nobody, so it must not multiply p0's velocity by -0.1 again
  // ("after the loop every collided object gets vel *= -0.1": only the objects that collided
  // in that resolution). Expected p0 vel stays -0.05, p1 stays 0.03.
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 0.5, 0.0));
  w().Trainer(MovePlayer("Ref", 2, 0.2, 0, 180, -0.3, 0.0));
  w().Trainer(MovePlayer("Opp", 1, 20, 20, 0));
  // SUSPECTED SIMULATOR BUG if this fails: the collision flags of the first move are kept
  // until the next Step, so every later ResolveCollisions() call scales those players'
  // velocities by -0.1 once more (-0.05 -> 0.005).
  EXPECT_NEAR(P0().vel.x(), -0.05, 1e-12);
  EXPECT_NEAR(w().player(p1_).vel.x(), 0.03, 1e-12);
}

TEST_F(WorldTest, PlayersCollidingDuringAStep) {
  // p0 at (0, 0) moving (0.5, 0); p1 at rest at (0.8, 0) (0.8 apart: no overlap yet).
  // Step: p0 -> 0.5 (vel 0.5 * 0.4 = 0.2), p1 stays: 0.3 apart < 0.6. Midpoint 0.65:
  // p0 -> 0.35, p1 -> 0.95; vel * -0.1: p0 -0.02, p1 0 (-0).
  w().Trainer(MovePlayer("Ref", 1, 0, 0, 0, 0.5, 0.0));
  w().Trainer(MovePlayer("Ref", 2, 0.8, 0, 0));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_NEAR(P0().pos.x(), 0.35, 1e-9);
  EXPECT_NEAR(w().player(p1_).pos.x(), 0.95, 1e-9);
  EXPECT_NEAR(P0().vel.x(), -0.02, 1e-12);
  EXPECT_EQ(w().player(p1_).vel.x(), 0.0);
  EXPECT_TRUE(sb.collision_player);
  EXPECT_FALSE(sb.collision_ball);
  EXPECT_THAT(protocol::FormatSenseBody(sb, 15), HasSubstr("(collision (player))"));
  // The next cycle, with no overlap, reports none again.
  const protocol::SenseBody next = StepAndSense(p0_);
  EXPECT_FALSE(next.collision_player);
  EXPECT_THAT(protocol::FormatSenseBody(next, 15), HasSubstr("(collision none)"));
}

TEST_F(WorldTest, BallPlayerOverlapInPlayOn) {
  // p0 at rest at (0, 0); ball at (0.6, 0) moving (-0.4, 0). Step: ball -> 0.2 (vel -0.376).
  // 0.2 < 0.385: separated symmetrically about the midpoint 0.1 by 0.385 / 2 = 0.1925 each:
  // ball -> 0.2925, p0 -> -0.0925. Ball vel -0.376 * -0.1 = 0.0376; p0 vel 0.
  w().Trainer(MoveBall(0.6, 0, -0.4, 0.0));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_NEAR(w().ball().pos.x(), 0.2925, 1e-9);
  EXPECT_NEAR(P0().pos.x(), -0.0925, 1e-9);
  EXPECT_NEAR(w().ball().vel.x(), 0.0376, 1e-12);
  EXPECT_EQ(P0().vel.x(), 0.0);
  EXPECT_TRUE(sb.collision_ball);
  EXPECT_THAT(protocol::FormatSenseBody(sb, 15), HasSubstr("(collision (ball))"));
}

TEST_F(WorldTest, BallPlayerOverlapOutsidePlayOnMovesOnlyThePlayer) {
  // In other play modes the ball stays and only the player is pushed out (facts §3.3):
  // ball at rest at (0.2, 0), p0 at (0, 0): p0 -> 0.2 - 0.385 = -0.185; ball stays 0.2.
  w().Trainer(ChangeMode("kick_off_l"));
  w().Trainer(MoveBall(0.2, 0));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), -0.185, 1e-9);
  EXPECT_EQ(w().ball().pos.x(), 0.2);
}

// --- Stamina (facts §3.9, §3.4) ----------------------------------------------------------------

TEST_F(WorldTest, OneDashCostsStamina) {
  // 8000 - 100 = 7900; recovery inc = min(1.0 * 45, 8000 - 7900) = 45 -> 7945;
  // capacity 130600 - 45 = 130555; effort stays 1 (7945 >= 4800, capped at 1).
  Cmd(p0_, Dash(100));
  const protocol::SenseBody sb = StepAndSense(p0_);
  EXPECT_NEAR(sb.stamina, 7945, kTol);
  EXPECT_NEAR(sb.capacity, 130555, kTol);
  EXPECT_EQ(sb.effort, 1.0);
  EXPECT_THAT(protocol::FormatSenseBody(sb, 15), HasSubstr("(stamina 7945 1 130555)"));
}

TEST_F(WorldTest, LowStaminaLowersEffortAndRecoveryEachCycle) {
  // Stamina 2000 (<= recover_dec_thr 0.3 * 8000 = 2400) and dash 100 every cycle.
  // Cycle k: dash costs 100; then recovery -= 0.002, effort -= 0.005, inc = recovery * 45:
  //   k=1: 1900 -> rec 0.998, eff 0.995, +44.91 -> 1944.91
  //   k=2: 1844.91 -> rec 0.996, eff 0.990, +44.82 -> 1889.73
  //   ...  stamina_k = 2000 - 55k - 0.09 * k(k+1)/2; effort_k = 1 - 0.005k; rec_k = 1 - 0.002k.
  w().mutable_player(p0_).stamina = 2000;
  for (int k = 1; k <= 5; ++k) {
    Cmd(p0_, Dash(100));
    w().Step();
    EXPECT_NEAR(P0().effort, 1 - 0.005 * k, 1e-9) << "cycle " << k;
    EXPECT_NEAR(P0().recovery, 1 - 0.002 * k, 1e-9) << "cycle " << k;
    EXPECT_NEAR(P0().stamina, 2000 - 55.0 * k - 0.09 * k * (k + 1) / 2, 1e-9) << "cycle " << k;
  }
  // k=5: 2000 - 275 - 1.35 = 1723.65; capacity 130600 - (44.91+44.82+44.73+44.64+44.55).
  EXPECT_NEAR(P0().stamina, 1723.65, 1e-9);
  EXPECT_NEAR(P0().capacity, 130600 - 223.65, 1e-9);
}

TEST_F(WorldTest, DashAccelerationUsesTheCurrentEffort) {
  // Stamina 2000: cycle 1 dashes with effort 1 (u1 = 0.6) and then effort drops to 0.995;
  // cycle 2: accel = 0.995 * 100 * 0.006 = 0.597, u2 = 0.24 + 0.597 = 0.837.
  w().mutable_player(p0_).stamina = 2000;
  Cmd(p0_, Dash(100));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 0.6, kTol);
  Cmd(p0_, Dash(100));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 0.6 + 0.837, kTol);
}

TEST_F(WorldTest, EffortAndRecoveryFloors) {
  // effort 0.6025 - 0.005 -> floor effort_min 0.6; recovery 0.501 - 0.002 -> floor 0.5.
  // Stamina 100 (no dash): inc = 0.5 * 45 = 22.5 -> 122.5.
  PlayerState& s = w().mutable_player(p0_);
  s.stamina = 100;
  s.effort = 0.6025;
  s.recovery = 0.501;
  w().Step();
  EXPECT_NEAR(P0().effort, 0.6, 1e-12);
  EXPECT_NEAR(P0().recovery, 0.5, 1e-12);
  EXPECT_NEAR(P0().stamina, 122.5, 1e-9);
}

TEST_F(WorldTest, EffortRecoversAboveTheIncreaseThreshold) {
  // stamina 8000 >= 0.6 * 8000: effort 0.9 + 0.01 = 0.91 per cycle.
  w().mutable_player(p0_).effort = 0.9;
  w().Step();
  EXPECT_NEAR(P0().effort, 0.91, 1e-12);
  w().Step();
  EXPECT_NEAR(P0().effort, 0.92, 1e-12);
}

TEST_F(WorldTest, DashCostIsCappedByExtraStamina) {
  // Stamina 30: cost = min(100, 30 + extra_stamina 50) = 80 -> stamina max(0, 30 - 80) = 0;
  // effective power 80: accel = 80 * 0.006 = 0.48 -> pos 0.48. Then 0 <= 2400: rec 0.998,
  // effort 0.995, inc = 0.998 * 45 = 44.91.
  w().mutable_player(p0_).stamina = 30;
  Cmd(p0_, Dash(100));
  w().Step();
  EXPECT_NEAR(P0().pos.x(), 0.48, kTol);
  EXPECT_NEAR(P0().stamina, 44.91, 1e-9);
  EXPECT_NEAR(P0().effort, 0.995, 1e-12);
}

TEST_F(WorldTest, StaminaCapacityLimitsRecovery) {
  // stamina 7000, capacity 10: inc = min(45, 8000 - 7000, 10) = 10 -> 7010, capacity 0;
  // next cycle inc = 0.
  PlayerState& s = w().mutable_player(p0_);
  s.stamina = 7000;
  s.capacity = 10;
  w().Step();
  EXPECT_NEAR(P0().stamina, 7010, 1e-9);
  EXPECT_NEAR(P0().capacity, 0, 1e-9);
  w().Step();
  EXPECT_NEAR(P0().stamina, 7010, 1e-9);
}

TEST_F(WorldTest, TrainerRecoverResetsStamina) {
  PlayerState& s = w().mutable_player(p0_);
  s.stamina = 1000;
  s.effort = 0.7;
  s.recovery = 0.6;
  s.capacity = 5;
  const protocol::ServerMessage reply = w().Trainer([] {
    protocol::TrainerCommand c;
    c.kind = protocol::TrainerCommand::Kind::kRecover;
    return c;
  }());
  EXPECT_EQ(protocol::FormatServerMessage(reply, 15), "(ok recover)");
  // stamina_max 8000, effort_init 1, recover_init 1, stamina_capacity 130600 (facts §2.1).
  EXPECT_EQ(P0().stamina, 8000);
  EXPECT_EQ(P0().effort, 1.0);
  EXPECT_EQ(P0().recovery, 1.0);
  EXPECT_EQ(P0().capacity, 130600);
}

// --- Referee (facts §1 "in goal" / "out of field", §8) ------------------------------------------

class RefereeTest : public WorldTest {
 protected:
  void SetUp() override {
    World::Options o;
    o.referee = true;
    Make(NoNoise(), o);
  }
};

TEST_F(RefereeTest, BallOverTheGoalLineBetweenThePostsIsAGoal) {
  // p0 (left team) at (51, 0), ball 0.5 ahead at (51.5, 0), kick 100 0: eff 2.5891071 ->
  // ball x = 54.089 > 52.5 + 0.085 = 52.585, |y| = 0 < 7.01, inside the goal depth ->
  // goal_l.
  w().Trainer(MovePlayer("Ref", 1, 51, 0, 0));
  w().Trainer(MoveBall(51.5, 0));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_EQ(w().play_mode(), PlayMode::kGoalL);
  EXPECT_STREQ(PlayModeName(w().play_mode()), "goal_l");
}

TEST_F(RefereeTest, BallStillInsideIsPlayOn) {
  // Ball at 52.0 moving 0.5: 52.5 <= 52.585 (within ball_size of the line): still play_on.
  w().Trainer(MoveBall(52.0, 0, 0.5, 0.0));
  w().Step();
  EXPECT_NEAR(w().ball().pos.x(), 52.5, kTol);
  EXPECT_EQ(w().play_mode(), PlayMode::kPlayOn);
}

TEST_F(RefereeTest, BallOverTheSideLineIsAKickInForTheOtherTeam) {
  // p0 (left) at (0, 33) facing 90 (+y), ball at (0, 33.5) 0.5 ahead: kick 100 0 ->
  // y = 33.5 + 2.589 = 36.089 > 34 + 0.085: out over the side line, last touched by the
  // left team -> kick_in_r; the ball is placed on the line (y = 34) and stopped.
  w().Trainer(MovePlayer("Ref", 1, 0, 33, 90));
  w().Trainer(MoveBall(0, 33.5));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_EQ(w().play_mode(), PlayMode::kKickInR);
  EXPECT_STREQ(PlayModeName(w().play_mode()), "kick_in_r");
  EXPECT_NEAR(w().ball().pos.y(), 34.0, kTol);
  EXPECT_EQ(w().ball().vel.norm(), 0.0);
}

TEST_F(RefereeTest, BallOverTheGoalLineOutsideThePostsIsAGoalKick) {
  // p0 (left) kicks from (51, 10): ball at x 54.089, |y| = 10 > 7.01: out over the right
  // goal line, last touched by the left (attacking) team -> goal_kick_r.
  w().Trainer(MovePlayer("Ref", 1, 51, 10, 0));
  w().Trainer(MoveBall(51.5, 10));
  Cmd(p0_, Kick(100, 0));
  w().Step();
  EXPECT_EQ(w().play_mode(), PlayMode::kGoalKickR);
}

TEST_F(WorldTest, NoRefereeByDefault) {
  // With the trainer allowed the real server has no referee: a ball past the goal line
  // leaves the play mode alone.
  w().Trainer(MoveBall(52.0, 0, 1.0, 0.0));
  w().Step();
  EXPECT_EQ(w().play_mode(), PlayMode::kPlayOn);
}

// --- Determinism (world.h: all noise from the seed) --------------------------------------------

struct ScriptResult {
  std::vector<std::string> looks;
  std::vector<std::string> messages;  // p0's sense_body and see texts
};

ScriptResult RunScript(uint64_t seed) {
  World world(ServerParams(), seed);  // default params: noise on
  const int a = *world.Connect("Ref", false, 15);
  const int b = *world.Connect("Opp", false, 15);
  world.Trainer(ChangeMode("play_on"));
  world.Trainer(MovePlayer("Ref", 1, -10, 0, 0));
  world.Trainer(MovePlayer("Opp", 1, 10, 5, 180));
  world.Trainer(MoveBall(-9.5, 0));
  ScriptResult run;
  for (int t = 0; t < 60; ++t) {
    if (t == 0) (void)world.Command(a, Kick(100, 10));
    if (t % 3 == 1) (void)world.Command(a, Dash(100));
    if (t % 3 == 2) (void)world.Command(a, Turn(20));
    if (t % 4 == 0) (void)world.Command(b, Dash(80, -30));
    if (t % 4 == 2) (void)world.Command(b, Turn(-45));
    world.Step();
    run.looks.push_back(protocol::FormatGlobalView(world.Look()));
    for (const protocol::ServerMessage& m : world.TakeMessages(a)) {
      run.messages.push_back(protocol::FormatServerMessage(m, 15));
    }
    world.TakeMessages(b);
  }
  return run;
}

TEST(WorldDeterminismTest, SameSeedSameScriptGivesIdenticalWorlds) {
  const ScriptResult x = RunScript(7), y = RunScript(7);
  ASSERT_EQ(x.looks.size(), y.looks.size());
  for (size_t i = 0; i < x.looks.size(); ++i) EXPECT_EQ(x.looks[i], y.looks[i]) << "cycle " << i;
  EXPECT_EQ(x.messages, y.messages);
}

TEST(WorldDeterminismTest, DifferentSeedGivesADifferentTrajectory) {
  const ScriptResult x = RunScript(7), z = RunScript(8);
  ASSERT_EQ(x.looks.size(), z.looks.size());
  // With noise on (player_rand 0.1, ball_rand 0.05, kick_rand 0.1) the very first cycle's
  // kick and movement already draw different noise.
  int differing = 0;
  for (size_t i = 0; i < x.looks.size(); ++i) differing += x.looks[i] != z.looks[i];
  EXPECT_GT(differing, 0);
  EXPECT_NE(x.looks.back(), z.looks.back());
}

TEST(WorldDeterminismTest, NoiseOffMakesTheSeedIrrelevant) {
  // Sanity check of the noise switches: with noise off, two seeds move identically
  // (nothing in the script reaches the fuzzy 20-40 m see ranges' random draws for looks).
  auto run = [](uint64_t seed) {
    World world(NoNoise(), seed);
    const int a = *world.Connect("Ref", false, 15);
    world.Trainer(ChangeMode("play_on"));
    world.Trainer(MovePlayer("Ref", 1, -10, 0, 0));
    world.Trainer(MoveBall(-9.5, 0));
    (void)world.Command(a, Kick(100, 10));
    std::vector<std::string> looks;
    for (int t = 0; t < 10; ++t) {
      (void)world.Command(a, t % 2 ? Turn(30) : Dash(100));
      world.Step();
      looks.push_back(protocol::FormatGlobalView(world.Look()));
    }
    return looks;
  };
  EXPECT_EQ(run(1), run(2));
}

// --- Heterogeneous player types (facts §2.3) --------------------------------------------

// The reply text, or "" for a message that is not a reply.
std::string ReplyText(const protocol::ServerMessage& m) {
  const auto* r = std::get_if<protocol::Reply>(&m);
  if (!r) return "";
  const char* kind = r->kind == protocol::Reply::Kind::kOk      ? "ok"
                     : r->kind == protocol::Reply::Kind::kError ? "error"
                                                                : "warning";
  return absl::StrCat(kind, " ", r->text);
}

std::vector<std::string> ParamTexts(World& w, int id) {
  std::vector<std::string> out;
  for (const protocol::ServerMessage& m : w.TakeMessages(id)) {
    if (const auto* p = std::get_if<protocol::ServerParamText>(&m)) out.push_back(p->text);
  }
  return out;
}

TEST_F(WorldTest, TheTrainerChangesAPlayersTypeAndEveryPlayerHearsOfIt) {
  for (int id : {p0_, p1_, o1_}) w().TakeMessages(id);
  Cmd(p0_, Dash(100));
  w().Step();  // stamina spent
  for (int id : {p0_, p1_, o1_}) w().TakeMessages(id);
  EXPECT_EQ(ReplyText(w().Trainer(ChangePlayerType("Ref", 1, 5))), "ok change_player_type Ref 1 5");
  EXPECT_EQ(P0().type, 5);
  // A substitution: fresh stamina, recovery 1, the type's effort_max.
  EXPECT_EQ(P0().stamina, w().params().stamina_max);
  EXPECT_EQ(P0().recovery, 1.0);
  EXPECT_EQ(P0().effort, w().player_types()[5].effort_max);
  // Teammates (the player too) hear the type, opponents only the uniform number.
  EXPECT_THAT(ParamTexts(w(), p0_), testing::ElementsAre("(change_player_type 1 5)"));
  EXPECT_THAT(ParamTexts(w(), p1_), testing::ElementsAre("(change_player_type 1 5)"));
  EXPECT_THAT(ParamTexts(w(), o1_), testing::ElementsAre("(change_player_type 1)"));
}

TEST_F(WorldTest, AChangeOfTypeTheServerWouldRefuseChangesNothing) {
  // rcssserver's replies (Coach::change_player_type).
  EXPECT_EQ(ReplyText(w().Trainer(ChangePlayerType("Nobody", 1, 5))), "warning no_team_found");
  EXPECT_EQ(ReplyText(w().Trainer(ChangePlayerType("Ref", 1, 18))),
            "error out_of_range_player_type");
  EXPECT_EQ(ReplyText(w().Trainer(ChangePlayerType("Ref", 1, -1))),
            "error out_of_range_player_type");
  EXPECT_EQ(ReplyText(w().Trainer(ChangePlayerType("Ref", 9, 5))), "warning no_such_player");
  EXPECT_EQ(P0().type, 0);
  EXPECT_THAT(ParamTexts(w(), p1_), testing::IsEmpty());
}

TEST_F(WorldTest, ADashMovesAPlayerByItsTypesRateAndDecay) {
  // As DashFromRest, with type 3's numbers: accel = effort_max * 100 * dash_power_rate;
  // the player moves by accel, then keeps accel * player_decay.
  ASSERT_EQ(ReplyText(w().Trainer(ChangePlayerType("Ref", 1, 3))), "ok change_player_type Ref 1 3");
  const PlayerType& t = w().player_types()[3];
  ASSERT_NE(t.dash_power_rate, 0.006);
  Cmd(p0_, Dash(100));
  w().Step();
  const double accel = t.effort_max * 100 * t.dash_power_rate;
  EXPECT_NEAR(P0().pos.x(), accel, kTol);
  EXPECT_NEAR(P0().vel.x(), accel * t.player_decay, kTol);
}

TEST_F(WorldTest, APlayerKicksWhatItsTypesKickableMarginReaches) {
  // A type whose kickable margin is above the default 0.7, and a ball just beyond the
  // default reach (0.3 + 0.085 + 0.7 = 1.085) but within the type's: only that type kicks.
  int wide = -1;
  for (const PlayerType& t : w().player_types()) {
    if (t.kickable_margin > 0.75) wide = t.id;
  }
  ASSERT_GE(wide, 0) << "no type with a kickable margin above 0.75 for seed 1";
  const double reach = 0.3 + 0.085 + w().player_types()[wide].kickable_margin;
  const double at = (1.085 + reach) / 2;
  auto kicked = [&](int type) {
    Make(NoNoise());
    EXPECT_THAT(ReplyText(w().Trainer(ChangePlayerType("Ref", 1, type))),
                testing::StartsWith("ok"));
    w().Trainer(MoveBall(at, 0));
    Cmd(p0_, Kick(100, 0));
    w().Step();
    return w().ball().pos.x() > at + 0.1;
  };
  EXPECT_FALSE(kicked(0));
  EXPECT_TRUE(kicked(wide));
}

TEST(WorldPlayerTypesTest, TheWorldsTypesAreTheServersDrawFromItsSeed) {
  World a(ServerParams(), 11), b(ServerParams(), 11), c(ServerParams(), 12);
  EXPECT_EQ(a.player_types(), DrawPlayerTypes(ServerParams(), 11));
  EXPECT_EQ(a.player_types(), b.player_types());
  EXPECT_NE(a.player_types(), c.player_types());
}

}  // namespace
}  // namespace mural::sim
