// Against the real Soccer Server: rcssserver, built by whoever runs these tests from its
// public source (never part of this repository), found through MURAL_RCSSSERVER (its path)
// or else on PATH. Without one every test here is skipped, saying so. Each server is started
// by the test on free loopback ports, with its configuration files in a directory of the
// test's own (RCSS_CONF_DIR: rcssserver otherwise writes `~/.rcssserver` into the working
// directory), logging off, and stopped by its PID.
//
// What is asked is what our own server hid (issue 28): trials that finish in synch mode with
// no missed cycle in every trial mode and in real time, a trainer that leaves so that the
// next one may join, the skill bench in both timings, `mural run --soccer-server`, and a
// cluster job on two workers that each start rcssserver per trial.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "agent/trainer.h"
#include "arena/soccer_server.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/cluster.h"
#include "tests/common/files.h"
#include "tests/common/mural_process.h"

namespace mural {
namespace {

using ::testing::HasSubstr;
using testing::MuralProcess;

// The rcssserver to test against, or "" when there is none.
std::string FindRcssServer() {
  if (const char* env = std::getenv("MURAL_RCSSSERVER"); env && *env) {
    return ::access(env, X_OK) == 0 ? env : "";
  }
  const char* path = std::getenv("PATH");
  if (!path) return "";
  for (absl::string_view dir : absl::StrSplit(path, ':')) {
    const std::string candidate = absl::StrCat(dir.empty() ? "." : dir, "/rcssserver");
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

#define MURAL_REQUIRE_RCSSSERVER()                                                       \
  const std::string rcssserver = FindRcssServer();                                       \
  if (rcssserver.empty()) {                                                              \
    GTEST_SKIP() << "no rcssserver: set MURAL_RCSSSERVER to its path or put it on PATH " \
                    "(build rcsoccersim/rcssserver from its public source)";             \
  }

// A configuration directory of the test's own.
std::string ConfDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/rcss_conf_" + name;
  std::filesystem::create_directories(dir);
  return dir;
}

// The command line docs/usage.md gives, with this test's binary and configuration directory.
std::string Command(const std::string& rcssserver, const std::string& conf_dir, bool synch) {
  return absl::StrCat("RCSS_CONF_DIR=", conf_dir, " ", rcssserver,
                      " server::port={port} server::coach_port={trainer_port}"
                      " server::olcoach_port={coach_port} server::synch_mode=",
                      synch ? 1 : 0,
                      " server::coach=1 server::game_logging=0 server::text_logging=0"
                      " player::random_seed={int_seed}");
}

// All of a process's stdout.
std::string Output(MuralProcess& p) {
  std::string out;
  for (std::string line; !(line = p.Line()).empty();) out += line;
  return out;
}

constexpr const char* kGivengo = "plans/experiments/givengo.textpb";
constexpr const char* kSinglepass = "plans/experiments/singlepass.textpb";

TEST(RcssServerTest, ATrialInEveryModeFinishesInSynchModeWithNoMissedCycle) {
  MURAL_REQUIRE_RCSSSERVER();
  const std::string cmd = Command(rcssserver, ConfDir("modes"), true);
  for (const char* mode : {"train", "retrieval", "rl", "search"}) {
    MuralProcess p(MURAL_BIN, {"trial", "--spec", kGivengo, "--mode", mode, "--index", "1",
                               "--soccer-server", cmd, "--json"});
    const std::string out = Output(p);
    EXPECT_EQ(p.Wait(), 0) << mode << ": " << out;
    EXPECT_THAT(out, HasSubstr("\"missed_cycles\":0,")) << mode << ": " << out;
    EXPECT_THAT(out, HasSubstr("\"mode\":\"" + std::string(mode) + "\"")) << out;
  }
}

// A real-time server's clock does not wait: the players synchronize with its visual clock
// (Appendix C) and each cycle's commands must reach it before its next step.
TEST(RcssServerTest, ATrialFinishesInRealTimeWithNoMissedCycle) {
  MURAL_REQUIRE_RCSSSERVER();
  absl::StatusOr<std::unique_ptr<arena::SoccerServerProcess>> server =
      arena::SoccerServerProcess::Start(Command(rcssserver, ConfDir("real_time"), false), 1);
  ASSERT_TRUE(server.ok()) << server.status();
  {
    // The server is up once its trainer port answers; this trainer then leaves.
    absl::StatusOr<std::unique_ptr<arena::Field>> up = (*server)->Connect(absl::Seconds(10));
    ASSERT_TRUE(up.ok()) << up.status();
    EXPECT_TRUE((*up)->real_time());
  }
  MuralProcess p(MURAL_BIN, {"trial", "--spec", kSinglepass, "--index", "0", "--server",
                             absl::StrCat("127.0.0.1:", (*server)->port()), "--json"});
  const std::string out = Output(p);
  EXPECT_EQ(p.Wait(), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"missed_cycles\":0,")) << out;
}

// rcssserver keeps one offline coach: before the trainer said (bye), a second trial on the
// same running server was told already_have_offline_coach.
TEST(RcssServerTest, ATrainerLeavesSoThatTheNextOneMayJoin) {
  MURAL_REQUIRE_RCSSSERVER();
  absl::StatusOr<std::unique_ptr<arena::SoccerServerProcess>> server =
      arena::SoccerServerProcess::Start(Command(rcssserver, ConfDir("bye"), true), 2);
  ASSERT_TRUE(server.ok()) << server.status();
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<std::unique_ptr<arena::Field>> field = (*server)->Connect(absl::Seconds(10));
    ASSERT_TRUE(field.ok()) << i << ": " << field.status();
  }
  // While one is connected, another is refused with the server's reason.
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> first =
      agent::TrainerClient::Connect("127.0.0.1", (*server)->port() + 1);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> second =
      agent::TrainerClient::Connect("127.0.0.1", (*server)->port() + 1);
  EXPECT_THAT(second.status().message(), HasSubstr("already_have_offline_coach"));
}

// The server's own words when it will not start: rcssserver 19 has no server::random_seed.
TEST(RcssServerTest, AServerThatWillNotStartIsQuotedWithItsStatusAndStderr) {
  MURAL_REQUIRE_RCSSSERVER();
  MuralProcess p(MURAL_BIN,
                 {"trial", "--spec", kSinglepass, "--soccer-server",
                  absl::StrCat("RCSS_CONF_DIR=", ConfDir("bad"), " ", rcssserver,
                               " server::port={port} server::random_seed={seed}")},
                 ::testing::TempDir() + "/rcss_bad.stderr");
  EXPECT_EQ(p.Wait(), 1);
  const std::string err = testing::ReadFile(::testing::TempDir() + "/rcss_bad.stderr");
  EXPECT_THAT(err, HasSubstr("exited with status 1"));
  EXPECT_THAT(err, HasSubstr("'server' has no parameter called 'random_seed'"));
}

// The skill bench's figures, in synch mode and in real time, against what a working player
// does on any server (docs/arena.md). In real time, whose trials last 100 ms a cycle, three
// trials per figure: before sees showed the committed gaze, a real-time player took a see
// sent 50 ms into the cycle of its turn_neck for the new gaze, and passes of 10 and 20 m
// came through in 0.7 of trials, dribbles in 0.2 (they are 0.95-1.0 now, as in synch mode).
TEST(RcssServerTest, TheSkillBenchRunsInSynchModeAndInRealTime) {
  MURAL_REQUIRE_RCSSSERVER();
  for (const bool synch : {true, false}) {
    absl::StatusOr<std::unique_ptr<arena::SoccerServerProcess>> server =
        arena::SoccerServerProcess::Start(
            Command(rcssserver, ConfDir(synch ? "bench_synch" : "bench_rt"), synch), 3);
    ASSERT_TRUE(server.ok()) << server.status();
    {
      absl::StatusOr<std::unique_ptr<arena::Field>> up = (*server)->Connect(absl::Seconds(10));
      ASSERT_TRUE(up.ok()) << up.status();
    }
    MuralProcess p(MURAL_BIN, {"bench", "skills", "--trials", synch ? "10" : "3", "--json",
                               "--server", absl::StrCat("127.0.0.1:", (*server)->port())});
    const std::string out = Output(p);
    ASSERT_EQ(p.Wait(), 0) << out;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(out, m, std::regex(R"("localization_error_mean_m":([0-9.e-]+))")))
        << out;
    EXPECT_LT(std::stod(m[1]), 1.0) << out;
    for (const char* figure : {"pass_completion_10m", "pass_completion_20m", "dribble_success"}) {
      ASSERT_TRUE(std::regex_search(out, m, std::regex(absl::StrCat("\"", figure, "\":([0-9.]+)"))))
          << out;
      EXPECT_GE(std::stod(m[1]), 0.5)
          << figure << (synch ? " in synch mode: " : " in real time: ") << out;
    }
  }
}

TEST(RcssServerTest, MuralRunOnRcssServerFinishesWithNoMissedCycle) {
  MURAL_REQUIRE_RCSSSERVER();
  const std::string out_dir = ::testing::TempDir() + "/rcss_run";
  std::filesystem::remove_all(out_dir);
  const std::string stderr_path = ::testing::TempDir() + "/rcss_run.stderr";
  MuralProcess p(MURAL_BIN,
                 {"run", kSinglepass, "--scale", "0.002", "--threads", "2", "--out", out_dir,
                  "--soccer-server", Command(rcssserver, ConfDir("run"), true)},
                 stderr_path);
  ASSERT_EQ(p.Wait(), 0) << testing::ReadFile(stderr_path);
  const std::string err = testing::ReadFile(stderr_path);
  EXPECT_THAT(err, HasSubstr("mural run: 50 trials in ")) << err;
  EXPECT_THAT(err, HasSubstr(", 0 missed cycles)")) << err;
  EXPECT_FALSE(testing::ReadFile(out_dir + "/merged.mpl").empty());
}

// Two workers, each starting rcssserver per trial, with the coordinator's default leases:
// a job whose trials take seconds each finishes.
TEST(RcssServerTest, AClusterJobOnTwoRcssServerWorkersFinishes) {
  MURAL_REQUIRE_RCSSSERVER();
  testing::Cluster c("rcss");
  ASSERT_TRUE(c.StartCoordinator(/*lease_seconds=*/20));
  const std::string cmd = Command(rcssserver, ConfDir("cluster"), true);
  c.worker_args = {"--soccer-server", cmd};
  c.AddWorker();
  c.AddWorker();
  const std::string id = c.Submit(kSinglepass, "0.002");  // 50 trials
  ASSERT_FALSE(id.empty());
  const std::string end = c.WaitForEnd(id, 600);
  EXPECT_THAT(end, HasSubstr(": done")) << end;
  EXPECT_THAT(end, HasSubstr(", trials on soccer-server " + cmd)) << end;
  const std::string out = c.Fetch(id);
  EXPECT_FALSE(testing::ReadFile(out + "/merged.mpl").empty());
}

}  // namespace
}  // namespace mural
