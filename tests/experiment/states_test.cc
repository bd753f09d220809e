#include "experiment/states.h"

#include <set>
#include <string>

#include "gtest/gtest.h"

namespace mural::experiment {
namespace {

TEST(StatesTest, EveryPhaseHasOneNameThatReadsBack) {
  std::set<std::string> names;
  for (const Phase p : kPhases) {
    names.insert(PhaseName(p));
    EXPECT_EQ(ParsePhaseName(PhaseName(p)), p) << PhaseName(p);
  }
  EXPECT_EQ(names, (std::set<std::string>{"train", "retrieval", "search", "rl"}));
  EXPECT_STREQ(PhaseName(Phase::PHASE_UNSPECIFIED), "unspecified");
  EXPECT_FALSE(ParsePhaseName("unspecified").has_value());
  EXPECT_FALSE(ParsePhaseName("PHASE_TRAIN").has_value());  // the proto's name is for code
  EXPECT_FALSE(ParsePhaseName("").has_value());
}

TEST(StatesTest, ExactlyDoneFailedAndCancelledAreTerminal) {
  std::set<std::string> terminal, all;
  for (int v = v1::JobState_MIN; v <= v1::JobState_MAX; ++v) {
    if (!v1::JobState_IsValid(v) || v == JobState::JOB_STATE_UNSPECIFIED) continue;
    const JobState s = static_cast<JobState>(v);
    all.insert(JobStateName(s));
    EXPECT_EQ(ParseJobStateName(JobStateName(s)), s) << JobStateName(s);
    if (IsTerminal(s)) terminal.insert(JobStateName(s));
  }
  EXPECT_EQ(all, (std::set<std::string>{"submitted", "training", "merging", "application", "done",
                                        "failed", "cancelled"}));
  EXPECT_EQ(terminal, (std::set<std::string>{"done", "failed", "cancelled"}));
  EXPECT_FALSE(IsTerminal(JobState::JOB_STATE_UNSPECIFIED));
  EXPECT_FALSE(ParseJobStateName("finished").has_value());
}

}  // namespace
}  // namespace mural::experiment
