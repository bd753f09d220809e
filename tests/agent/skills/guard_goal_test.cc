// GuardGoal on the skill arena.
#include "agent/skills/guard_goal.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"

namespace mural::arena {
namespace {

TEST(GuardGoalTest, StandsBetweenBallAndGoal) {
  SkillArena arena(26);
  const int a = arena.AddAgent("Ref", {-45, 10}, 0);
  arena.PlaceBall({-30, 10});
  arena.Start();
  arena.Run(3);
  arena.agenda(a).Push(std::make_unique<agent::GuardGoal>(Vec2(-52.5, 0), 40));
  arena.Run(40);
  // On the segment from the goal centre toward the ball, 2 m out.
  const Vec2 want = Vec2(-52.5, 0) + (Vec2(-30, 10) - Vec2(-52.5, 0)).normalized() * 2.0;
  EXPECT_LT((arena.truth(a).pos - want).norm(), 1.0);
}

}  // namespace
}  // namespace mural::arena
