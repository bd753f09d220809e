// PassBall on the skill arena: the randomized pass trial, and a pass to an area.
#include "agent/skills/pass_ball.h"

#include <array>
#include <memory>
#include <string>

#include "agent/skills/goto_area.h"
#include "agent/skills/stand.h"
#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

TEST(PassBallTest, APassReachesAStationaryTeammate) {
  EXPECT_GE(Successes([](uint64_t s) { return PassTrial(s, 15, false); }), 9);
}

TEST(PassBallTest, PassToAnAreaStopsNearItsCentre) {
  SkillArena arena(28);
  const int a = arena.AddAgent("Ref", {-10, 0}, 0);
  arena.PlaceBall({-9.5, 0});
  arena.Start();
  arena.Run(3);
  const std::array<Vec2, 4> area = {Vec2(2, -3), Vec2(8, -3), Vec2(8, 3), Vec2(2, 3)};
  arena.SetDefault(a, std::make_unique<agent::Stand>());  // nobody runs after the ball
  arena.agenda(a).Push(agent::PassBall::ToArea(area));
  arena.Run(60);
  EXPECT_TRUE(agent::GotoArea::Inside(area, arena.world().ball().pos));
}

}  // namespace
}  // namespace mural::arena
