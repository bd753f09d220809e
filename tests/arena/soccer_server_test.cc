// A Soccer Server started for a trial (arena/soccer_server.h): placeholders, a real
// `mural sim serve` started, connected to and stopped by its PID, and a command that exits;
// and what keeps a UDP field's synch-mode cycles in step with the server's: a trainer
// command between cycles that waits for the server's step, and a player that joins while
// the server waits for another counting the cycle it missed.
#include "arena/soccer_server.h"

#include <signal.h>

#include <cerrno>
#include <fstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::arena {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(SoccerServerTest, PlaceholdersAreFilledAndPortIsRequired) {
  EXPECT_EQ(*FillServerCommand("rcssserver server::port={port} server::coach_port={trainer_port} "
                               "server::olcoach_port={coach_port} server::random_seed={seed}",
                               42, 6000),
            "rcssserver server::port=6000 server::coach_port=6001 server::olcoach_port=6002 "
            "server::random_seed=42");
  EXPECT_THAT(FillServerCommand("rcssserver", 1, 6000),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("has no {port}")));
}

TEST(SoccerServerTest, OursIsStartedAnsweredAndStoppedByItsPid) {
  absl::StatusOr<std::unique_ptr<SoccerServerProcess>> server = SoccerServerProcess::Start(
      std::string(MURAL_BIN) + " sim serve --synch --port {port} --seed {seed}", 7);
  ASSERT_THAT(server, IsOk());
  const pid_t pid = (*server)->pid();
  EXPECT_THAT((*server)->command(), HasSubstr("--seed 7"));
  absl::StatusOr<std::unique_ptr<Field>> field = (*server)->Connect(absl::Seconds(10));
  ASSERT_THAT(field, IsOk());
  absl::StatusOr<Truth> look = (*field)->Look();
  ASSERT_THAT(look, IsOk());
  EXPECT_EQ(look->time, 0);
  field->reset();
  server->reset();
  // Stopped and reaped: no such process any more.
  EXPECT_EQ(::kill(pid, 0), -1);
  EXPECT_EQ(errno, ESRCH);
}

TEST(SoccerServerTest, ACommandThatExitsIsNamed) {
  absl::StatusOr<std::unique_ptr<SoccerServerProcess>> server =
      SoccerServerProcess::Start("exit 3 {port}", 1);
  ASSERT_THAT(server, IsOk());
  EXPECT_THAT((*server)->Connect(absl::Seconds(10)),
              StatusIs(absl::StatusCode::kUnavailable, HasSubstr("exited")));
}

// The players' messages of one Receive, as the sense_body times and referee messages in it.
struct CycleSeen {
  std::vector<int> body_times;
  std::vector<std::string> referee;
};
CycleSeen Seen(const std::vector<protocol::ServerMessage>& messages) {
  CycleSeen out;
  for (const protocol::ServerMessage& m : messages) {
    if (const auto* b = std::get_if<protocol::SenseBody>(&m)) out.body_times.push_back(b->time);
    if (const auto* h = std::get_if<protocol::Hear>(&m); h && h->sender == "referee") {
      out.referee.push_back(h->message);
    }
  }
  return out;
}

// Whether the process reaches state T (stopped) within a few seconds, by /proc.
bool AwaitStopped(pid_t pid) {
  for (int i = 0; i < 500; ++i) {
    std::ifstream stat(absl::StrCat("/proc/", pid, "/stat"));
    std::string line;
    std::getline(stat, line);
    // "PID (COMM) STATE ...": the state follows the last ')'.
    const size_t close = line.rfind(')');
    if (close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'T') {
      return true;
    }
    absl::SleepFor(absl::Milliseconds(10));
  }
  return false;
}

// In-process the trainer acts between a cycle's step and the players' next commands. Over
// UDP the last (done) and the trainer's command travel on different sockets, and a server
// that finds both waiting reads them in its own order: here the server is stopped while
// both are sent, and without the field's wait for the step it would change the play mode
// first and step cycle 1 in play_on before anyone had kicked off.
TEST(SoccerServerTest, ATrainerCommandBetweenCyclesWaitsForTheStepOfTheCycleThePlayersAnswered) {
  absl::StatusOr<std::unique_ptr<SoccerServerProcess>> server = SoccerServerProcess::Start(
      std::string(MURAL_BIN) + " sim serve --synch --port {port} --seed {seed}", 3);
  ASSERT_THAT(server, IsOk());
  absl::StatusOr<std::unique_ptr<Field>> field = (*server)->Connect(absl::Seconds(10));
  ASSERT_THAT(field, IsOk());
  absl::StatusOr<Field::Player> p = (*field)->GetPlayer("MuRAL", 0);
  ASSERT_THAT(p, IsOk());
  agent::ServerConnection* c = p->connection;
  ASSERT_THAT((*field)->MovePlayer("MuRAL", p->unum, Vec2(-10, 0), 0), IsOk());
  ASSERT_THAT(c->Receive().status(), IsOk());  // sense_body 0, then (think)

  const pid_t group = (*server)->pid();
  ASSERT_EQ(::kill(-group, SIGSTOP), 0);
  // Stopped for certain, not still on its way out of a poll that would report the (done)
  // alone.
  ASSERT_TRUE(AwaitStopped(group));
  ASSERT_THAT(c->Send({}), IsOk());  // the cycle's (done), waiting in the server's socket
  ASSERT_THAT((*field)->FinishCycle({c}), IsOk());
  std::thread resume([group] {
    absl::SleepFor(absl::Milliseconds(300));  // long enough for a play_on to be waiting too
    ::kill(-group, SIGCONT);
  });
  const absl::Status play_on = (*field)->PlayOn();
  resume.join();
  ASSERT_THAT(play_on, IsOk());

  absl::StatusOr<std::vector<protocol::ServerMessage>> kick_off = c->Receive();
  ASSERT_THAT(kick_off, IsOk());
  CycleSeen seen = Seen(*kick_off);
  EXPECT_THAT(seen.body_times, ElementsAre(0));  // the before-kick-off step: time stands
  EXPECT_THAT(seen.referee, ElementsAre("play_on"));
  ASSERT_THAT(c->Send({}), IsOk());
  absl::StatusOr<std::vector<protocol::ServerMessage>> first = c->Receive();
  ASSERT_THAT(first, IsOk());
  EXPECT_THAT(Seen(*first).body_times, ElementsAre(1));
  EXPECT_EQ(c->missed_cycles(), 0);
}

// A synch server asks its players to think 50 ms after the last one joined. A player that
// joins after that is asked from the next cycle on: the server steps the open cycle without
// it, and its first Receive holds two sense_bodies, one cycle missed.
TEST(SoccerServerTest, APlayerThatJoinsWhileTheServerWaitsForAnotherMissesACycle) {
  absl::StatusOr<std::unique_ptr<SoccerServerProcess>> server = SoccerServerProcess::Start(
      std::string(MURAL_BIN) + " sim serve --synch --port {port} --seed {seed}", 4);
  ASSERT_THAT(server, IsOk());
  absl::StatusOr<std::unique_ptr<Field>> field = (*server)->Connect(absl::Seconds(10));
  ASSERT_THAT(field, IsOk());
  absl::StatusOr<Field::Player> first = (*field)->GetPlayer("MuRAL", 0);
  ASSERT_THAT(first, IsOk());
  // Its (think) has come: the cycle is open and waits for this player alone.
  ASSERT_THAT(first->connection->Receive().status(), IsOk());
  absl::StatusOr<Field::Player> late = (*field)->GetPlayer("MuRAL", 1);
  ASSERT_THAT(late, IsOk());
  ASSERT_THAT(first->connection->Send({}), IsOk());

  absl::StatusOr<std::vector<protocol::ServerMessage>> joined = late->connection->Receive();
  ASSERT_THAT(joined, IsOk());
  EXPECT_THAT(Seen(*joined).body_times, ElementsAre(0, 0));
  EXPECT_EQ(late->connection->missed_cycles(), 1);
  EXPECT_EQ(first->connection->missed_cycles(), 0);
}

}  // namespace
}  // namespace mural::arena
