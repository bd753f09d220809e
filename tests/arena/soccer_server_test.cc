// A Soccer Server started for a trial (arena/soccer_server.h): placeholders, a real
// `mural sim serve` started, connected to and stopped by its PID, and a command that exits.
#include "arena/soccer_server.h"

#include <signal.h>

#include <cerrno>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::arena {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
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

}  // namespace
}  // namespace mural::arena
