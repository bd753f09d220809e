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

// The kick's speed by hand, with the Soccer Server's ball decay 0.94: a ball kicked at v0
// covers (v0 - v_end) / 0.06 m before it slows to v_end, so v0 = v_end + 0.06 d, capped at
// 1.2 (and by ball_speed_max 3.0).
TEST(DribbleBallTest, TheKickReachesTheWaypointAtTheEndSpeed) {
  const agent::BodyParams body;
  EXPECT_NEAR(agent::DribbleBall::KickSpeed(10, 0, body), 0.6, 1e-12);
  EXPECT_NEAR(agent::DribbleBall::KickSpeed(10, 0.5, body), 1.1, 1e-12);
  EXPECT_NEAR(agent::DribbleBall::KickSpeed(3, 0.5, body), 0.68, 1e-12);
  EXPECT_NEAR(agent::DribbleBall::KickSpeed(1, 0, body), 0.06, 1e-12);
  EXPECT_EQ(agent::DribbleBall::KickSpeed(30, 0, body), 1.2);
  EXPECT_EQ(agent::DribbleBall::KickSpeed(10, 1.0, body), 1.2);
}

// Stopping the ball at the waypoint makes the last metres crawl (6% of what is left per cycle):
// the same ten dribbles take fewer cycles when the ball reaches the waypoint rolling at 0.5,
// and still end within tolerance.
TEST(DribbleBallTest, ARollingEndSpeedEndsTheDribbleSooner) {
  int stop_cycles = 0, rolling_cycles = 0, rolling_ok = 0;
  for (uint64_t s = 1; s <= 10; ++s) {
    int c0 = 0, c1 = 0;
    absl::StatusOr<bool> stop = DribbleTrial(s, &c0, nullptr, 0);
    absl::StatusOr<bool> rolling = DribbleTrial(s, &c1, nullptr, 0.5);
    ASSERT_TRUE(stop.ok() && rolling.ok());
    stop_cycles += *stop ? c0 : 150;
    rolling_cycles += *rolling ? c1 : 150;
    rolling_ok += *rolling;
  }
  EXPECT_GE(rolling_ok, 8);
  EXPECT_LT(rolling_cycles, stop_cycles);
}

}  // namespace
}  // namespace mural::arena
