// Skills in the simulator with fixed seeds, judged by its ground truth.
#include "agent/skills/skills.h"

#include <functional>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"

namespace mural::arena {
namespace {

int Successes(const std::function<absl::StatusOr<bool>(uint64_t)>& trial) {
  int n = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const absl::StatusOr<bool> ok = trial(seed);
    EXPECT_TRUE(ok.ok()) << ok.status();
    n += ok.value_or(false) ? 1 : 0;
  }
  return n;
}

TEST(SkillsTest, APassReachesAStationaryTeammate) {
  EXPECT_GE(Successes([](uint64_t s) { return PassTrial(s, 15, false); }), 9);
}

TEST(SkillsTest, InterceptingAMovingBall) {
  EXPECT_GE(Successes([](uint64_t s) { return InterceptTrial(s); }), 9);
}

TEST(SkillsTest, ADribbleEndsWithinItsTolerance) {
  EXPECT_GE(Successes([](uint64_t s) {
              int cycles = 0;
              absl::StatusOr<bool> ok = DribbleTrial(s, &cycles);
              return ok.ok() ? absl::StatusOr<bool>(*ok && cycles > 0) : ok;
            }),
            8);
}

TEST(SkillsTest, GotoAvoidsABlockingPlayer) {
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
