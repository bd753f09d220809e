// GotoPosition on the skill arena: around a player in the way.
#include "agent/skills/goto_position.h"

#include <algorithm>
#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"

namespace mural::arena {
namespace {

TEST(GotoPositionTest, GotoAvoidsABlockingPlayer) {
  SkillArena arena(11);
  const int me = arena.AddAgent("Ref", {-10, 0}, 0);
  const int blocker = arena.AddAgent("Opp", {-5, 0}, 180);
  arena.PlaceBall({30, 30});
  arena.Start();
  arena.Run(3);
  ASSERT_FALSE(arena.model(me).Opponents().empty());  // it has seen the blocker
  arena.agenda(me).Push(std::make_unique<agent::GotoPosition>(Vec2(0, 0), 0.7));
  double closest = 100;
  bool arrived = false;
  for (int c = 0; c < 60 && !arrived; ++c) {
    arena.Step();
    closest = std::min(closest, (arena.truth(me).pos - arena.truth(blocker).pos).norm());
    for (const std::string& f : arena.finished(me)) arrived |= f == "goto-position:ok";
  }
  EXPECT_TRUE(arrived);
  EXPECT_GT(closest, 0.6);  // never touched (players collide below 2 * 0.3 m)
  EXPECT_LT(arena.truth(me).pos.norm(), 1.2);
}

}  // namespace
}  // namespace mural::arena
