// DribbleBall on the skill arena: the randomized dribble trial.
#include "agent/skills/dribble_ball.h"

#include <memory>
#include <string>

#include "arena/skill_arena.h"
#include "gtest/gtest.h"
#include "tests/agent/skills/arena_runs.h"

namespace mural::arena {
namespace {

TEST(DribbleBallTest, ADribbleEndsWithinItsTolerance) {
  EXPECT_GE(Successes([](uint64_t s) {
              int cycles = 0;
              absl::StatusOr<bool> ok = DribbleTrial(s, &cycles);
              return ok.ok() ? absl::StatusOr<bool>(*ok && cycles > 0) : ok;
            }),
            8);
}

}  // namespace
}  // namespace mural::arena
