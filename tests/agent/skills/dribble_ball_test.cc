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

// The end speed reaches the kicks: the same ten dribbles take other cycle counts when the
// ball reaches the waypoint rolling at 0.5 than when it stops there, and both end within
// tolerance. Rolling used to be the sooner one (13-22 cycles against 31-39), until the
// simulator sent one see of each cycle after the think, as the server does: rolling now
// takes 14-17 cycles in half of these seeds and 56-66 in the others, so over the ten it is
// not sooner.
TEST(DribbleBallTest, TheEndSpeedChangesTheDribbleAndBothEndWithinTolerance) {
  int stop_cycles = 0, rolling_cycles = 0, stop_ok = 0, rolling_ok = 0, differ = 0;
  for (uint64_t s = 1; s <= 10; ++s) {
    int c0 = 0, c1 = 0;
    absl::StatusOr<bool> stop = DribbleTrial(s, &c0, nullptr, 0);
    absl::StatusOr<bool> rolling = DribbleTrial(s, &c1, nullptr, 0.5);
    ASSERT_TRUE(stop.ok() && rolling.ok());
    stop_cycles += *stop ? c0 : 150;
    rolling_cycles += *rolling ? c1 : 150;
    stop_ok += *stop;
    rolling_ok += *rolling;
    differ += c0 != c1;
  }
  EXPECT_GE(stop_ok, 8);
  EXPECT_GE(rolling_ok, 8);
  EXPECT_EQ(differ, 10);
  EXPECT_NE(rolling_cycles, stop_cycles);
}

}  // namespace
}  // namespace mural::arena
