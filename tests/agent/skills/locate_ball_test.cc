// LocateBall on the skill arena: a ball behind the player.
#include "agent/skills/locate_ball.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

TEST(LocateBallTest, BehindThePlayer) {
  SkillArena arena(23);
  const int a = arena.AddAgent("Ref", {0, 0}, 0);
  arena.PlaceBall({-10, 0});
  arena.Start();
  arena.Run(2);
  arena.agenda(a).Push(std::make_unique<agent::LocateBall>());
  EXPECT_EQ(RunUntilDone(arena, a, 20, "locate-ball"), "locate-ball:ok");
  ASSERT_TRUE(arena.model(a).ball().has_value());
  EXPECT_LT((arena.model(a).ball()->pos - Vec2(-10, 0)).norm(), 1.0);
}

}  // namespace
}  // namespace mural::arena
