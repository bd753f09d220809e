// InterceptBall on the skill arena: the randomized interception trial.
#include "agent/skills/intercept_ball.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

TEST(InterceptBallTest, InterceptingAMovingBall) {
  EXPECT_GE(Successes([](uint64_t s) { return InterceptTrial(s); }), 9);
}

}  // namespace
}  // namespace mural::arena
