#include "agent/world/world_model.h"

#include <functional>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "agent/learning/matching.h"
#include "arena/in_process_connection.h"
#include "gtest/gtest.h"
#include "sim/protocol/codec.h"
#include "sim/world.h"

namespace mural::agent {
namespace {

// Feeds a player's queued messages from a World into a model.
void Feed(sim::World& w, int id, WorldModel& wm) {
  for (const protocol::ServerMessage& m : w.TakeMessages(id)) wm.Update(m);
}

class WorldModelTest : public ::testing::Test {
 protected:
  WorldModelTest() : world_(sim::ServerParams::NoiseOff(), 3) {
    me_ = *world_.Connect("Ref", false, 15);
    opp_ = *world_.Connect("Opp", false, 15);
    world_.Trainer(sim::MovePlayer("Ref", 1, -10, 5, 0));
    world_.Trainer(sim::MovePlayer("Opp", 1, 5, 5, 180));
    world_.Trainer(sim::MoveBall(0, 5, 0.5, 0));
    world_.Trainer(sim::ChangeMode("play_on"));
  }
  void Cycle(WorldModel& wm) {
    world_.Step();
    Feed(world_, me_, wm);
    world_.TakeMessages(opp_);
  }
  // Twelve cycles, each sending command(cycle) to the world and the model: after the see
  // that comes before each step (showing the committed gaze) and after the cycle's other
  // messages, the model's body is the world's. Returns how many such late sees came
  // (normal view: a see every 4 ticks, so 12 cycles of 32 ticks hold 4).
  int TurnsKeepTheBody(const std::function<protocol::PlayerCommand(int)>& command) {
    WorldModel wm({.team = "Ref"});
    for (int i = 0; i < 3; ++i) Cycle(wm);
    int late_sees = 0;
    for (int c = 0; c < 12; ++c) {
      const std::vector<protocol::PlayerCommand> cmds = {command(c)};
      EXPECT_TRUE(world_.Command(me_, cmds[0]).ok());
      wm.NoteSent(cmds);
      world_.Step();
      std::vector<protocol::ServerMessage> messages = world_.TakeMessages(me_);
      world_.TakeMessages(opp_);
      if (messages.empty()) {
        ADD_FAILURE() << "no messages in cycle " << c;
        return late_sees;
      }
      if (std::holds_alternative<protocol::See>(messages.front())) {
        ++late_sees;
        wm.Update(messages.front());
        EXPECT_NEAR(wm.self().body, world_.player(me_).body, 0.03) << "late see, cycle " << c;
        messages.erase(messages.begin());
      }
      for (const protocol::ServerMessage& m : messages) wm.Update(m);
      EXPECT_NEAR(wm.self().body, world_.player(me_).body, 0.03) << "cycle " << c;
    }
    return late_sees;
  }

  sim::World world_;
  int me_, opp_;
};

TEST_F(WorldModelTest, LocalizesFromFlags) {
  WorldModel wm({.team = "Ref"});
  for (int i = 0; i < 3; ++i) Cycle(wm);
  ASSERT_TRUE(wm.self().localized);
  EXPECT_LT((wm.self().pos - world_.player(me_).pos).norm(), 0.5);
  EXPECT_NEAR(wm.self().body, 0, 0.03);
}

TEST_F(WorldModelTest, BallPositionAndVelocityFromOneSee) {
  WorldModel wm({.team = "Ref"});
  for (int i = 0; i < 3; ++i) Cycle(wm);
  ASSERT_TRUE(wm.ball().has_value());
  const sim::BallState& truth = world_.ball();
  EXPECT_LT((wm.ball()->pos - truth.pos).norm(), 0.6);
  EXPECT_LT((wm.ball()->vel - truth.vel).norm(), 0.1);  // E.8/E.9 from dist/dir change
  EXPECT_EQ(wm.ball()->confidence, 1.0);
}

TEST_F(WorldModelTest, UnseenObjectsDecayAndAreForgotten) {
  WorldModel wm({.team = "Ref"});
  for (int i = 0; i < 3; ++i) Cycle(wm);
  ASSERT_TRUE(wm.ball().has_value());
  // Look away: turn the body around, so the ball drops out of view.
  ASSERT_TRUE(world_.Command(me_, sim::Turn(180)).ok());
  Cycle(wm);
  const int seen = wm.ball()->seen_time;
  // Each unseen cycle multiplies the confidence by 0.95; it is forgotten below 0.2,
  // i.e. after 32 unseen cycles (0.95^31 = 0.204, 0.95^32 = 0.194).
  int unseen = 0;
  while (wm.ball().has_value() && unseen < 100) {
    if (wm.ball()->seen_time == seen) {
      const double expected = std::pow(0.95, world_.time() - seen);
      EXPECT_NEAR(wm.ball()->confidence, expected, 1e-9);
    }
    Cycle(wm);
    ++unseen;
  }
  EXPECT_FALSE(wm.ball().has_value());
  EXPECT_EQ(world_.time() - seen, 32);
}

TEST_F(WorldModelTest, AnonymousSightingResolvesToTheRememberedPlayer) {
  WorldModel wm({.team = "Ref"});
  for (int i = 0; i < 3; ++i) Cycle(wm);
  ASSERT_EQ(wm.Opponents().size(), 1u);
  EXPECT_EQ(wm.Opponents()[0]->unum, 1);  // 15 m away: identified
  // Far away the server reports no number (and maybe no team): the sighting is taken for
  // the remembered Opp 1, which keeps its number.
  world_.Trainer(sim::MovePlayer("Ref", 1, -45, 5, 0));
  for (int i = 0; i < 3; ++i) Cycle(wm);
  ASSERT_EQ(wm.players().size(), 1u);
  EXPECT_EQ(wm.players()[0].unum, 1);
  EXPECT_EQ(wm.players()[0].team, "Opp");
  EXPECT_LT((wm.players()[0].pos - world_.player(opp_).pos).norm(), 3.0);
}

TEST_F(WorldModelTest, PossessionNeedsTime) {
  WorldModel wm({.team = "Ref"});
  world_.Trainer(sim::MoveBall(-9.5, 5, 0, 0));  // at the player's feet, still
  for (int i = 0; i < 6; ++i) Cycle(wm);
  EXPECT_TRUE(wm.BallKickable());
  EXPECT_TRUE(wm.HasBallSince(3));
  EXPECT_FALSE(wm.HasBallSince(10));  // not yet for that long
}

// A ball close by but outside the view cone comes as (B) with no distance or direction
// change, so its velocity is the last estimate's corrected by how far the projection missed.
// The miss is measured from where the player reckons it is (last position plus the sensed
// motion), not from where this see's flags put it: flag noise moves the player's fix by tenths
// of a metre from one see to the next, and read as the ball's motion it made a still ball
// "move" 0.6 m/cycle here; a trap then kicked it 15 m away (the agent process test did that
// on a loaded machine, whenever the ball came to lie behind the player).
// One see of each cycle comes after the player's (done) and before the step, with the body
// and neck the last step committed (rcssserver's VisualSenderPlayer uses
// angleNeckCommitted): the neck turned that cycle does not show yet. The model splits the
// body off that gaze with the committed neck, then adds the cycle's turns: with the new
// neck the body would be off by the neck's turn (40 degrees here) after each such see. On
// rcssserver in real time that error sent Givengo's first pass 60 degrees wide.
TEST_F(WorldModelTest, ASeeBeforeTheStepShowsTheCommittedNeck) {
  EXPECT_EQ(TurnsKeepTheBody([](int c) { return sim::TurnNeck(c % 2 == 0 ? 40 : -40); }), 4);
}

// The same for the body: a turn made on arrival shows in sees only after the step, and the
// model's body, split off a see taken with the committed body, is the turned one.
TEST_F(WorldModelTest, ASeeBeforeTheStepShowsTheCommittedBody) {
  EXPECT_EQ(TurnsKeepTheBody([](int c) { return sim::Turn(c % 2 == 0 ? 50 : -50); }), 4);
}

TEST(WorldModelSeeTest, ANewFixOfThePlayerIsNotReadAsTheBallsMotion) {
  auto feed = [](WorldModel& wm, const std::string& text) {
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(text);
    ASSERT_TRUE(m.ok()) << m.status() << text;
    wm.Update(*m);
  };
  auto body = [](int t) {
    return absl::StrCat("(sense_body ", t,
                        " (view_mode high normal) (stamina 8000 1 130600) (speed 0 0) "
                        "(head_angle 0) (kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) "
                        "(catch 0) (move 0) (change_view 0) (arm (movable 0) (expires 0) "
                        "(target 0 0) (count 0)) (focus (target none) (count 0)) (tackle "
                        "(expires 0) (count 0)) (collision none) (foul (charged 0) (card none)))");
  };
  WorldModel wm({.team = "Ref"});
  // The player stands still at (0, 0) facing +x, the ball lies still 1 m ahead. Cycle 1: the
  // flags (g r) at (52.5, 0) and (f r t) at (52.5, -34) fix it at (0, 0).
  feed(wm, body(1));
  feed(wm, "(see 1 ((g r) 52.5 0) ((f r t) 62.55 -32.93) ((b) 1 0 0 0))");
  ASSERT_NEAR(wm.self().pos.x(), 0, 0.05);
  ASSERT_TRUE(wm.ball().has_value());
  // Cycle 2: noisier flags put it at (0.6, 0); the ball, as (B), is still 1 m ahead of it.
  feed(wm, body(2));
  feed(wm, "(see 2 ((g r) 51.9 0) ((f r t) 62.05 -33.23) ((B) 1 0))");
  ASSERT_NEAR(wm.self().pos.x(), 0.6, 0.05);
  ASSERT_TRUE(wm.ball().has_value());
  EXPECT_EQ(wm.ball()->seen_time, 2);
  EXPECT_LT(wm.ball()->vel.norm(), 0.05) << wm.ball()->vel.transpose();
}

}  // namespace
}  // namespace mural::agent

namespace mural::agent {
namespace {

// An onlooker 11-12 m away judges whether a teammate has the ball from two quantized
// distances (facts sheet: log-scale quantize_step 0.1). In this constellation (UEFA step 1,
// B watching A receive) the two estimates come out more than the kickable area apart though
// the ball is 0.47 m from A: the allowance for one observation's error counts it as A's.
TEST(SituationTest, ATeammateHoldingTheBallFarAwayHasIt) {
  for (const double ball_offset : {0.47, 3.0}) {
    sim::World world(sim::ServerParams(), 5);
    const int me = *world.Connect("Ref", false, 15);
    const int mate = *world.Connect("Ref", false, 15);
    world.Trainer(sim::MovePlayer("Ref", 1, -5, -10, 180));
    world.Trainer(sim::MovePlayer("Ref", 2, -16.7, -9.59, 0));
    world.Trainer(sim::MoveBall(-16.7 + ball_offset * 0.6, -9.59 - ball_offset * 0.8, 0, 0));
    WorldModel wm({.team = "Ref"});
    for (int i = 0; i < 3; ++i) {
      world.Step();
      Feed(world, me, wm);
      world.TakeMessages(mate);
    }
    ASSERT_TRUE(wm.ball().has_value());
    const Situation s = SituationFrom(wm);
    ASSERT_EQ(s.teammates.size(), 1u);
    const double seen_apart = (wm.ball()->pos - s.teammates[0].pos).norm();
    if (ball_offset < 1) {
      EXPECT_GT(seen_apart, 1.085);  // the plain kickable-area test would miss it
      EXPECT_TRUE(s.teammates[0].has_ball) << seen_apart;
    } else {
      EXPECT_FALSE(s.teammates[0].has_ball) << seen_apart;
    }
  }
}

TEST(WorldModelPlayerTypeTest, ItsTypeComesFromTheChangeAndThatTypesParameters) {
  WorldModel wm(WorldModel::Options{.team = "Ref"});
  protocol::InitReply init;
  init.unum = 2;
  wm.Update(init);
  auto text = [](std::string t) { return protocol::ServerMessage(protocol::ServerParamText{t}); };
  wm.Update(
      text("(player_type (id 4)(player_speed_max 1.05)(stamina_inc_max 48.3)"
           "(player_decay 0.45)(inertia_moment 6.25)(dash_power_rate 0.00545)"
           "(player_size 0.3)(kickable_margin 0.78)(kick_rand 0.18)(extra_stamina 62)"
           "(effort_max 0.952)(effort_min 0.552)(kick_power_rate 0.027)"
           "(foul_detect_probability 0.5))"));
  EXPECT_FALSE(wm.self_type().has_value());
  // A teammate's change and an opponent's are not ours.
  wm.Update(text("(change_player_type 1 4)"));
  wm.Update(text("(change_player_type 2)"));
  EXPECT_FALSE(wm.self_type().has_value());
  wm.Update(text("(change_player_type 2 4)"));
  ASSERT_TRUE(wm.self_type().has_value());
  EXPECT_EQ(wm.self_type()->id, 4);
  EXPECT_EQ(wm.self_type()->player_decay, 0.45);
  EXPECT_EQ(wm.self_type()->kickable_margin, 0.78);
  EXPECT_EQ(wm.self_type()->dash_power_rate, 0.00545);
  EXPECT_EQ(wm.self_type()->inertia_moment, 6.25);
  EXPECT_EQ(wm.self_type()->effort_max, 0.952);
  // Back to the default type.
  wm.Update(text("(change_player_type 2 0)"));
  EXPECT_FALSE(wm.self_type().has_value());
}

TEST(WorldModelPlayerTypeTest, AnInProcessPlayerGetsItsTypesParametersWithTheChange) {
  // The in-process connection puts the world's player_type of the new type just before the
  // change, as a server sent all of them after init.
  sim::World world(sim::ServerParams(), 5);
  const int me = *world.Connect("Ref", false, 15);
  world.Connect("Opp", false, 15).IgnoreError();
  std::unique_ptr<ServerConnection> c = arena::ConnectInProcess(&world, me);
  WorldModel wm(WorldModel::Options{.team = "Ref"});
  wm.Update(c->init());
  world.Trainer(sim::ChangePlayerType("Ref", 1, 7));
  absl::StatusOr<std::vector<protocol::ServerMessage>> messages = c->Receive();
  ASSERT_TRUE(messages.ok());
  for (const protocol::ServerMessage& m : *messages) wm.Update(m);
  ASSERT_TRUE(wm.self_type().has_value());
  const sim::PlayerType& t = world.player_types()[7];
  EXPECT_EQ(wm.self_type()->id, 7);
  // The message's 6 significant digits.
  EXPECT_NEAR(wm.self_type()->player_decay, t.player_decay, 1e-6);
  EXPECT_NEAR(wm.self_type()->kickable_margin, t.kickable_margin, 1e-6);
  EXPECT_NEAR(wm.self_type()->dash_power_rate, t.dash_power_rate, 1e-8);
}

}  // namespace
}  // namespace mural::agent
