// The other RAMs in the simulator (fixed seeds, noise on), judged by its ground truth.
#include "agent/skills/more_skills.h"

#include <cmath>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"

namespace mural::arena {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Runs until an action named like the last pushed one finishes; its outcome, or "" on
// timeout. (Helpers the agenda pushes on the way finish too; they are skipped.)
std::string RunUntilDone(SkillArena& arena, int agent, int cycles, const std::string& name) {
  const size_t before = arena.finished(agent).size();
  for (int c = 0; c < cycles; ++c) {
    arena.Step();
    const std::vector<std::string>& done = arena.finished(agent);
    for (size_t i = before; i < done.size(); ++i) {
      if (done[i].rfind(name + ":", 0) == 0) return done[i];
    }
  }
  return "";
}

TEST(MoreSkillsTest, GotoBallFromBehind) {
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

TEST(MoreSkillsTest, GotoAreaEndsInside) {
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

TEST(MoreSkillsTest, PassToAnAreaStopsNearItsCentre) {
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

TEST(MoreSkillsTest, InsideTestOfAQuadrilateral) {
  const std::array<Vec2, 4> square = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  EXPECT_TRUE(agent::GotoArea::Inside(square, {0.5, 0.5}));
  EXPECT_TRUE(agent::GotoArea::Inside(square, {1, 0.5}));  // on an edge
  EXPECT_FALSE(agent::GotoArea::Inside(square, {1.1, 0.5}));
  const std::array<Vec2, 4> reversed = {square[3], square[2], square[1], square[0]};
  EXPECT_TRUE(agent::GotoArea::Inside(reversed, {0.5, 0.5}));
}

TEST(MoreSkillsTest, LocateBallBehindThePlayer) {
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

TEST(MoreSkillsTest, TurnBallToTheLeft) {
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

TEST(MoreSkillsTest, ScanFieldWithTheNeckAndWithTheBody) {
  SkillArena arena(25);
  const int a = arena.AddAgent("Ref", {0, 0}, 0);
  arena.PlaceBall({30, 30});
  arena.Start();
  arena.Run(2);
  arena.agenda(a).Push(std::make_unique<agent::ScanField>(false));
  EXPECT_EQ(RunUntilDone(arena, a, 10, "scan-field"), "scan-field:ok");
  EXPECT_NEAR(arena.truth(a).body, 0, 1e-9);  // the body never turned
  arena.agenda(a).Push(std::make_unique<agent::ScanField>(true));
  EXPECT_EQ(RunUntilDone(arena, a, 10, "scan-field"), "scan-field:ok");
  EXPECT_GT(arena.truth(a).turn_count, 3);
}

TEST(MoreSkillsTest, GuardGoalStandsBetweenBallAndGoal) {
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

TEST(MoreSkillsTest, OpponentsStandInTrainingAndInterceptInApplication) {
  for (bool application : {false, true}) {
    SkillArena arena(27);
    const int opp = arena.AddAgent("Opp", {0, 0}, 0);  // facing the ball
    arena.agenda(opp).Clear();
    arena.PlaceBall({10, 0}, {-1.5, 0});  // rolling toward the opponent... then past it
    arena.Start();
    // Replace the default action with the §3.6 behaviour.
    arena.SetDefault(opp, agent::OpponentBehaviour(application));
    arena.world().Trainer(sim::MovePlayer("Opp", 1, 0, 3, 0));  // 3 m off the ball's line
    bool got = false;
    for (int c = 0; c < 30 && !got; ++c) {
      arena.Step();
      got = arena.Kickable(opp);
    }
    EXPECT_EQ(got, application) << (application ? "application" : "training");
    if (!application) {
      EXPECT_EQ(arena.truth(opp).dash_count, 0);  // stood still
    }
  }
}

}  // namespace
}  // namespace mural::arena
