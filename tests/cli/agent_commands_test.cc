// `mural agent` and `mural trainer` as separate processes against `mural sim serve`, all on
// loopback with free ports; every process is started and stopped by the test (by PID).
#include <cmath>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/mural_process.h"

namespace mural {
namespace {

using ::testing::HasSubstr;

using Child = testing::MuralProcess;

TEST(AgentCommandsTest, AnAgentProcessInterceptsABallTheTrainerRolls) {
  testing::SimServer server({"--synch", "--seed", "2"});
  ASSERT_TRUE(server.ok());
  const std::string player_port = std::to_string(server.player_port);
  const std::string trainer_port = std::to_string(server.trainer_port);

  Child agent({"agent", "--port", player_port, "--team", "Ref", "--cycles", "40"});
  EXPECT_EQ(agent.Line(), "mural agent: connected as Ref l 1\n");

  // The ball's velocity and play_on in one datagram: the server runs free in synch mode while
  // the agent answers, and a cycle between them (before kick-off the ball is held still)
  // would stop the ball before it rolled. A loaded machine once did that.
  Child setup({"trainer", "--port", trainer_port, "(move (player Ref 1) -10 0 0)",
               "(move (ball) 0 0 0 -1.2 0)(change_mode play_on)"});
  EXPECT_EQ(setup.Line(), "(ok move)\n");
  // The reply to the datagram's last command (the trainer client matches each to its own).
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

// Two agent processes carry out Singlepass (A.3) over UDP, each told its role; the trainer
// sets up the experiment's constellation (A at (-10,-10) facing 90, B 15 m along that view,
// the ball at A's feet) and both roles report the plan done, with one case each retained.
TEST(AgentCommandsTest, TwoAgentProcessesCarryOutSinglepassInTheirRoles) {
  testing::SimServer server({"--synch", "--seed", "2"});
  ASSERT_TRUE(server.ok());
  const std::string player_port = std::to_string(server.player_port);
  const char* plan = "plans/library/singlepass.mpl";
  const std::string cases_a = ::testing::TempDir() + "/singlepass_a.mpl";
  const std::string cases_b = ::testing::TempDir() + "/singlepass_b.mpl";
  Child a({"agent", "--port", player_port, "--team", "MuRAL", "--plan", plan, "--role", "A",
           "--cycles", "300", "--cases-out", cases_a});
  EXPECT_EQ(a.Line(), "mural agent: connected as MuRAL l 1\n");
  Child b({"agent", "--port", player_port, "--team", "MuRAL", "--plan", plan, "--role", "B",
           "--cycles", "300", "--cases-out", cases_b});
  EXPECT_EQ(b.Line(), "mural agent: connected as MuRAL l 2\n");
  Child setup({"trainer", "--port", std::to_string(server.trainer_port),
               "(move (player MuRAL 1) -10 -10 90)", "(move (player MuRAL 2) -10 5 -90)",
               "(move (ball) -10 -9.5)", "(change_mode play_on)"});
  EXPECT_EQ(setup.Wait(), 0);
  for (Child* c : {&a, &b}) {
    EXPECT_THAT(c->Line(), HasSubstr("cycles; believes it is at ("));
  }
  EXPECT_THAT(a.Line(), HasSubstr("plan Singlepass role A: succeeded; steps 10:ok; 1 cases"));
  EXPECT_THAT(b.Line(), HasSubstr("plan Singlepass role B: succeeded; steps 10:ok; 1 cases"));
  EXPECT_EQ(a.Wait(), 0);
  EXPECT_EQ(b.Wait(), 0);

  // The two files merge into one plan holding a case for each role.
  const std::string merged = ::testing::TempDir() + "/singlepass_ab.mpl";
  Child merge({"plan", "merge", "-o", merged, cases_a, cases_b});
  EXPECT_EQ(merge.Wait(), 0);
  Child stats({"plan", "stats", "--json", merged});
  std::string json;
  for (std::string line = stats.Line(); !line.empty(); line = stats.Line()) json += line;
  EXPECT_EQ(stats.Wait(), 0);
  EXPECT_THAT(json, HasSubstr("\"cases\": \"2\"")) << json;
}

// The same trial over UDP against our server (its port 0 picks consecutive ports, so the
// trainer is at the player port + 1 as on the real server) ends as it does in-process.
TEST(AgentCommandsTest, ATrialOverUdpEndsAsItDoesInProcess) {
  testing::SimServer server({"--synch", "--seed", "2"});
  ASSERT_TRUE(server.ok());
  EXPECT_EQ(server.trainer_port, server.player_port + 1);
  const std::vector<std::string> args = {"trial",  "--spec",  "plans/experiments/singlepass.textpb",
                                         "--mode", "train",   "--opponents",
                                         "1",      "--index", "1"};
  std::vector<std::string> remote = args;
  remote.push_back("--server");
  remote.push_back("127.0.0.1:" + std::to_string(server.player_port));
  Child udp(remote), local(args);
  EXPECT_THAT(udp.Line(), HasSubstr("index 1: success in "));
  EXPECT_THAT(local.Line(), HasSubstr("index 1: success in "));
  EXPECT_THAT(udp.Line(), HasSubstr("role A: succeeded, 1 cases retained"));
  EXPECT_EQ(udp.Wait(), 0);
  EXPECT_EQ(local.Wait(), 0);
  Child bad({"trial", "--spec", "plans/experiments/singlepass.textpb", "--server", "nowhere"});
  EXPECT_EQ(bad.Wait(), 2);
}

TEST(AgentCommandsTest, AgentRefusesARoleThePlanDoesNotHave) {
  Child ghost(
      {"agent", "--team", "MuRAL", "--plan", "plans/library/singlepass.mpl", "--role", "Z"});
  EXPECT_EQ(ghost.Wait(), 2);
  Child lone({"agent", "--team", "MuRAL", "--role", "A"});
  EXPECT_EQ(lone.Wait(), 2);
}

TEST(AgentCommandsTest, TrainerRefusesBadCommandsAndAgentNeedsATeam) {
  testing::SimServer server({"--synch"});
  ASSERT_TRUE(server.ok());
  Child bad({"trainer", "--port", std::to_string(server.trainer_port), "(move (ghost) 1 2)"});
  EXPECT_EQ(bad.Wait(), 1);
  Child no_team({"agent", "--port", std::to_string(server.player_port)});
  EXPECT_EQ(no_team.Wait(), 2);
}

}  // namespace
}  // namespace mural
