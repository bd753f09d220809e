// The opponents of §3.6 on the skill arena: still in training, intercepting in application.
#include "agent/skills/opponent_behaviour.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"

namespace mural::arena {
namespace {

TEST(OpponentBehaviourTest, OpponentsStandInTrainingAndInterceptInApplication) {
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

// §3.6: opponents intercept a ball "approaching towards them"; otherwise they monitor. A
// still ball 3 m away (where a dribble ends) is watched, not run for: the opponent does
// not dash and never has the ball in reach. (It went and took it before.)
TEST(OpponentBehaviourTest, AnApplicationOpponentLeavesABallThatIsNotComingAtIt) {
  SkillArena arena(27);
  const int opp = arena.AddAgent("Opp", {0, 3}, -90);  // facing the ball
  arena.agenda(opp).Clear();
  arena.PlaceBall({0, 0}, {0, 0});
  arena.Start();
  arena.SetDefault(opp, agent::OpponentBehaviour(/*application=*/true));
  for (int c = 0; c < 40; ++c) {
    arena.Step();
    EXPECT_FALSE(arena.Kickable(opp)) << "cycle " << c;
  }
  EXPECT_EQ(arena.truth(opp).dash_count, 0);
}

}  // namespace
}  // namespace mural::arena
