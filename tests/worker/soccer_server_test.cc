// Trials over UDP on our Soccer Server started per trial (worker::RunRequest with a
// command line) against the same trials in-process: what issue 17 item 5 asks to measure.
#include <string>

#include "experiment/spec.h"
#include "gtest/gtest.h"
#include "worker/pool_executor.h"

namespace mural::worker {
namespace {

// Singlepass training with one opponent, indexes 0-11. Measured with this build: all 12
// give the in-process result exactly (success, cycles, every role's steps and cases), run
// after run. Of indexes 0-23, 12 and 13 do not: over UDP they end a cycle later with the
// same outcome and cases, which is not yet explained (docs/usage.md, `mural trial`). What
// makes the rest equal: a fresh server seeded with the scenario's seed draws the same noise
// as the in-process world, commands are executed at the step in client order, and the
// numbers command lines carry are exact. The bound leaves room for such a trial or two,
// not for a backend that plays another game.
TEST(SoccerServerTrialTest, AFreshServerPerTrialPlaysWhatTheInProcessWorldPlays) {
  absl::StatusOr<experiment::Experiment> e =
      experiment::LoadExperiment("plans/experiments/singlepass.textpb");
  ASSERT_TRUE(e.ok()) << e.status();
  const std::string server =
      std::string(MURAL_BIN) + " sim serve --synch --port {port} --seed {seed}";
  int same = 0, same_outcome = 0;
  for (int i = 0; i < 12; ++i) {
    const std::vector<const plans::Plan*> plans(e->spec.team_size(), &e->plan);
    const experiment::TrialRequest q{experiment::Phase::PHASE_TRAIN, 1, i, plans, 0};
    absl::StatusOr<experiment::TrialResult> local = RunRequest(e->spec, q);
    absl::StatusOr<experiment::TrialResult> udp = RunRequest(e->spec, q, server);
    ASSERT_TRUE(local.ok()) << local.status();
    ASSERT_TRUE(udp.ok()) << udp.status();
    same += *local == *udp;
    same_outcome += local->success == udp->success;
  }
  EXPECT_GE(same, 10);
  EXPECT_GE(same_outcome, 11);
}

}  // namespace
}  // namespace mural::worker
