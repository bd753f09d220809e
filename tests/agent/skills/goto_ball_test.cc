// GotoBall on the skill arena: arriving from the approach direction.
#include "agent/skills/goto_ball.h"

#include <cmath>
#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(GotoBallTest, FromBehind) {
  SkillArena arena(21);
  const int a = arena.AddAgent("Ref", {-10, 5}, 0);
  arena.PlaceBall({0, 0});
  arena.Start();
  arena.Run(3);
  // Approach along +x (facing the opponent goal): arrive west of the ball, facing east.
  arena.agenda(a).Push(std::make_unique<agent::GotoBall>(0.0));
  EXPECT_EQ(RunUntilDone(arena, a, 60, "goto-ball"), "goto-ball:ok");
  EXPECT_TRUE(arena.Kickable(a));
  EXPECT_LT(arena.truth(a).pos.x(), arena.world().ball().pos.x());
  EXPECT_LT(std::fabs(std::remainder(arena.truth(a).body, 2 * kPi)), 20 * kPi / 180);
}

}  // namespace
}  // namespace mural::arena
