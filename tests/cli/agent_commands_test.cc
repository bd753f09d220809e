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
  testing::SimServer server({"--synch"});
  ASSERT_TRUE(server.ok());
  Child bad({"trainer", "--port", std::to_string(server.trainer_port), "(move (ghost) 1 2)"});
  EXPECT_EQ(bad.Wait(), 1);
  Child no_team({"agent", "--port", std::to_string(server.player_port)});
  EXPECT_EQ(no_team.Wait(), 2);
}

}  // namespace
}  // namespace mural
