// Replaying the real Soccer Server's recorded traces (sim/trace.h) on our simulator.
//
// The trace is the repository's copy of the reference recording,
// tests/sim/testdata/traces-v15-noise-off.txt, relative to the source directory (ctest
// runs the tests there).
#include "sim/trace.h"

#include <fstream>
#include <sstream>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"
#include "tests/sim/reference_trace.h"

namespace mural::sim {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

::testing::AssertionResult ReadTrace(std::string* text) {
  return mural::testing::ReadReferenceTrace(text);
}

// Replaces the single occurrence of `from` in `text` by `to`; fails if not exactly one.
::testing::AssertionResult ReplaceOnce(std::string* text, const std::string& from,
                                       const std::string& to) {
  const size_t at = text->find(from);
  if (at == std::string::npos) return ::testing::AssertionFailure() << "not found: " << from;
  if (text->find(from, at + 1) != std::string::npos) {
    return ::testing::AssertionFailure() << "not unique: " << from;
  }
  text->replace(at, from.size(), to);
  return ::testing::AssertionSuccess();
}

TEST(TraceReplayTest, TheSimulatorReproducesTheRealServer) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  absl::StatusOr<TraceReport> report = ReplayTraceFile(mural::testing::kReferenceTracePath);
  ASSERT_THAT(report, IsOk());
  std::vector<std::string> names;
  int cycles = 0, looks = 0, sense_bodies = 0, sees = 0;
  for (const ScenarioResult& s : report->scenarios) {
    names.push_back(s.name);
    EXPECT_TRUE(s.ok) << s.name << ": " << s.first_difference;
    EXPECT_EQ(s.see_timing_errors, 0) << s.name;
    cycles += s.cycles;
    looks += s.looks;
    sense_bodies += s.sense_bodies;
    sees += s.sees;
  }
  EXPECT_TRUE(report->ok());
  EXPECT_THAT(
      names, ElementsAre("dash100", "dash50", "dash_side90", "turn_inertia", "kick_d0.5_a0_p100_k0",
                         "kick_d0.5_a0_p60_k30", "kick_d0.7_a0_p100_k0", "kick_d0.7_a0_p60_k30",
                         "kick_d0.9_a0_p100_k0", "kick_d0.9_a0_p60_k30", "stamina", "see_0",
                         "see_1", "see_2"));
  // Counted in the file: 272 "cycle" lines; 286 looks (one per cycle plus one before each
  // scenario's first cycle); a sense_body every cycle; 179 sees.
  EXPECT_EQ(cycles, 272);
  EXPECT_EQ(looks, 286);
  EXPECT_EQ(sense_bodies, 272);
  EXPECT_EQ(sees, 179);
  EXPECT_NE(report->visual_phase, "none agrees");
}

// The second recording (one server session, state carried from scenario to scenario). A
// player standing with its back to +x sees and feels directions of exactly -180, as
// rcssserver's normalize_angle keeps -pi (collision_ball: its speed "0 -180", the ball and
// the centre flag at -180). Still different: kick_moving_ball (a velocity's sign of zero)
// and see_3 and see_4 (state from cycles the file does not record).
TEST(TraceReplayTest, TheSecondRecordingMatchesItsKicksAndTheBallCollision) {
  absl::StatusOr<TraceReport> report =
      ReplayTraceFile("tests/sim/testdata/traces-v15-noise-off-2.txt");
  ASSERT_THAT(report, IsOk());
  std::vector<std::string> matching;
  for (const ScenarioResult& s : report->scenarios) {
    if (s.ok) matching.push_back(s.name);
  }
  EXPECT_THAT(matching,
              ElementsAre("kick_d0.6_a45_p100_k0", "kick_d0.6_a45_p60_k30", "kick_d0.6_a90_p100_k0",
                          "kick_d0.6_a90_p60_k30", "kick_d0.8_a-60_p100_k0",
                          "kick_d0.8_a-60_p60_k30", "collision_ball"));
}

TEST(TraceReplayTest, ReplayTraceOnTheTextAgreesWithTheFile) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  absl::StatusOr<TraceReport> report = ReplayTrace(text);
  ASSERT_THAT(report, IsOk());
  EXPECT_TRUE(report->ok());
  EXPECT_EQ(report->scenarios.size(), 14u);
}

TEST(TraceReplayTest, ADoctoredLookIsCaughtAtItsCycle) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  // dash100, "cycle 2 cmds (dash 100)" is followed by the look at time 5 with p0 at
  // x = -7.624 (= -10 + 0.6 + 0.84 + 0.936). Make it -7.625.
  // (The same position recurs in turn_inertia, hence the time in the pattern.)
  ASSERT_TRUE(ReplaceOnce(
      &text, "(ok look 5 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 30 30 0 0) ((p \"Ref\" 1) -7.624 0",
      "(ok look 5 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 30 30 0 0) ((p \"Ref\" 1) -7.625 0"));
  absl::StatusOr<TraceReport> report = ReplayTrace(text);
  ASSERT_THAT(report, IsOk());
  EXPECT_FALSE(report->ok());
  ASSERT_EQ(report->scenarios.size(), 14u);
  const ScenarioResult& dash100 = report->scenarios[0];
  EXPECT_EQ(dash100.name, "dash100");
  EXPECT_FALSE(dash100.ok);
  EXPECT_THAT(dash100.first_difference, StartsWith("cycle 2 look"));
  EXPECT_THAT(dash100.first_difference, HasSubstr("-7.625"));  // the doctored server value
  EXPECT_THAT(dash100.first_difference, HasSubstr("-7.624"));  // ours
  // Only that scenario differs.
  for (size_t i = 1; i < report->scenarios.size(); ++i) {
    EXPECT_TRUE(report->scenarios[i].ok)
        << report->scenarios[i].name << ": " << report->scenarios[i].first_difference;
  }
}

TEST(TraceReplayTest, ADoctoredSeeIsCaughtAtItsCycle) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  // dash100, cycle 0: `(see 3 ((f c) 9.4 0 -0.188 0) ...` -> 9.5.
  ASSERT_TRUE(ReplaceOnce(&text, "(see 3 ((f c) 9.4 0 -0.188 0)", "(see 3 ((f c) 9.5 0 -0.188 0)"));
  absl::StatusOr<TraceReport> report = ReplayTrace(text);
  ASSERT_THAT(report, IsOk());
  EXPECT_FALSE(report->ok());
  EXPECT_FALSE(report->scenarios[0].ok);
  EXPECT_THAT(report->scenarios[0].first_difference, StartsWith("cycle 0 see"));
}

TEST(TraceReplayTest, ADoctoredSenseBodyIsCaughtAtItsCycle) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  // dash100, cycle 1: stamina 7890 (= 7945 - 100 + 45) -> 7891.
  ASSERT_TRUE(ReplaceOnce(&text, "(sense_body 4 (view_mode high normal) (stamina 7890 1 130510)",
                          "(sense_body 4 (view_mode high normal) (stamina 7891 1 130510)"));
  absl::StatusOr<TraceReport> report = ReplayTrace(text);
  ASSERT_THAT(report, IsOk());
  EXPECT_FALSE(report->scenarios[0].ok);
  EXPECT_THAT(report->scenarios[0].first_difference, StartsWith("cycle 1 sense_body"));
}

TEST(TraceReplayTest, MissingFileIsNotFound) {
  EXPECT_THAT(ReplayTraceFile("no/such/trace.txt"),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr("no/such/trace.txt")));
}

// A directory used to read as an empty trace ("no scenarios"); now it is named for what
// it is, like a device.
TEST(TraceReplayTest, DirectoriesAndDevicesAreRefused) {
  const std::string dir = ::testing::TempDir();
  EXPECT_THAT(ReplayTraceFile(dir),
              StatusIs(absl::StatusCode::kFailedPrecondition, dir + ": is a directory"));
  EXPECT_THAT(ReplayTraceFile("/dev/zero"),
              StatusIs(absl::StatusCode::kFailedPrecondition, "/dev/zero: not a regular file"));
}

TEST(TraceReplayTest, MalformedTraceIsAnError) {
  EXPECT_THAT(ReplayTrace(""), StatusIs(absl::StatusCode::kInvalidArgument, "trace: no scenarios"));
  EXPECT_THAT(ReplayTrace("look (ok look 1)\n"),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       "trace:1: text before the first '### scenario'"));
  EXPECT_THAT(
      ReplayTrace("### scenario x\nsomething else\n"),
      StatusIs(absl::StatusCode::kInvalidArgument, "trace:2: unrecognized line 'something else'"));
}

}  // namespace
}  // namespace mural::sim
