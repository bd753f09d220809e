// GameLogWriter: a scripted two-player scenario with a kick is logged, read back and
// compared with the world's state; the exact text of a show line is checked by hand.
#include "sim/game_log.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/time/civil_time.h"
#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/protocol/sexpr.h"
#include "tests/common/status_matchers.h"

namespace mural::sim {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using protocol::ParseSExpr;
using protocol::SExpr;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr int kCycles = 20;
constexpr int kKickCycle = 3;   // the left player kicks before this cycle's step
constexpr int kModeCycle = 13;  // the trainer changes the play mode before this step
constexpr int kCheckCycle = 6;  // the cycle compared value by value

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines = absl::StrSplit(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

struct Snapshot {
  int time = 0;
  BallState ball;
  std::vector<PlayerState> players;
};

// Two players, a kick, a dash every cycle, a neck turn, a view change and a play-mode
// change; one Append per cycle. Returns the world as it was at each appended cycle.
std::vector<Snapshot> RunScenario(const std::string& path) {
  std::vector<Snapshot> snapshots;
  ServerParams params;
  World world(params, /*seed=*/42);
  const int left = *world.Connect("Left", /*goalie=*/true, 15);
  const int right = *world.Connect("Right", /*goalie=*/false, 15);
  world.Trainer(MovePlayer("Left", 1, -0.5, 0, 0));
  world.Trainer(MovePlayer("Right", 1, 5, 15, 180));  // clear of the ball's path
  world.Trainer(MoveBall(0, 0));
  world.Trainer(ChangeMode("play_on"));

  absl::StatusOr<std::unique_ptr<GameLogWriter>> log = GameLogWriter::Open(path, params);
  EXPECT_THAT(log, IsOk());
  if (!log.ok()) return snapshots;
  for (int cycle = 1; cycle <= kCycles; ++cycle) {
    if (cycle == kKickCycle) {
      EXPECT_TRUE(world.Command(left, Kick(80, 10)).ok());
    }
    if (cycle == kKickCycle + 1) {
      EXPECT_TRUE(world.Command(left, TurnNeck(30)).ok());
    }
    if (cycle == kKickCycle + 2) {
      protocol::PlayerCommand view;
      view.kind = protocol::PlayerCommand::Kind::kChangeView;
      view.width = protocol::ViewWidth::kWide;
      EXPECT_TRUE(world.Command(left, view).ok());
    }
    if (cycle == kModeCycle) world.Trainer(ChangeMode("free_kick_r"));
    EXPECT_TRUE(world.Command(right, Dash(60)).ok());
    world.Step();
    EXPECT_TRUE((*log)->Append(world).ok());
    Snapshot s;
    s.time = world.time();
    s.ball = world.ball();
    for (size_t i = 0; i < world.num_players(); ++i) {
      s.players.push_back(world.player(static_cast<int>(i)));
    }
    snapshots.push_back(std::move(s));
  }
  EXPECT_TRUE((*log)->Close().ok());
  return snapshots;
}

// What a printed number may differ from the true value by: the writer's rounding `step`
// and the 6 significant digits of %g.
void ExpectPrinted(const SExpr& atom, double value, double step, const std::string& what) {
  ASSERT_TRUE(atom.is_atom()) << what;
  const std::optional<double> printed = atom.AsNumber();
  ASSERT_TRUE(printed.has_value()) << what << ": '" << atom.atom << "'";
  EXPECT_NEAR(*printed, value, step / 2 + std::fabs(value) * 5e-6 + 1e-12)
      << what << ": printed '" << atom.atom << "'";
}

class GameLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/mural_game_log_test.XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string dir_;
};

TEST_F(GameLogTest, HeaderAndParameterLines) {
  const std::string path = dir_ + "/game.rcg";
  RunScenario(path);
  const std::vector<std::string> lines = Lines(ReadAll(path));
  ASSERT_GE(lines.size(), 4u);
  EXPECT_EQ(lines[0], "ULG5");

  EXPECT_THAT(lines[1], StartsWith("(server_param ("));
  EXPECT_THAT(lines[1], HasSubstr("(ball_decay 0.94)"));
  EXPECT_THAT(lines[1], HasSubstr("(kickable_margin 0.7)"));
  EXPECT_THAT(lines[1], HasSubstr("(stamina_capacity 130600)"));
  absl::StatusOr<SExpr> server = ParseSExpr(lines[1]);
  ASSERT_THAT(server, IsOk());
  EXPECT_EQ(server->Head(), "server_param");
  // One (name value) per parameter of ours that is one of the server's, in its
  // (alphabetical) order; ours that are player-type fields are not there.
  std::vector<std::string> names, left_out;
  for (const std::string& name : ServerParams::Names()) {
    (IsRcssServerParam(name) ? names : left_out).push_back(name);
  }
  std::sort(names.begin(), names.end());
  EXPECT_THAT(left_out, ::testing::UnorderedElementsAre("effort_max", "max_observation_length",
                                                        "team_far_length", "team_too_far_length",
                                                        "unum_far_length", "unum_too_far_length"));
  ASSERT_EQ(server->list.size(), names.size() + 1);
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(server->list[i + 1].Head(), names[i]);
    EXPECT_EQ(server->list[i + 1].list.size(), 2u) << names[i];
  }

  // rcssserver 19's 29 player parameters, alphabetical; one player type (World has no
  // heterogeneous players), so no substitutions.
  EXPECT_EQ(lines[2],
            "(player_param (allow_mult_default_type 1)(catchable_area_l_stretch_max 1.3)"
            "(catchable_area_l_stretch_min 1)(dash_power_rate_delta_max 0)"
            "(dash_power_rate_delta_min 0)(effort_max_delta_factor -0.004)"
            "(effort_min_delta_factor -0.004)(extra_stamina_delta_max 50)"
            "(extra_stamina_delta_min 0)(foul_detect_probability_delta_factor 0)"
            "(inertia_moment_delta_factor 25)(kick_power_rate_delta_max 0)"
            "(kick_power_rate_delta_min 0)(kick_rand_delta_factor 1)"
            "(kickable_margin_delta_max 0.1)(kickable_margin_delta_min -0.1)"
            "(new_dash_power_rate_delta_max 0.0008)(new_dash_power_rate_delta_min -0.0012)"
            "(new_stamina_inc_max_delta_factor -6000)(player_decay_delta_max 0.1)"
            "(player_decay_delta_min -0.1)(player_size_delta_factor -100)"
            "(player_speed_max_delta_max 0)(player_speed_max_delta_min 0)(player_types 1)"
            "(pt_max 1)(random_seed 0)(stamina_inc_max_delta_factor 0)(subs_max 0))");
  // The default type's 30 fields in the server's order (v18's observation lengths ours).
  EXPECT_EQ(lines[3],
            "(player_type (id 0)(player_speed_max 1.05)(stamina_inc_max 45)(player_decay 0.4)"
            "(inertia_moment 5)(dash_power_rate 0.006)(player_size 0.3)(kickable_margin 0.7)"
            "(kick_rand 0.1)(extra_stamina 50)(effort_max 1)(effort_min 0.6)"
            "(kick_power_rate 0.027)(foul_detect_probability 0.5)(catchable_area_l_stretch 1)"
            "(unum_far_length 20)(unum_too_far_length 40)(team_far_length 40)"
            "(team_too_far_length 60)(player_max_observation_length 125.096)"
            "(ball_vel_far_length 20)(ball_vel_too_far_length 40)"
            "(ball_max_observation_length 125.096)(flag_chg_far_length 20)"
            "(flag_chg_too_far_length 40)(flag_max_observation_length 125.096)"
            "(dist_noise_rate 0.0125)(focus_dist_noise_rate 0.0125)"
            "(land_dist_noise_rate 0.00125)(land_focus_dist_noise_rate 0.00125))");
}

TEST_F(GameLogTest, OneShowLinePerCycleAndModeAndTeamLinesOnChange) {
  const std::string path = dir_ + "/game.rcg";
  RunScenario(path);
  const std::vector<std::string> lines = Lines(ReadAll(path));
  std::vector<int> show_times;
  std::vector<std::string> records;  // playmode and team lines
  for (size_t i = 4; i < lines.size(); ++i) {
    absl::StatusOr<SExpr> e = ParseSExpr(lines[i]);
    ASSERT_TRUE(e.ok()) << "line " << i + 1 << ": " << e.status();
    if (e->Head() == "show") {
      show_times.push_back(static_cast<int>(*e->list[1].AsNumber()));
    } else {
      records.push_back(lines[i]);
    }
  }
  std::vector<int> expected_times;
  for (int t = 1; t <= kCycles; ++t) expected_times.push_back(t);
  EXPECT_EQ(show_times, expected_times);
  EXPECT_EQ(records, (std::vector<std::string>{
                         "(playmode 1 play_on)",
                         "(team 1 Left Right 0 0)",
                         "(playmode 13 free_kick_r)",
                         // Closing writes the result (the stamp of Options' start: 1970).
                         "(msg 20 1 \"(result 197001010000 Left_0-vs-Right_0)\")",
                     }));
  // The records come before the show line of their cycle.
  EXPECT_EQ(lines[4], "(playmode 1 play_on)");
  EXPECT_EQ(lines[5], "(team 1 Left Right 0 0)");
  EXPECT_THAT(lines[6], StartsWith("(show 1 "));
}

TEST_F(GameLogTest, ShowValuesEqualTheWorldState) {
  const std::string path = dir_ + "/game.rcg";
  const std::vector<Snapshot> snapshots = RunScenario(path);
  ASSERT_EQ(snapshots.size(), static_cast<size_t>(kCycles));
  const Snapshot& s = snapshots[kCheckCycle - 1];
  ASSERT_EQ(s.time, kCheckCycle);
  // The kick happened: the ball moves and the kick was counted.
  ASSERT_GT(s.ball.vel.norm(), 0.1);
  ASSERT_EQ(s.players[0].kick_count, 1);

  std::string show_line;
  for (const std::string& line : Lines(ReadAll(path))) {
    if (absl::StartsWith(line, "(show " + std::to_string(kCheckCycle) + " ")) show_line = line;
  }
  ASSERT_FALSE(show_line.empty());
  absl::StatusOr<SExpr> show = ParseSExpr(show_line);
  ASSERT_THAT(show, IsOk());
  // (show T ((b) x y vx vy) and the 22 player slots: left 1..11, right 1..11)
  ASSERT_EQ(show->list.size(), 25u);

  const SExpr& ball = show->list[2];
  ASSERT_EQ(ball.list.size(), 5u);
  EXPECT_EQ(ball.list[0].Head(), "b");
  ExpectPrinted(ball.list[1], s.ball.pos.x(), 1e-4, "ball x");
  ExpectPrinted(ball.list[2], s.ball.pos.y(), 1e-4, "ball y");
  ExpectPrinted(ball.list[3], s.ball.vel.x(), 1e-4, "ball vx");
  ExpectPrinted(ball.list[4], s.ball.vel.y(), 1e-4, "ball vy");

  struct Expected {
    const char* side;
    const char* state;
    const PlayerState& p;
    const char* view_width;
  };
  const Expected expected[] = {
      {"l", "0x9", s.players[0], "180"},  // goalie, wide view since the cycle before
      {"r", "0x1", s.players[1], "90"},
  };
  for (int k = 0; k < 2; ++k) {
    const Expected& e = expected[k];
    const SExpr& p = show->list[3 + 11 * k];  // l 1, r 1
    const std::string who = std::string(e.side) + " 1";
    // ((side unum) type state x y vx vy body neck (v q w) (s ...) (c ...))
    ASSERT_EQ(p.list.size(), 12u) << who;
    ASSERT_EQ(p.list[0].list.size(), 2u) << who;
    EXPECT_EQ(p.list[0].list[0].atom, e.side);
    EXPECT_EQ(p.list[0].list[1].atom, "1");
    EXPECT_EQ(p.list[1].atom, "0") << who << " type";
    EXPECT_EQ(p.list[2].atom, e.state) << who << " state";
    ExpectPrinted(p.list[3], e.p.pos.x(), 1e-4, who + " x");
    ExpectPrinted(p.list[4], e.p.pos.y(), 1e-4, who + " y");
    ExpectPrinted(p.list[5], e.p.vel.x(), 1e-4, who + " vx");
    ExpectPrinted(p.list[6], e.p.vel.y(), 1e-4, who + " vy");
    ExpectPrinted(p.list[7], Rad2Deg(e.p.body), 1e-3, who + " body");
    ExpectPrinted(p.list[8], Rad2Deg(e.p.neck), 1e-3, who + " neck");

    const SExpr& view = p.list[9];
    ASSERT_EQ(view.list.size(), 3u) << who;
    EXPECT_EQ(view.Head(), "v");
    EXPECT_EQ(view.list[1].atom, "h");
    EXPECT_EQ(view.list[2].atom, e.view_width) << who;

    const SExpr& stamina = p.list[10];
    ASSERT_EQ(stamina.list.size(), 5u) << who;
    EXPECT_EQ(stamina.Head(), "s");
    ExpectPrinted(stamina.list[1], e.p.stamina, 0, who + " stamina");
    ExpectPrinted(stamina.list[2], e.p.effort, 0, who + " effort");
    ExpectPrinted(stamina.list[3], e.p.recovery, 0, who + " recovery");
    ExpectPrinted(stamina.list[4], e.p.capacity, 0, who + " capacity");

    const SExpr& counts = p.list[11];
    ASSERT_EQ(counts.list.size(), 12u) << who;
    EXPECT_EQ(counts.Head(), "c");
    const int want[] = {e.p.kick_count,
                        e.p.dash_count,
                        e.p.turn_count,
                        e.p.catch_count,
                        e.p.move_count,
                        e.p.turn_neck_count,
                        e.p.change_view_count,
                        e.p.say_count,
                        0,
                        0,
                        0};
    for (int c = 0; c < 11; ++c) {
      EXPECT_EQ(counts.list[1 + c].atom, std::to_string(want[c])) << who << " count " << c;
    }
  }
  // The scenario's commands show in the counters.
  EXPECT_EQ(s.players[0].turn_neck_count, 1);
  EXPECT_EQ(s.players[0].change_view_count, 1);
  EXPECT_EQ(s.players[1].dash_count, kCheckCycle);
}

TEST_F(GameLogTest, TwoRunsGiveTheSameBytes) {
  RunScenario(dir_ + "/a.rcg");
  RunScenario(dir_ + "/b.rcg");
  const std::string a = ReadAll(dir_ + "/a.rcg"), b = ReadAll(dir_ + "/b.rcg");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
}

// rcssserver's player_param random_seed is an int: our 64-bit seed is written mod 2^31, as
// a --soccer-server line's {int_seed} gives rcssserver (it printed the uint64 whole).
TEST(GameLogFormatTest, PlayerParamsRandomSeedIsAnInt) {
  EXPECT_THAT(FormatPlayerParamLine(10512445236536621704ULL),
              ::testing::HasSubstr("(random_seed 1283668616)"));
  EXPECT_THAT(FormatPlayerParamLine(5), ::testing::HasSubstr("(random_seed 5)"));
}

TEST(GameLogFormatTest, ShowLineTextOfAFreshWorld) {
  ServerParams params;
  World world(params, 1);
  ASSERT_TRUE(world.Connect("Solo", /*goalie=*/false, 15).ok());
  // Connect parks the player off the pitch at (-3, -37) with full stamina; the 21 slots no
  // client holds are the server's disabled players: state 0, at (-+3 unum, -37).
  std::string want =
      "(show 0 ((b) 0 0 0 0) ((l 1) 0 0x1 -3 -37 0 0 0 0 (v h 90) "
      "(s 8000 1 1 130600) (c 0 0 0 0 0 0 0 0 0 0 0))";
  for (const char* side : {"l", "r"}) {
    for (int unum = side[0] == 'l' ? 2 : 1; unum <= 11; ++unum) {
      absl::StrAppend(&want, " ((", side, " ", unum, ") 0 0 ",
                      side[0] == 'l' ? -3 * unum : 3 * unum,
                      " -37 0 0 0 0 (v h 90) (s 8000 1 1 130600) (c 0 0 0 0 0 0 0 0 0 0 0))");
    }
  }
  EXPECT_EQ(FormatShowLine(world), want + ")");
}

// The server logs nothing before kick-off and time_over once; a goal brings a team line
// with the score, and the result line at the end carries it.
TEST_F(GameLogTest, LoggedFromKickOffWithTheScoreAndTheResult) {
  ServerParams params;
  World::Options referee;
  referee.referee = true;
  World world(params, 7, referee);
  ASSERT_TRUE(world.Connect("Left", false, 15).ok());
  ASSERT_TRUE(world.Connect("Right", false, 15).ok());
  const std::string path = dir_ + "/goal.rcg";
  absl::StatusOr<std::unique_ptr<GameLogWriter>> log = GameLogWriter::Open(
      path, params,
      {.random_seed = 9,
       .start = absl::FromCivil(absl::CivilMinute(2026, 12, 17, 10, 30), absl::UTCTimeZone())});
  ASSERT_THAT(log, IsOk());
  for (int i = 0; i < 3; ++i) {  // before kick-off: nothing
    world.Step();
    ASSERT_THAT((*log)->Append(world), IsOk());
  }
  world.Trainer(ChangeMode("play_on"));
  world.Trainer(MoveBall(48, 0, 2, 0));  // into the right goal: the left team scores
  for (int i = 0; i < 4; ++i) {
    world.Step();
    ASSERT_THAT((*log)->Append(world), IsOk());
  }
  ASSERT_EQ(world.score_left(), 1);
  world.Trainer(ChangeMode("time_over"));
  for (int i = 0; i < 3; ++i) {
    world.Step();
    ASSERT_THAT((*log)->Append(world), IsOk());
  }
  ASSERT_THAT((*log)->Close(), IsOk());
  std::vector<std::string> records;
  int shows = 0;
  for (const std::string& line : Lines(ReadAll(path))) {
    if (absl::StartsWith(line, "(show ")) {
      ++shows;
    } else if (!absl::StartsWith(line, "(server_param") && !absl::StartsWith(line, "(player_")) {
      records.push_back(line);
    }
  }
  EXPECT_EQ(shows, 5);  // the 4 cycles of play and time_over once
  ASSERT_GE(records.size(), 5u);
  EXPECT_EQ(records[0], "ULG5");
  EXPECT_EQ(records[1], "(playmode 1 play_on)");  // the clock stood at 0 before kick-off
  EXPECT_EQ(records[2], "(team 1 Left Right 0 0)");
  EXPECT_THAT(records,
              ::testing::Contains(::testing::MatchesRegex(R"(\(team [0-9]+ Left Right 1 0\))")));
  EXPECT_EQ(records.back(), "(msg 4 1 \"(result 202612171030 Left_1-vs-Right_0)\")");
}

TEST(GameLogFormatTest, ShowLineOrdersLeftThenRightByNumberAndRounds) {
  ServerParams params;
  World world(params, 1);
  ASSERT_TRUE(world.Connect("A", false, 15).ok());
  ASSERT_TRUE(world.Connect("B", true, 15).ok());
  ASSERT_TRUE(world.Connect("A", false, 15).ok());
  world.Trainer(MoveBall(1.234567, -2.000049, 0.1, -0.00004));
  world.Trainer(MovePlayer("A", 2, 10.123456, 20, 45));
  const std::string line = FormatShowLine(world);
  EXPECT_THAT(line, StartsWith("(show 0 ((b) 1.2346 -2 0.1 -0) ((l 1) 0 0x1 "));
  const size_t l1 = line.find("((l 1)"), l2 = line.find("((l 2)"), r1 = line.find("((r 1)");
  ASSERT_NE(l1, std::string::npos);
  ASSERT_NE(l2, std::string::npos);
  ASSERT_NE(r1, std::string::npos);
  EXPECT_LT(l1, l2);
  EXPECT_LT(l2, r1);
  EXPECT_THAT(line, HasSubstr("((l 2) 0 0x1 10.1235 20 0 0 45 0 (v h 90)"));
  EXPECT_THAT(line, HasSubstr("((r 1) 0 0x9 "));
}

TEST(GameLogFormatTest, StateFlagsOfCollisions) {
  ServerParams params;
  World world(params, 1);
  ASSERT_TRUE(world.Connect("A", false, 15).ok());
  ASSERT_TRUE(world.Connect("A", false, 15).ok());
  world.Trainer(MovePlayer("A", 1, 10, 10));
  world.Trainer(MovePlayer("A", 2, 10.2, 10));  // overlaps A 1: pushed apart, both flagged
  ASSERT_TRUE(world.player(0).collided_player);
  const std::string line = FormatShowLine(world);
  EXPECT_THAT(line, HasSubstr("((l 1) 0 0x801 "));
  EXPECT_THAT(line, HasSubstr("((l 2) 0 0x801 "));
}

TEST(GameLogFormatTest, RecordLines) {
  EXPECT_EQ(FormatPlayModeLine(0, PlayMode::kBeforeKickOff), "(playmode 0 before_kick_off)");
  EXPECT_EQ(FormatTeamLine(7, "Left", "", 1, 0), "(team 7 Left null 1 0)");
}

TEST_F(GameLogTest, Errors) {
  ServerParams params;
  EXPECT_THAT(GameLogWriter::Open(dir_ + "/no/such/dir/game.rcg", params),
              StatusIs(absl::StatusCode::kNotFound,
                       StartsWith("cannot create game log '" + dir_ + "/no/such/dir/game.rcg': ")));
  EXPECT_THAT(GameLogWriter::Open(dir_, params),  // a directory (EISDIR)
              StatusIs(absl::StatusCode::kFailedPrecondition,
                       "cannot create game log '" + dir_ + "': Is a directory"));

  absl::StatusOr<std::unique_ptr<GameLogWriter>> log =
      GameLogWriter::Open(dir_ + "/game.rcg", params);
  ASSERT_THAT(log, IsOk());
  World world(params, 1);
  world.Trainer(ChangeMode("play_on"));  // before kick-off nothing is logged
  EXPECT_TRUE((*log)->Append(world).ok());
  EXPECT_EQ((*log)->shows_written(), 1);
  EXPECT_TRUE((*log)->Close().ok());
  EXPECT_TRUE((*log)->Close().ok());
  EXPECT_THAT((*log)->Append(world), StatusIs(absl::StatusCode::kFailedPrecondition,
                                              "game log '" + dir_ + "/game.rcg' is closed"));

  // No players, no team line: header, params, playmode, show, result.
  const std::vector<std::string> lines = Lines(ReadAll(dir_ + "/game.rcg"));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[4], "(playmode 0 play_on)");
  EXPECT_THAT(lines[5], StartsWith("(show 0 ((b) 0 0 0 0) ((l 1) 0 0 -3 -37 "));
  EXPECT_EQ(lines[6], "(msg 0 1 \"(result 197001010000 null-vs-null)\")");
}

}  // namespace
}  // namespace mural::sim
