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

// A report's scenario names and totals, each scenario expected to match.
struct Totals {
  std::vector<std::string> names;
  int cycles = 0, looks = 0, sense_bodies = 0, sees = 0;
};
Totals ExpectAllMatch(const TraceReport& report) {
  Totals t;
  for (const ScenarioResult& s : report.scenarios) {
    t.names.push_back(s.name);
    EXPECT_TRUE(s.ok) << s.name << ": " << s.first_difference;
    EXPECT_EQ(s.see_timing_errors, 0) << s.name;
    t.cycles += s.cycles;
    t.looks += s.looks;
    t.sense_bodies += s.sense_bodies;
    t.sees += s.sees;
  }
  EXPECT_TRUE(report.ok());
  return t;
}

TEST(TraceReplayTest, TheSimulatorReproducesTheRealServer) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  absl::StatusOr<TraceReport> report = ReplayTraceFile(mural::testing::kReferenceTracePath);
  ASSERT_THAT(report, IsOk());
  const Totals t = ExpectAllMatch(*report);
  EXPECT_THAT(t.names,
              ElementsAre("dash100", "dash50", "dash_side90", "turn_inertia",
                          "kick_d0.5_a0_p100_k0", "kick_d0.5_a0_p60_k30", "kick_d0.7_a0_p100_k0",
                          "kick_d0.7_a0_p60_k30", "kick_d0.9_a0_p100_k0", "kick_d0.9_a0_p60_k30",
                          "stamina", "see_0", "see_1", "see_2"));
  // Counted in the file: 272 "cycle" lines; 286 looks (one per cycle plus one before each
  // scenario's first cycle); a sense_body every cycle; 179 sees.
  EXPECT_EQ(t.cycles, 272);
  EXPECT_EQ(t.looks, 286);
  EXPECT_EQ(t.sense_bodies, 272);
  EXPECT_EQ(t.sees, 179);
  EXPECT_NE(report->visual_phase, "none agrees");
}

constexpr char kSecondTracePath[] = "tests/sim/testdata/traces-v15-noise-off-2.txt";

// The two recordings are excerpts of one server session (looks at 2-154 and 264-408 in the
// first, 156-262 and 410-424 in the second). Replayed as one timeline, every look,
// sense_body and see of all 24 scenarios is the server's. Each part fails without one fact:
// * kick_moving_ball's "-0 -0": the server adds a zero acceleration, which turns a collided
//   standing player's velocity of -0 back into 0 the cycle after;
// * see_3's neck of -30 at its first look: see_2 (in the first file) turned it there, and
//   the trainer's move leaves necks alone;
// * see_4's "(see 419" after p0's (done) for 419: one visual tick of each cycle falls
//   after the think (and the second file's sees are only all in the right cycles under the
//   phase the whole session agrees on).
TEST(TraceReplayTest, BothRecordingsReplayAsOneSessionAndAll24ScenariosMatch) {
  absl::StatusOr<TraceReport> report =
      ReplayTraceFiles({mural::testing::kReferenceTracePath, kSecondTracePath});
  ASSERT_THAT(report, IsOk());
  const Totals t = ExpectAllMatch(*report);
  // In time order: the first file's kicks, the second file's, then stamina and the views.
  EXPECT_THAT(
      t.names,
      ElementsAre("dash100", "dash50", "dash_side90", "turn_inertia", "kick_d0.5_a0_p100_k0",
                  "kick_d0.5_a0_p60_k30", "kick_d0.7_a0_p100_k0", "kick_d0.7_a0_p60_k30",
                  "kick_d0.9_a0_p100_k0", "kick_d0.9_a0_p60_k30", "kick_d0.6_a45_p100_k0",
                  "kick_d0.6_a45_p60_k30", "kick_d0.6_a90_p100_k0", "kick_d0.6_a90_p60_k30",
                  "kick_d0.8_a-60_p100_k0", "kick_d0.8_a-60_p60_k30", "kick_moving_ball",
                  "collision_ball", "stamina", "see_0", "see_1", "see_2", "see_3", "see_4"));
  // Counted in the files (grep -c): 272 + 104 "cycle" lines, 179 + 73 "p0 (see" lines.
  EXPECT_EQ(t.cycles, 272 + 104);
  EXPECT_EQ(t.sees, 179 + 73);
  EXPECT_EQ(report->visual_phase,
            absl::StrCat(mural::testing::kReferenceTracePath, ": window 2, counter 0; ",
                         kSecondTracePath, ": window 2, counter 0"));
}

// Alone, the second file lacks the cycles between collision_ball (262) and see_3 (410),
// in which the first file's see_2 turned p0's neck to -30: exactly see_3 and see_4 differ,
// at their first look, by that neck.
TEST(TraceReplayTest, TheSecondRecordingAloneLacksTheNeckItsSessionTurned) {
  absl::StatusOr<TraceReport> report = ReplayTraceFile(kSecondTracePath);
  ASSERT_THAT(report, IsOk());
  std::vector<std::string> differing;
  for (const ScenarioResult& s : report->scenarios) {
    if (s.ok) continue;
    differing.push_back(s.name);
    EXPECT_THAT(s.first_difference, StartsWith("setup look"));
    // Ours has the neck at 0 where the server's is at -30 (the look's last number).
    EXPECT_THAT(s.first_difference, HasSubstr(" 0) ((p \"Ref\" 2)")) << s.name;
    EXPECT_THAT(s.first_difference, HasSubstr(" -30) ((p \"Ref\" 2)")) << s.name;
  }
  EXPECT_THAT(differing, ElementsAre("see_3", "see_4"));
}

TEST(TraceReplayTest, RecordingsThatOverlapInTimeAreNotOneSession) {
  std::string text;
  ASSERT_TRUE(ReadTrace(&text));
  EXPECT_THAT(ReplayTraceTexts({{"a.txt", text}, {"b.txt", text}}),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       HasSubstr("b.txt: scenario dash100 (from time 0) overlaps a.txt: dash100 "
                                 "(until time 27): the files are not excerpts of one server "
                                 "session")));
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
