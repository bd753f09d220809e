// `mural agent` and `mural trainer` as separate processes against `mural sim serve`, all on
// loopback with free ports; every process is started and stopped by the test (by PID).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

extern char** environ;

namespace mural {
namespace {

using ::testing::HasSubstr;

// A child process with its stdout on a pipe.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int out[2];
    if (::pipe(out) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    args.insert(args.begin(), MURAL_BIN);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, MURAL_BIN, &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
  }
  ~Child() {
    Stop();
    if (out_) std::fclose(out_);
  }
  std::string Line() {
    char buf[4096];
    return out_ && std::fgets(buf, sizeof buf, out_) ? std::string(buf) : "";
  }
  int Wait() {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, 0) == pid_) pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  void Stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
};

TEST(AgentCommandsTest, AnAgentProcessInterceptsABallTheTrainerRolls) {
  Child server({"sim", "serve", "--port", "0", "--synch", "--seed", "2"});
  const std::string first = server.Line();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(first, m, std::regex(R"(:(\d+) trainer (\d+))"))) << first;
  const std::string player_port = m[1], trainer_port = m[2];

  Child agent({"agent", "--port", player_port, "--team", "Ref", "--cycles", "40"});
  EXPECT_EQ(agent.Line(), "mural agent: connected as Ref l 1\n");

  Child setup({"trainer", "--port", trainer_port, "(move (player Ref 1) -10 0 0)",
               "(move (ball) 0 0 0 -1.2 0)", "(change_mode play_on)"});
  EXPECT_EQ(setup.Line(), "(ok move)\n");
  EXPECT_EQ(setup.Line(), "(ok move)\n");
  EXPECT_EQ(setup.Line(), "(ok change_mode)\n");
  EXPECT_EQ(setup.Wait(), 0);

  EXPECT_THAT(agent.Line(), HasSubstr("mural agent: 40 cycles; believes it is at ("));
  EXPECT_EQ(agent.Wait(), 0);

  // The agent went for the ball: it stands within 2 m of it.
  Child look({"trainer", "--port", trainer_port, "(look)"});
  const std::string state = look.Line();
  std::smatch b, p;
  ASSERT_TRUE(std::regex_search(state, b, std::regex(R"(\(\(b\) (\S+) (\S+) )"))) << state;
  ASSERT_TRUE(std::regex_search(state, p, std::regex(R"(\(\(p "Ref" 1\) (\S+) (\S+) )"))) << state;
  const double dx = std::stod(b[1]) - std::stod(p[1]), dy = std::stod(b[2]) - std::stod(p[2]);
  EXPECT_LT(std::sqrt(dx * dx + dy * dy), 2.0) << state;
  EXPECT_EQ(look.Wait(), 0);
}

TEST(AgentCommandsTest, TrainerRefusesBadCommandsAndAgentNeedsATeam) {
  Child server({"sim", "serve", "--port", "0", "--synch"});
  std::smatch m;
  const std::string first = server.Line();
  ASSERT_TRUE(std::regex_search(first, m, std::regex(R"(:(\d+) trainer (\d+))")));
  Child bad({"trainer", "--port", m[2], "(move (ghost) 1 2)"});
  EXPECT_EQ(bad.Wait(), 1);
  Child no_team({"agent", "--port", m[1]});
  EXPECT_EQ(no_team.Wait(), 2);
}

}  // namespace
}  // namespace mural
