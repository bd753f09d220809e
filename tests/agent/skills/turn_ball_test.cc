// TurnBall on the skill arena.
#include "agent/skills/turn_ball.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TurnBallTest, ToTheLeft) {
  SkillArena arena(24);
  const int a = arena.AddAgent("Ref", {0, 0}, 0);
  arena.PlaceBall({0.6, 0});
  arena.Start();
  arena.Run(3);
  // -90 degrees relative to the body: the player's left in server coordinates (y up).
  arena.agenda(a).Push(std::make_unique<agent::TurnBall>(-kPi / 2));
  EXPECT_EQ(RunUntilDone(arena, a, 25, "turn-ball"), "turn-ball:ok");
  EXPECT_TRUE(arena.Kickable(a));
  const Vec2 rel = arena.world().ball().pos - arena.truth(a).pos;
  EXPECT_LT(rel.y(), -0.3);  // the ball went to the player's left
}

}  // namespace
}  // namespace mural::arena
