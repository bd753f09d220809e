// The skill arena's trials and bench: pure functions of their seed in-process, the same
// trials over UDP on a real `mural sim serve --synch` process, and a lost server is the
// trial's error, not a missed pass.
#include "arena/skill_arena.h"

#include <memory>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/mural_process.h"
#include "tests/common/status_matchers.h"

namespace mural::arena {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

std::vector<double> Figures(const SkillFigures& f) {
  return {f.localization_error_mean_m,
          f.localization_error_p95_m,
          f.ball_velocity_error_mean,
          f.pass_completion_10m,
          f.pass_completion_20m,
          f.pass_completion_30m,
          f.pass_completion_20m_one_opponent,
          f.interception_success,
          f.dribble_success,
          f.dribble_mean_cycles};
}

TEST(SkillArenaTest, TheBenchIsAPureFunctionOfItsSeed) {
  absl::StatusOr<SkillFigures> a = RunSkillBench(4, 11);
  absl::StatusOr<SkillFigures> b = RunSkillBench(4, 11);
  absl::StatusOr<SkillFigures> other = RunSkillBench(4, 12);
  ASSERT_THAT(a, IsOk());
  ASSERT_THAT(b, IsOk());
  ASSERT_THAT(other, IsOk());
  EXPECT_EQ(Figures(*a), Figures(*b));  // to the bit
  EXPECT_NE(Figures(*a), Figures(*other));
  // Rates are fractions of the 4 trials; a dribble takes cycles; errors are distances.
  const std::vector<double> f = Figures(*a);
  for (size_t i = 3; i <= 8; ++i) EXPECT_EQ(f[i] * 4, static_cast<int>(f[i] * 4)) << i;
  EXPECT_GT(a->localization_error_mean_m, 0);
  if (a->dribble_success > 0) {
    EXPECT_GT(a->dribble_mean_cycles, 0);
  }
}

// A trial on its own fresh field plays as on a borrowed in-process field of the same seed:
// the borrowed arena's parking finds no pooled players, so nothing differs.
TEST(SkillArenaTest, ATrialOnABorrowedFieldOfItsSeedIsTheSameTrial) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    std::unique_ptr<Field> pass_field = InProcessField(seed);
    EXPECT_EQ(PassTrial(seed, 20, true).value(),
              PassTrial(seed, 20, true, pass_field.get()).value())
        << seed;
    std::unique_ptr<Field> dribble_field = InProcessField(seed);
    int own = 0, borrowed = 0;
    EXPECT_EQ(DribbleTrial(seed, &own).value(),
              DribbleTrial(seed, &borrowed, dribble_field.get()).value())
        << seed;
    EXPECT_EQ(own, borrowed) << seed;
  }
}

TEST(SkillArenaTest, TheBenchRunsOverUdpOnOneServersPooledPlayers) {
  mural::testing::SimServer server({"--synch", "--seed", "3"});
  ASSERT_TRUE(server.ok());
  absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", server.player_port);
  ASSERT_THAT(field, IsOk());
  absl::StatusOr<SkillFigures> f = RunSkillBench(2, 1, field->get());
  ASSERT_THAT(f, IsOk());
  EXPECT_GT(f->localization_error_mean_m, 0);
  EXPECT_LT(f->localization_error_mean_m, 2.0);
  // Two passes of 10 m between teammates standing still: neither is missed.
  EXPECT_EQ(f->pass_completion_10m, 1.0);
}

// The trainer is connected, then the server goes: every trial reports the lost server (a
// receive that timed out) instead of a failed pass, interception or dribble.
TEST(SkillArenaTest, ALostServerIsTheTrialsErrorNotAFailedTrial) {
  mural::testing::SimServer server({"--synch"});
  ASSERT_TRUE(server.ok());
  absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", server.player_port);
  ASSERT_THAT(field, IsOk());
  server.Stop();
  const auto lost_server =
      StatusIs(absl::StatusCode::kDeadlineExceeded, HasSubstr("no message from the server"));
  EXPECT_THAT(PassTrial(1, 10, false, field->get()), lost_server);
  EXPECT_THAT(InterceptTrial(1, field->get()), lost_server);
  int cycles = 0;
  EXPECT_THAT(DribbleTrial(1, &cycles, field->get()), lost_server);
  EXPECT_THAT(RunSkillBench(1, 1, field->get()), lost_server);
}

}  // namespace
}  // namespace mural::arena
