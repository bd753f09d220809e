// A local run as a Job (cli/local_job.h): the phases and opponent counts of the spec with
// RunExperiment's totals, trials and successes counted as results arrive, the pace on the
// injected clock, and the states a run goes through.
#include "cli/local_job.h"

#include <vector>

#include "base/clock.h"
#include "experiment/states.h"
#include "gtest/gtest.h"

namespace mural::cli {
namespace {

using experiment::JobState;
using experiment::Phase;
using mural::v1::Job;

// Singlepass at scale 0.01: per opponent count 10 training, 10 test and 20 RL trials.
experiment::Experiment Singlepass() {
  absl::StatusOr<experiment::Experiment> e =
      experiment::LoadExperiment("plans/experiments/singlepass.textpb");
  EXPECT_TRUE(e.ok()) << e.status();
  return experiment::Scaled(*std::move(e), 0.01).value();
}

void Finish(LocalJob& job, Phase phase, int opponents, int index, bool success, int round = 0) {
  experiment::TrialRequest q;
  q.phase = phase;
  q.opponents = opponents;
  q.index = index;
  q.round = round;
  experiment::TrialResult r;
  r.success = success;
  job.TrialDone(q, r);
}

const Job::CountProgress& CountOf(const Job& j, Phase phase, int opponents) {
  for (const Job::CountProgress& c : j.counts()) {
    if (c.phase() == phase && c.opponents() == opponents) return c;
  }
  static const Job::CountProgress* none = new Job::CountProgress;
  ADD_FAILURE() << experiment::PhaseName(phase) << " " << opponents << ": not listed";
  return *none;
}

TEST(LocalJobTest, StartsTrainingWithEveryPhaseAndCountListed) {
  ManualClock clock;
  std::vector<Job> seen;
  LocalJob job(Singlepass(), &clock, [&](const Job& j) { seen.push_back(j); });
  ASSERT_EQ(seen.size(), 1u);
  const Job& j = seen[0];
  EXPECT_EQ(j.id(), 0);
  EXPECT_EQ(j.name(), "singlepass");
  EXPECT_EQ(j.plan(), "Singlepass");
  EXPECT_EQ(j.scale(), 0.01);
  EXPECT_EQ(j.state(), JobState::JOB_STATE_TRAINING);
  EXPECT_EQ(std::vector<std::string>(j.roles().begin(), j.roles().end()),
            (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(j.opponent_counts_size(), 5);
  ASSERT_EQ(j.progress_size(), 4);
  const std::vector<std::pair<Phase, int>> totals = {{Phase::PHASE_TRAIN, 50},
                                                     {Phase::PHASE_RETRIEVAL, 50},
                                                     {Phase::PHASE_SEARCH, 50},
                                                     {Phase::PHASE_RL, 100}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(j.progress(i).phase(), totals[i].first);
    EXPECT_EQ(j.progress(i).total(), totals[i].second);
    EXPECT_EQ(j.progress(i).done(), 0);
  }
  ASSERT_EQ(j.counts_size(), 20);
  EXPECT_EQ(CountOf(j, Phase::PHASE_RL, 3).total(), 20);
  EXPECT_EQ(CountOf(j, Phase::PHASE_SEARCH, 5).total(), 10);
  EXPECT_EQ(j.trials_per_second(), 0);
  EXPECT_EQ(j.eta_seconds(), 0);
}

TEST(LocalJobTest, CountsTrialsAndSuccessesAndThePace) {
  ManualClock clock;
  std::vector<Job> seen;
  LocalJob job(Singlepass(), &clock, [&](const Job& j) { seen.push_back(j); });
  clock.Advance(absl::Seconds(2));
  Finish(job, Phase::PHASE_TRAIN, 3, 0, true);
  Finish(job, Phase::PHASE_TRAIN, 3, 1, false);
  ASSERT_EQ(seen.size(), 3u);
  const Job& j = seen.back();
  EXPECT_EQ(j.progress(0).done(), 2);
  EXPECT_EQ(CountOf(j, Phase::PHASE_TRAIN, 3).done(), 2);
  EXPECT_EQ(CountOf(j, Phase::PHASE_TRAIN, 3).successes(), 1);
  EXPECT_EQ(CountOf(j, Phase::PHASE_TRAIN, 1).done(), 0);
  EXPECT_DOUBLE_EQ(j.trials_per_second(), 1.0);  // 2 trials in 2 s
  EXPECT_DOUBLE_EQ(j.eta_seconds(), 248.0);      // 250 trials in all
  // A trial of no listed count (not the spec's) changes nothing.
  Finish(job, Phase::PHASE_TRAIN, 9, 0, true);
  EXPECT_EQ(seen.size(), 3u);
}

TEST(LocalJobTest, TrainingMergingApplicationDone) {
  ManualClock clock;
  std::vector<JobState> states;
  LocalJob job(Singlepass(), &clock, [&](const Job& j) {
    if (states.empty() || states.back() != j.state()) states.push_back(j.state());
  });
  for (int k = 1; k <= 5; ++k) {
    for (int i = 0; i < 10; ++i) Finish(job, Phase::PHASE_TRAIN, k, i, true);
  }
  EXPECT_EQ(states.back(), JobState::JOB_STATE_MERGING);
  job.Merged();
  Finish(job, Phase::PHASE_RL, 1, 0, true);
  EXPECT_EQ(job.job().state(), JobState::JOB_STATE_APPLICATION);
  clock.Advance(absl::Seconds(1));
  job.End(absl::OkStatus());
  EXPECT_EQ(states,
            (std::vector<JobState>{JobState::JOB_STATE_TRAINING, JobState::JOB_STATE_MERGING,
                                   JobState::JOB_STATE_APPLICATION, JobState::JOB_STATE_DONE}));
  EXPECT_EQ(job.job().eta_seconds(), 0);  // ended
  EXPECT_DOUBLE_EQ(job.job().trials_per_second(), 51.0);
}

TEST(LocalJobTest, AFailedRunSaysWhy) {
  ManualClock clock;
  LocalJob job(Singlepass(), &clock, nullptr);
  job.End(absl::InternalError("trial 3 crashed"));
  EXPECT_EQ(job.job().state(), JobState::JOB_STATE_FAILED);
  EXPECT_EQ(job.job().reason(), "trial 3 crashed");
}

// §6.1 item 2: a refinement round's start (RunExperiment's RoundFn) resets its progress.
// Training's total per count is the round's retrained scenarios; retrieval and RL count from
// 0 again; search stays as the pipeline left it.
TEST(LocalJobTest, ARefinementRoundCountsItsOwnTrials) {
  ManualClock clock;
  experiment::Experiment e = Singlepass();
  e.spec.set_refine_rounds(2);
  LocalJob job(e, &clock, nullptr);
  EXPECT_EQ(job.job().refine_rounds(), 2);
  EXPECT_EQ(job.job().refine_round(), 0);
  for (int i = 0; i < 10; ++i) {
    Finish(job, Phase::PHASE_RETRIEVAL, 1, i, i >= 3);  // 3 failures with one opponent
    Finish(job, Phase::PHASE_RETRIEVAL, 2, i, true);
    Finish(job, Phase::PHASE_SEARCH, 1, i, true);
  }
  job.RoundStarted(1, {{1, 3}, {2, 0}, {3, 0}, {4, 0}, {5, 0}});
  Finish(job, Phase::PHASE_TRAIN, 1, 0, true, /*round=*/1);
  Job j = job.job();
  EXPECT_EQ(j.refine_round(), 1);
  EXPECT_EQ(j.state(), JobState::JOB_STATE_TRAINING);
  EXPECT_EQ(CountOf(j, Phase::PHASE_TRAIN, 1).total(), 3);
  EXPECT_EQ(CountOf(j, Phase::PHASE_TRAIN, 1).done(), 1);
  EXPECT_EQ(CountOf(j, Phase::PHASE_TRAIN, 2).total(), 0);
  EXPECT_EQ(CountOf(j, Phase::PHASE_RETRIEVAL, 1).done(), 0);
  EXPECT_EQ(CountOf(j, Phase::PHASE_RETRIEVAL, 1).total(), 10);
  EXPECT_EQ(CountOf(j, Phase::PHASE_SEARCH, 1).done(), 10);
  Finish(job, Phase::PHASE_RETRIEVAL, 1, 0, false, 1);
  EXPECT_EQ(job.job().state(), JobState::JOB_STATE_APPLICATION);
  job.RoundStarted(2, {{1, 1}});
  Finish(job, Phase::PHASE_TRAIN, 1, 0, true, 2);
  EXPECT_EQ(job.job().refine_round(), 2);
  EXPECT_EQ(CountOf(job.job(), Phase::PHASE_TRAIN, 1).total(), 1);
}

}  // namespace
}  // namespace mural::cli
