// GotoArea on the skill arena, and its inside test.
#include "agent/skills/goto_area.h"

#include <array>
#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

TEST(GotoAreaTest, EndsInside) {
  SkillArena arena(22);
  const int a = arena.AddAgent("Ref", {-20, 10}, 90);
  arena.PlaceBall({30, 30});
  arena.Start();
  arena.Run(3);
  // Givengo's step-20 region for A, rotated: a diamond around (-10, 0).
  const std::array<Vec2, 4> diamond = {Vec2(-12, 0), Vec2(-10, -2), Vec2(-8, 0), Vec2(-10, 2)};
  arena.agenda(a).Push(std::make_unique<agent::GotoArea>(diamond));
  EXPECT_EQ(RunUntilDone(arena, a, 60, "goto-area"), "goto-area:ok");
  EXPECT_TRUE(agent::GotoArea::Inside(diamond, arena.truth(a).pos));
}

TEST(GotoAreaTest, InsideTestOfAQuadrilateral) {
  const std::array<Vec2, 4> square = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  EXPECT_TRUE(agent::GotoArea::Inside(square, {0.5, 0.5}));
  EXPECT_TRUE(agent::GotoArea::Inside(square, {1, 0.5}));  // on an edge
  EXPECT_FALSE(agent::GotoArea::Inside(square, {1.1, 0.5}));
  const std::array<Vec2, 4> reversed = {square[3], square[2], square[1], square[0]};
  EXPECT_TRUE(agent::GotoArea::Inside(reversed, {0.5, 0.5}));
}

}  // namespace
}  // namespace mural::arena
