// Trials over UDP on our Soccer Server started per trial (worker::RunRequest with a
// command line) against the same trials in-process: what issue 17 item 5 asks to measure.
#include <string>
#include <vector>

#include "experiment/spec.h"
#include "gtest/gtest.h"
#include "worker/pool_executor.h"

namespace mural::worker {
namespace {

// The same trial in-process and over UDP on a fresh `mural sim serve --synch` seeded with
// the scenario's seed gives the same result, field for field (success, cycles, every role's
// steps and cases, no missed cycle): Singlepass training with one opponent, indexes 0-11,
// and the two Givengo trainings with three opponents that parted until the trainer's moves
// carried every digit (indexes 0 and 5). What makes them equal: the server draws the same
// noise as the in-process world, executes commands at the step in client order, reads
// exact numbers, and the field's trainer commands between cycles wait for the step
// (docs/usage.md, `mural trial`). Measured beside two busy loops too: Singlepass 0-23 and
// Givengo (3 opponents) 0-19 all equal.
void ExpectSameOverUdp(const std::string& spec_file, int opponents,
                       const std::vector<int>& indexes) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(spec_file);
  ASSERT_TRUE(e.ok()) << e.status();
  const std::string server =
      std::string(MURAL_BIN) + " sim serve --synch --port {port} --seed {seed}";
  for (int i : indexes) {
    const std::vector<const plans::Plan*> plans(e->spec.team_size(), &e->plan);
    const experiment::TrialRequest q{experiment::Phase::PHASE_TRAIN, opponents, i, plans, 0};
    absl::StatusOr<experiment::TrialResult> local = RunRequest(e->spec, q);
    absl::StatusOr<experiment::TrialResult> udp = RunRequest(e->spec, q, server);
    ASSERT_TRUE(local.ok()) << local.status();
    ASSERT_TRUE(udp.ok()) << udp.status();
    EXPECT_TRUE(*local == *udp) << spec_file << " index " << i << ": in-process " << local->cycles
                                << " cycles, success " << local->success << "; over UDP "
                                << udp->cycles << " cycles, success " << udp->success << ", "
                                << udp->missed_cycles << " missed";
  }
}

TEST(SoccerServerTrialTest, AFreshServerPerTrialPlaysWhatTheInProcessWorldPlays) {
  ExpectSameOverUdp("plans/experiments/singlepass.textpb", 1,
                    {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  ExpectSameOverUdp("plans/experiments/givengo.textpb", 3, {0, 5});
}

}  // namespace
}  // namespace mural::worker
