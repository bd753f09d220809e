// Players and trials on a real-time server: a real `mural sim serve` process (no --synch)
// over UDP on loopback, whose clock runs whatever the players do. The server's own timing
// is checked tick by tick in tests/sim/sensor_test.cc (RealTimeSensorTest); here the client
// side: the trainer learns the mode, a player synchronizes as Appendix C describes and counts
// the cycles it missed, and a whole trial plays with a thread per player.
#include <chrono>
#include <memory>
#include <thread>
#include <variant>
#include <vector>

#include "agent/connection.h"
#include "agent/trainer.h"
#include "arena/field.h"
#include "experiment/spec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/mural_process.h"
#include "tests/common/status_matchers.h"
#include "worker/trial.h"

namespace mural::arena {
namespace {

using ::mural::testing::IsOk;

TEST(RealTimeTest, TheTrainerLearnsTheModeFromTheServerParam) {
  mural::testing::SimServer real_time;
  mural::testing::SimServer synch({"--synch"});
  ASSERT_TRUE(real_time.ok() && synch.ok());
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> a =
      agent::TrainerClient::Connect("127.0.0.1", real_time.trainer_port);
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> b =
      agent::TrainerClient::Connect("127.0.0.1", synch.trainer_port);
  ASSERT_THAT(a, IsOk());
  ASSERT_THAT(b, IsOk());
  EXPECT_FALSE((*a)->synch_mode());
  EXPECT_TRUE((*b)->synch_mode());
  // And the server's player types, from player_param and the player_type lines after it.
  EXPECT_EQ((*a)->player_types(), 18);
  ASSERT_EQ((*a)->types().size(), 18u);
  const double margin5 = (*a)->types().at(5).kickable_margin;
  // One trainer at a time, as on rcssserver: the field's own trainer is refused until this
  // one has said (bye).
  a->reset();
  absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", real_time.player_port);
  ASSERT_THAT(field, IsOk());
  EXPECT_TRUE((*field)->real_time());
  EXPECT_EQ((*field)->player_types(), 18);
  EXPECT_NEAR((*field)->KickableArea(0), 0.3 + 0.085 + 0.7, 1e-12);
  EXPECT_NEAR((*field)->KickableArea(5), 0.3 + 0.085 + margin5, 1e-12);
}

// rcssserver has one trainer (offline coach) at a time; a second is told so, and the first
// one's (bye) makes room.
TEST(RealTimeTest, OneTrainerAtATimeAndByeMakesRoom) {
  mural::testing::SimServer synch({"--synch"});
  ASSERT_TRUE(synch.ok());
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> first =
      agent::TrainerClient::Connect("127.0.0.1", synch.trainer_port);
  ASSERT_THAT(first, IsOk());
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> second =
      agent::TrainerClient::Connect("127.0.0.1", synch.trainer_port);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(second.status().message(), ::testing::HasSubstr("already_have_offline_coach"));
  first->reset();
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> third =
      agent::TrainerClient::Connect("127.0.0.1", synch.trainer_port);
  EXPECT_THAT(third, IsOk());
}

// The sense_body's time in a cycle's messages, and whether a see of that time follows it.
struct Batch {
  int sense_bodies = 0;
  bool see_after_body = false;
};
Batch Classify(const std::vector<protocol::ServerMessage>& messages) {
  Batch b;
  int time = -1;
  for (const protocol::ServerMessage& m : messages) {
    if (const auto* s = std::get_if<protocol::SenseBody>(&m)) {
      ++b.sense_bodies;
      time = s->time;
      b.see_after_body = false;
    } else if (const auto* see = std::get_if<protocol::See>(&m)) {
      b.see_after_body = b.sense_bodies > 0 && see->time == time;
    }
  }
  return b;
}

TEST(RealTimeTest, ASynchronizedPlayerGetsItsSeeWithTheSenseBodyEveryThirdCycle) {
  // After Appendix C's switch the see comes at 0 ms of every third cycle, in the tick of the
  // sense_body, and Receive returns it with that sense_body; the cycles between have their
  // sense_body alone (the see at 50 ms comes before the next one).
  mural::testing::SimServer server;
  ASSERT_TRUE(server.ok());
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> c = agent::ConnectUdp(
      "127.0.0.1", server.player_port, "RT", false, 15, 5000, agent::ServerTiming::kRealTime);
  ASSERT_THAT(c, IsOk());
  for (int cycle = 1; cycle <= 12; ++cycle) {
    absl::StatusOr<std::vector<protocol::ServerMessage>> messages = (*c)->Receive();
    ASSERT_THAT(messages, IsOk());
    const Batch b = Classify(*messages);
    ASSERT_GE(b.sense_bodies, 1);
    if (cycle % 3 == 0) {
      EXPECT_TRUE(b.see_after_body) << "cycle " << cycle;
    }
    ASSERT_THAT((*c)->Send({}), IsOk());
  }
}

TEST(RealTimeTest, APlayerThatDoesNotKeepUpCountsTheCyclesItMissed) {
  mural::testing::SimServer server;
  ASSERT_TRUE(server.ok());
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> c = agent::ConnectUdp(
      "127.0.0.1", server.player_port, "RT", false, 15, 5000, agent::ServerTiming::kRealTime);
  ASSERT_THAT(c, IsOk());
  ASSERT_THAT((*c)->Receive(), IsOk());
  EXPECT_EQ((*c)->missed_cycles(), 0);
  // Three cycles pass unread: the next Receive returns their sense_bodies at once, and all
  // but the newest were missed.
  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  absl::StatusOr<std::vector<protocol::ServerMessage>> backlog = (*c)->Receive();
  ASSERT_THAT(backlog, IsOk());
  const int bodies = Classify(*backlog).sense_bodies;
  EXPECT_GE(bodies, 3);
  EXPECT_EQ((*c)->missed_cycles(), bodies - 1);
  // An answer sent after the next sense_body has come is late: one more missed.
  const int64_t before = (*c)->missed_cycles();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  protocol::PlayerCommand turn;
  turn.kind = protocol::PlayerCommand::Kind::kTurn;
  turn.a = 10;
  ASSERT_THAT((*c)->Send({turn}), IsOk());
  EXPECT_EQ((*c)->missed_cycles(), before + 1);
  // DropPending leaves nothing for the next Receive but the cycle to come.
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  (*c)->DropPending();
  absl::StatusOr<std::vector<protocol::ServerMessage>> next = (*c)->Receive();
  ASSERT_THAT(next, IsOk());
  EXPECT_EQ(Classify(*next).sense_bodies, 1);
}

TEST(RealTimeTest, AGivengoTrialPlaysToItsEndWithAThreadPerPlayer) {
  // Before, the field expected synch mode and the trial waited for a (think) that a
  // real-time server never sends.
  mural::testing::SimServer server({"--seed", "3"});
  ASSERT_TRUE(server.ok());
  absl::StatusOr<experiment::Experiment> e =
      experiment::LoadExperiment("plans/experiments/givengo.textpb");
  ASSERT_THAT(e, IsOk());
  e->spec.set_cycle_limit(60);  // 6 s of the server's clock at most, per trial
  absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", server.player_port);
  ASSERT_THAT(field, IsOk());
  const experiment::Scenario scenario =
      experiment::MakeScenario(e->spec, experiment::ScenarioSet::kTraining, 1, 0);
  absl::StatusOr<worker::TrialResult> r =
      worker::RunTrialOn(**field, e->spec, e->plan, agent::Mode::kTraining, scenario);
  ASSERT_THAT(r, IsOk());
  ASSERT_EQ(r->agents.size(), 2u);
  EXPECT_GT(r->cycles, 0);
  EXPECT_LE(r->cycles, e->spec.cycle_limit());
  for (const worker::AgentResult& a : r->agents) EXPECT_FALSE(a.role.empty());
  // A second trial on the same field reuses its pooled players.
  absl::StatusOr<worker::TrialResult> again =
      worker::RunTrialOn(**field, e->spec, e->plan, agent::Mode::kTraining, scenario);
  ASSERT_THAT(again, IsOk());
  EXPECT_EQ(again->agents.size(), 2u);
}

}  // namespace
}  // namespace mural::arena
