// The progress renderer (cli/progress.h) against hand-written output: the bars with their
// exact escape sequences at a fixed width, cut at narrow widths, the plain lines and their
// rate limit, the JSON lines, durations, phases with nothing to do, and the choice of mode
// from the terminal and the environment. Time is a ManualClock moved by the test.
#include "cli/progress.h"

#include <limits>
#include <map>
#include <string>

#include "base/clock.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"

namespace mural::cli {
namespace {

using experiment::JobState;
using experiment::Phase;
using mural::v1::Job;

void AddPhase(Job& j, Phase phase, int done, int total) {
  Job::PhaseProgress* p = j.add_progress();
  p->set_phase(phase);
  p->set_done(done);
  p->set_total(total);
}

void AddCount(Job& j, Phase phase, int opponents, int done, int total, int successes) {
  Job::CountProgress* c = j.add_counts();
  c->set_phase(phase);
  c->set_opponents(opponents);
  c->set_done(done);
  c->set_total(total);
  c->set_successes(successes);
}

// Givengo at scale 0.2 in application: training done (rates 0.82 and 0.61 with one and two
// opponents), retrieval at `retrieval` of 500 (40% success with one opponent), RL not begun.
Job Givengo(int retrieval) {
  Job j;
  j.set_id(3);
  j.set_name("givengo");
  j.set_plan("Givengo");
  j.set_scale(0.2);
  j.set_state(JobState::JOB_STATE_APPLICATION);
  j.set_active_workers(2);
  j.set_trials_per_second(812.4);
  j.set_eta_seconds(65);
  AddPhase(j, Phase::PHASE_TRAIN, 500, 500);
  AddPhase(j, Phase::PHASE_RETRIEVAL, retrieval, 500);
  AddPhase(j, Phase::PHASE_RL, 0, 1000);
  AddCount(j, Phase::PHASE_TRAIN, 1, 250, 250, 205);
  AddCount(j, Phase::PHASE_TRAIN, 2, 250, 250, 152);
  AddCount(j, Phase::PHASE_RETRIEVAL, 1, retrieval, 250, retrieval * 2 / 5);
  AddCount(j, Phase::PHASE_RETRIEVAL, 2, 0, 250, 0);
  return j;
}

ProgressOptions Bars(ManualClock* clock, int columns, bool unicode = false) {
  ProgressOptions o;
  o.mode = ProgressMode::kBars;
  o.columns = [columns] { return columns; };
  o.unicode = unicode;
  o.clock = clock;
  return o;
}

ProgressOptions Plain(ManualClock* clock) {
  ProgressOptions o;
  o.mode = ProgressMode::kLines;
  o.clock = clock;
  return o;
}

TEST(ProgressBarsTest, DrawsThenRedrawsInPlace) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 100));
  // 100 columns: the bar takes what is left of 99 (27 cells) after the fixed fields and
  // the rates of two opponent counts; done/total in the width of the largest total (1000).
  EXPECT_EQ(r.Update(Givengo(125)),
            "job 3 givengo (Givengo, scale 0.2): application; 2 workers, 812 trials/s, "
            "ETA 1m05s\033[K\n"
            "  train     [###########################]  500/500  100%                   done       "
            "1:0.82 2:0.61\033[K\n"
            "  retrieval [######.....................]  125/500   25%                              "
            "1:0.40\033[K\n"
            "  rl        [...........................]    0/1000   0%\033[K\n");
  // Ten seconds and 50 trials later: 5 trials/s, 325 to go. The cursor goes back up over the
  // four lines, and each is rewritten and erased to its end.
  clock.Advance(absl::Seconds(10));
  EXPECT_EQ(r.Update(Givengo(175)),
            "\033[4A"
            "job 3 givengo (Givengo, scale 0.2): application; 2 workers, 812 trials/s, "
            "ETA 1m05s\033[K\n"
            "  train     [###########################]  500/500  100%                   done       "
            "1:0.82 2:0.61\033[K\n"
            "  retrieval [#########..................]  175/500   35%       5 trials/s  ETA 1m05s  "
            "1:0.40\033[K\n"
            "  rl        [...........................]    0/1000   0%\033[K\n");
}

TEST(ProgressBarsTest, UnicodeBarsFillEighthsOfACell) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 50, /*unicode=*/true));
  Job j = Givengo(0);
  j.clear_progress();
  j.clear_counts();
  // 50 columns: 10 cells; 45/100 is 4 cells and 4 eighths.
  AddPhase(j, Phase::PHASE_TRAIN, 45, 100);
  EXPECT_EQ(r.Update(j),
            "job 3 givengo (Givengo, scale 0.2): application; \033[K\n"
            "  train     [████▌     ]  45/100  45%\033[K\n");
}

TEST(ProgressBarsTest, NarrowTerminalsCutLinesInsteadOfWrapping) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 40, /*unicode=*/true));
  // 40 columns: lines of at most 39 characters (a block is one), bars of 10 cells.
  EXPECT_EQ(r.Update(Givengo(125)),
            "job 3 givengo (Givengo, scale 0.2): app\033[K\n"
            "  train     [██████████]  500/500  100%\033[K\n"
            "  retrieval [██▌       ]  125/500   25%\033[K\n"
            "  rl        [          ]    0/1000   0%\033[K\n");
  EXPECT_EQ(CutToColumns("ab█▌cd", 3), "ab█");
  EXPECT_EQ(CutToColumns("ab", 3), "ab");
  EXPECT_EQ(CutToColumns("", 0), "");
}

TEST(ProgressBarsTest, TheBarTakesTenToThirtyCells) {
  ManualClock clock;
  ProgressRenderer wide(Bars(&clock, 200));
  EXPECT_NE(wide.Update(Givengo(125)).find("  train     [" + std::string(30, '#') + "]  500/500"),
            std::string::npos);
  ProgressRenderer narrow(Bars(&clock, 60));
  EXPECT_NE(narrow.Update(Givengo(125)).find("  train     [" + std::string(10, '#') + "]  500/500"),
            std::string::npos);
}

TEST(ProgressBarsTest, RedrawsAtMostTenTimesASecondButEveryChangeOfState) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 100));
  EXPECT_NE(r.Update(Givengo(125)), "");
  clock.Advance(absl::Milliseconds(50));
  EXPECT_EQ(r.Update(Givengo(126)), "");  // too soon
  clock.Advance(absl::Milliseconds(50));
  const std::string redrawn = r.Update(Givengo(127));
  EXPECT_EQ(redrawn.rfind("\033[4A", 0), 0u) << redrawn;
  EXPECT_NE(redrawn.find("127/500"), std::string::npos) << redrawn;
  Job done = Givengo(500);
  done.set_state(JobState::JOB_STATE_DONE);
  done.set_eta_seconds(0);
  EXPECT_NE(r.Update(done).find("givengo (Givengo, scale 0.2): done"), std::string::npos);
  EXPECT_EQ(r.Finish(), "");  // drawn already
}

TEST(ProgressBarsTest, FinishDrawsWhatTheLimitHeldBack) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 100));
  EXPECT_EQ(r.Finish(), "");  // nothing seen yet
  r.Update(Givengo(125));
  EXPECT_EQ(r.Update(Givengo(130)), "");
  const std::string last = r.Finish();
  EXPECT_EQ(last.rfind("\033[4A", 0), 0u) << last;
  EXPECT_NE(last.find("130/500"), std::string::npos) << last;
  EXPECT_EQ(r.Finish(), "");
}

TEST(ProgressBarsTest, FewerLinesEraseWhatIsBelow) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 100));
  r.Update(Givengo(125));
  Job j = Givengo(125);
  j.set_state(JobState::JOB_STATE_FAILED);
  j.set_reason("cancelled\n\033[2Jby hand");  // control bytes must not reach the terminal
  j.clear_progress();
  j.clear_counts();
  j.set_eta_seconds(0);
  EXPECT_EQ(r.Update(j),
            "\033[4A"
            "job 3 givengo (Givengo, scale 0.2): failed — cancelled??[2Jby hand; 2 workers, "
            "812 trials/s\033[K\n"
            "\033[J");
}

TEST(ProgressBarsTest, APhaseWithNothingToDoHasNoPercentNorEta) {
  ManualClock clock;
  ProgressRenderer r(Bars(&clock, 60));
  Job j;
  j.set_name("empty");
  j.set_plan("P");
  j.set_scale(1);
  j.set_state(JobState::JOB_STATE_TRAINING);
  AddPhase(j, Phase::PHASE_TRAIN, 0, 0);
  // A local run (id 0): no "job ID", no workers, nothing for the pace.
  EXPECT_EQ(r.Update(j),
            "empty (P, scale 1): training\033[K\n"
            "  train     [..........] 0/0    -\033[K\n");
  clock.Advance(absl::Seconds(5));
  EXPECT_EQ(r.Update(j),
            "\033[2Aempty (P, scale 1): training\033[K\n"
            "  train     [..........] 0/0    -\033[K\n");
}

TEST(ProgressLinesTest, APhaseLineAtMostEverySecondAndTheJobLineLast) {
  ManualClock clock;
  ProgressRenderer r(Plain(&clock));
  // The first sight: each phase that has trials done, then the job's line.
  EXPECT_EQ(r.Update(Givengo(125)),
            "train 500/500 100%, success 1:0.82 2:0.61\n"
            "retrieval 125/500 25%, success 1:0.40\n"
            "job 3 givengo (Givengo, scale 0.2): application; train 500/500; retrieval 125/500; "
            "rl 0/1000; 2 workers, 812 trials/s, ETA 1m05s; retrieval 1:0.40\n");
  clock.Advance(absl::Milliseconds(500));
  EXPECT_EQ(r.Update(Givengo(150)), "");  // within the second
  clock.Advance(absl::Milliseconds(500));
  // 30 trials in the second since it was first seen; 345 to go.
  EXPECT_EQ(r.Update(Givengo(155)),
            "retrieval 155/500 31%, 30 trials/s, ETA 12s, success 1:0.40\n");
  EXPECT_EQ(r.Update(Givengo(155)), "");  // no change
  clock.Advance(absl::Milliseconds(100));
  EXPECT_EQ(r.Update(Givengo(160)), "");
  // A phase's last line is never held back.
  clock.Advance(absl::Milliseconds(100));
  EXPECT_EQ(r.Update(Givengo(500)), "retrieval 500/500 100%, success 1:0.40\n");
  // The end: what is pending, then the job's line, last.
  Job done = Givengo(500);
  done.set_state(JobState::JOB_STATE_DONE);
  done.set_eta_seconds(0);
  done.mutable_progress(2)->set_done(3);
  EXPECT_EQ(r.Update(done),
            "rl 3/1000 0%\n"
            "job 3 givengo (Givengo, scale 0.2): done; train 500/500; retrieval 500/500; "
            "rl 3/1000; 2 workers, 812 trials/s; retrieval 1:0.40\n");
  EXPECT_EQ(r.Finish(), "");
}

TEST(ProgressLinesTest, FinishPrintsWhatTheLimitHeldBack) {
  ManualClock clock;
  ProgressRenderer r(Plain(&clock));
  r.Update(Givengo(125));
  clock.Advance(absl::Milliseconds(100));
  EXPECT_EQ(r.Update(Givengo(130)), "");
  EXPECT_EQ(r.Finish(), "retrieval 130/500 26%, 50 trials/s, ETA 7s, success 1:0.40\n");
  EXPECT_EQ(r.Finish(), "");
}

TEST(ProgressLinesTest, HaveNoEscapeCodes) {
  ManualClock clock;
  ProgressRenderer r(Plain(&clock));
  Job j = Givengo(125);
  j.set_reason("a\033[2Jb");
  std::string all = r.Update(j);
  for (int done = 130; done <= 500; done += 10) {
    clock.Advance(absl::Seconds(1));
    all += r.Update(Givengo(done));
  }
  all += r.Finish();
  EXPECT_EQ(all.find('\033'), std::string::npos) << all;
  EXPECT_NE(all.find("a?[2Jb"), std::string::npos) << all;
}

TEST(ProgressJsonTest, OneLineOfTheJobPerUpdate) {
  ManualClock clock;
  ProgressOptions o;
  o.mode = ProgressMode::kJson;
  o.clock = &clock;
  ProgressRenderer r(o);
  Job j;
  j.set_id(7);
  j.set_name("singlepass");
  j.set_plan("Singlepass");
  j.set_scale(0.01);
  j.set_state(JobState::JOB_STATE_TRAINING);
  AddPhase(j, Phase::PHASE_TRAIN, 10, 50);
  AddCount(j, Phase::PHASE_TRAIN, 1, 10, 10, 9);
  j.add_roles("A");
  j.add_opponent_counts(1);
  const std::string line = r.Update(j);
  // proto field names, zero values printed, 64-bit integers as strings, enums by name.
  EXPECT_EQ(line,
            "{\"id\":\"7\",\"name\":\"singlepass\",\"plan\":\"Singlepass\","
            "\"state\":\"JOB_STATE_TRAINING\",\"reason\":\"\",\"scale\":0.01,"
            "\"progress\":[{\"phase\":\"PHASE_TRAIN\",\"done\":10,\"total\":50}],"
            "\"roles\":[\"A\"],\"opponent_counts\":[1],"
            "\"counts\":[{\"phase\":\"PHASE_TRAIN\",\"opponents\":1,\"done\":10,\"total\":10,"
            "\"successes\":9,\"curve\":[]}],"
            "\"active_workers\":0,\"trials_per_second\":0,\"eta_seconds\":0,\"cases\":[],"
            "\"refine_round\":0,\"refine_rounds\":0,\"backend\":\"\"}\n");
  Job back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(line, &back).ok());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(back, j));
  // Every update, whatever the time, and nothing at the end.
  EXPECT_EQ(r.Update(j), line);
  EXPECT_EQ(r.Finish(), "");
}

TEST(FormatDurationTest, HoursMinutesSeconds) {
  EXPECT_EQ(FormatDuration(0), "0s");
  EXPECT_EQ(FormatDuration(12), "12s");
  EXPECT_EQ(FormatDuration(12.4), "12s");
  EXPECT_EQ(FormatDuration(59.6), "1m00s");
  EXPECT_EQ(FormatDuration(245), "4m05s");
  EXPECT_EQ(FormatDuration(3599), "59m59s");
  EXPECT_EQ(FormatDuration(3725), "1h02m");
  EXPECT_EQ(FormatDuration(3600 * 50 + 59), "50h00m");
  EXPECT_EQ(FormatDuration(-1), "--");
  EXPECT_EQ(FormatDuration(std::numeric_limits<double>::infinity()), "--");
  EXPECT_EQ(FormatDuration(std::numeric_limits<double>::quiet_NaN()), "--");
}

Getenv Env(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const char* name) -> const char* {
    auto it = vars.find(name);
    return it == vars.end() ? nullptr : it->second.c_str();
  };
}

TEST(ProgressModeTest, BarsOnlyOnATerminalThatTakesAnsiCodes) {
  EXPECT_EQ(ModeFor(true, false, Env({{"TERM", "xterm"}})), ProgressMode::kBars);
  EXPECT_EQ(ModeFor(false, false, Env({{"TERM", "xterm"}})), ProgressMode::kLines);
  EXPECT_EQ(ModeFor(true, true, Env({{"TERM", "xterm"}})), ProgressMode::kJson);
  EXPECT_EQ(ModeFor(false, true, Env({})), ProgressMode::kJson);
  EXPECT_EQ(ModeFor(true, false, Env({{"TERM", "xterm"}, {"NO_COLOR", "1"}})),
            ProgressMode::kLines);
  EXPECT_EQ(ModeFor(true, false, Env({{"TERM", "xterm"}, {"NO_COLOR", ""}})),
            ProgressMode::kBars);  // no-color.org: set and not empty
  EXPECT_EQ(ModeFor(true, false, Env({{"TERM", "dumb"}})), ProgressMode::kLines);
  EXPECT_EQ(ModeFor(true, false, Env({{"TERM", ""}})), ProgressMode::kLines);
  EXPECT_EQ(ModeFor(true, false, Env({})), ProgressMode::kLines);
}

TEST(ProgressModeTest, Utf8FromTheLocaleVariables) {
  EXPECT_TRUE(Utf8Locale(Env({{"LANG", "en_US.UTF-8"}})));
  EXPECT_TRUE(Utf8Locale(Env({{"LANG", "C"}, {"LC_CTYPE", "C.utf8"}})));
  EXPECT_FALSE(Utf8Locale(Env({{"LANG", "en_US.UTF-8"}, {"LC_ALL", "C"}})));  // LC_ALL wins
  EXPECT_TRUE(Utf8Locale(Env({{"LANG", "en_US.UTF-8"}, {"LC_ALL", ""}})));
  EXPECT_FALSE(Utf8Locale(Env({{"LANG", "en_US.ISO-8859-1"}})));
  EXPECT_FALSE(Utf8Locale(Env({})));
}

TEST(ProgressModeTest, ColumnsFromColumnsWhenNotATerminal) {
  EXPECT_EQ(TerminalColumns(-1, Env({{"COLUMNS", "132"}})), 132);
  EXPECT_EQ(TerminalColumns(-1, Env({{"COLUMNS", "wide"}})), 80);
  EXPECT_EQ(TerminalColumns(-1, Env({{"COLUMNS", "0"}})), 80);
  EXPECT_EQ(TerminalColumns(-1, Env({})), 80);
}

}  // namespace
}  // namespace mural::cli
