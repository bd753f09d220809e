// ServerParams::LoadConfig: a server.conf file read with ReadSmallFile.
#include "sim/params.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural::sim {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

class LoadConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_params_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(LoadConfigTest, ReadsAFile) {
  const std::string path = dir_ + "/server.conf";
  std::ofstream(path) << "# a comment\nserver::ball_decay = 0.9\n";
  ServerParams p;
  ASSERT_THAT(p.LoadConfig(path), IsOk());
  double decay = 0;
  ASSERT_THAT(p.Get("ball_decay", &decay), IsOk());
  EXPECT_EQ(decay, 0.9);
}

TEST_F(LoadConfigTest, WhatIsNotARegularFileIsRefusedAndChangesNothing) {
  ServerParams p;
  EXPECT_THAT(p.LoadConfig(dir_),
              StatusIs(absl::StatusCode::kFailedPrecondition, dir_ + ": is a directory"));
  EXPECT_THAT(p.LoadConfig("/dev/zero"),
              StatusIs(absl::StatusCode::kFailedPrecondition, "/dev/zero: not a regular file"));
  EXPECT_THAT(p.LoadConfig(dir_ + "/nope.conf"),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr(dir_ + "/nope.conf")));
  double decay = 0;
  ASSERT_THAT(p.Get("ball_decay", &decay), IsOk());

  EXPECT_EQ(decay, ServerParams().ball_decay);
}

// --- Heterogeneous player types (facts §2.3) ---------------------------------------------

TEST(PlayerTypesTest, TypeZeroIsTheServersOwnParameters) {
  ServerParams p;
  const std::vector<PlayerType> types = DrawPlayerTypes(p, 1);
  ASSERT_EQ(types.size(), 18u);  // player::player_types
  EXPECT_EQ(types[0], DefaultType(p));
  EXPECT_EQ(types[0].player_decay, 0.4);
  EXPECT_EQ(types[0].kickable_margin, 0.7);
  EXPECT_EQ(types[0].dash_power_rate, 0.006);
  EXPECT_EQ(types[0].extra_stamina, 50);
}

TEST(PlayerTypesTest, RandomTypesFollowTheServersTradeOffs) {
  // Each delta moves its pair of parameters together: player_decay 0.4 + d and
  // inertia_moment 5 + 25 d (d in [-0.1, 0.1]); dash_power_rate 0.006 + d and
  // stamina_inc_max 45 - 6000 d (d in [-0.0012, 0.0008]); kickable_margin 0.7 + d and
  // kick_rand 0.1 + d; extra_stamina 50 + d, effort_max 1 - 0.004 d, effort_min
  // 0.6 - 0.004 d (d in [0, 50]); the catch stretch in [1, 1.3]; and every type can reach
  // a top speed 100 dpr effort_max / (1 - decay) in (0.75, 1.05).
  ServerParams p;
  std::set<double> decays;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const std::vector<PlayerType> types = DrawPlayerTypes(p, seed);
    ASSERT_EQ(types.size(), 18u);
    for (int id = 1; id < 18; ++id) {
      const PlayerType& t = types[id];
      SCOPED_TRACE(absl::StrCat("seed ", seed, ", type ", id));
      EXPECT_EQ(t.id, id);
      const double d_decay = t.player_decay - 0.4;
      EXPECT_GE(d_decay, -0.1);
      EXPECT_LE(d_decay, 0.1);
      EXPECT_NEAR(t.inertia_moment, 5 + 25 * d_decay, 1e-12);
      const double d_dpr = t.dash_power_rate - 0.006;
      EXPECT_GE(d_dpr, -0.0012);
      EXPECT_LE(d_dpr, 0.0008);
      EXPECT_NEAR(t.stamina_inc_max, 45 - 6000 * d_dpr, 1e-9);
      const double d_kick = t.kickable_margin - 0.7;
      EXPECT_GE(d_kick, -0.1);
      EXPECT_LE(d_kick, 0.1);
      EXPECT_NEAR(t.kick_rand, 0.1 + d_kick, 1e-12);
      const double d_stamina = t.extra_stamina - 50;
      EXPECT_GE(d_stamina, 0);
      EXPECT_LE(d_stamina, 50);
      EXPECT_NEAR(t.effort_max, 1 - 0.004 * d_stamina, 1e-12);
      EXPECT_NEAR(t.effort_min, 0.6 - 0.004 * d_stamina, 1e-12);
      EXPECT_GE(t.catchable_area_l_stretch, 1);
      EXPECT_LE(t.catchable_area_l_stretch, 1.3);
      const double top = 100 * t.dash_power_rate * t.effort_max / (1 - t.player_decay);
      EXPECT_GT(top, 0.75 - 1e-10);
      EXPECT_LT(top, 1.05 + 1e-10);
      // What v19 does not vary.
      EXPECT_EQ(t.player_speed_max, 1.05);
      EXPECT_EQ(t.player_size, 0.3);
      EXPECT_EQ(t.kick_power_rate, 0.027);
      decays.insert(t.player_decay);
    }
  }
  EXPECT_EQ(decays.size(), 50u * 17u) << "every draw its own";
}

TEST(PlayerTypesTest, TheSameSeedGivesTheSameTypesAndAnotherSeedOthers) {
  ServerParams p;
  EXPECT_EQ(DrawPlayerTypes(p, 7), DrawPlayerTypes(p, 7));
  EXPECT_NE(DrawPlayerTypes(p, 7)[1], DrawPlayerTypes(p, 8)[1]);
  // Pinned as first measured: type 1 of seed 1, from std::mt19937 and libstdc++'s
  // uniform_real_distribution (the generator rcssserver's HeteroPlayer uses). Not checked
  // against a real server's player_type lines (no recording has them); a standard library
  // whose distribution draws differently fails here.
  const PlayerType t = DrawPlayerTypes(p, 1)[1];
  EXPECT_DOUBLE_EQ(t.player_decay, 0.36265470261774935);
  EXPECT_DOUBLE_EQ(t.dash_power_rate, 0.0058490963257314729);
}

}  // namespace
}  // namespace mural::sim
