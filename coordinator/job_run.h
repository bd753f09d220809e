// One job as this coordinator process runs it (coordinator-internal): what is fixed for the
// run, set before the job's thread starts and only read after, and its live state, which
// the job's thread, its executor and the RPC handlers share. The live state is reached only
// through Coordinator::LiveOf, which requires the coordinator's mutex, so clang's
// -Wthread-safety checks every use of it.
#ifndef MURAL_COORDINATOR_JOB_RUN_H_
#define MURAL_COORDINATOR_JOB_RUN_H_

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/time/time.h"
#include "coordinator/coordinator.h"
#include "coordinator/rate_series.h"
#include "experiment/spec.h"
#include "experiment/states.h"
#include "mural/v1/cluster.pb.h"

namespace mural::coordinator {

struct Coordinator::JobLive {
  experiment::JobState state = experiment::JobState::JOB_STATE_SUBMITTED;
  bool failed = false;  // a task ran out of attempts, or a commit failed
  bool cancelled = false;
  std::string failure;
  // RL chains: (k, member) -> its last plan version, and the deltas that made its last
  // versions, oldest first.
  std::map<std::pair<int, int>, std::string> rl_versions;
  std::map<std::pair<int, int>, std::deque<mural::v1::PlanDelta>> rl_deltas;
  std::map<experiment::Phase, std::pair<int, int>> progress;  // phase -> (done, total)
  // (phase, opponent count) -> trials done, of them successes
  std::map<std::pair<experiment::Phase, int>, std::pair<int, int>> by_count;
  std::map<int, RateSeries> rl_curves;  // opponent count -> RL's running success rate
  // §6.1 item 2: the refinement round under way (0: the pipeline); while one runs, by_count
  // and rl_curves are that round's (search's stay the pipeline's), and its training per
  // opponent count is `round_training` (RunExperiment's RoundFn).
  int refine_round = 0;
  std::map<int, int> round_training;
  std::vector<mural::v1::Job::CaseCount> cases;  // of the merged plan
  int64_t run_here = 0;  // trials whose results workers sent since `started`
};

struct Coordinator::JobRun {
  JobRun(int64_t id, experiment::Experiment e, bool has_stored, absl::Time started)
      : id(id), e(std::move(e)), has_stored(has_stored), started(started) {}

  const int64_t id;
  const experiment::Experiment e;  // scaled; workers get e.spec with GetJobSpec
  // Results were committed before this run started (a resumed job): look each task up in
  // the store before leasing it.
  const bool has_stored;
  const absl::Time started;  // when this process began running it (for trials/s)
  std::thread thread;        // started once the run is in runs_; joined by ~Coordinator

 private:
  friend class Coordinator;  // LiveOf
  JobLive live_;
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_JOB_RUN_H_
