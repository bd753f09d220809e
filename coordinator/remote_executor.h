// The experiment driver's executor on the cluster (coordinator-internal): a job's trials as
// tasks that workers lease. Each call of Run or RunChain is one batch, in named steps:
//   1. NameVersions: every plan version of the batch gets its hash; an RL version that
//      follows from its chain's previous one is named by that delta (a few counts, which
//      the workers apply to the base they hold) instead of being printed;
//   2. Restore: a resumed job's stored results, task by task;
//   3. Enqueue: the chains move on to the batch's versions, and every task not restored is
//      queued for leasing;
//   4. Await: results as workers report them, until every slot is filled, or the job fails,
//      is cancelled, or the coordinator stops.
// Every way out drops the batch's tasks, so a late report finds no task, never a batch that
// is gone.
#ifndef MURAL_COORDINATOR_REMOTE_EXECUTOR_H_
#define MURAL_COORDINATOR_REMOTE_EXECUTOR_H_

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coordinator/coordinator.h"
#include "coordinator/job_run.h"
#include "experiment/driver.h"

namespace mural::coordinator {

class Coordinator::RemoteExecutor : public experiment::Executor {
 public:
  RemoteExecutor(Coordinator* c, JobRun* run) : c_(c), run_(run) {}

  // Consecutive trials of a phase and count (same plans) go into tasks of up to task_trials.
  absl::StatusOr<std::vector<experiment::TrialResult>> Run(
      const std::vector<experiment::TrialRequest>& requests,
      const std::function<void(size_t)>& done) override;
  // An RL chain in pieces of rl_task_trials (whole rounds): each piece is one task, run by
  // one worker round after round, so the chain waits on a round trip per piece, not per
  // trial. The next piece's plans are this one's with its results applied, here as there.
  absl::StatusOr<experiment::ChainRun> RunChain(const experiment::ChainSegment& segment,
                                                const std::function<void(size_t)>& done) override;
  // The leasing workers' threads times the trials of a task: what the cluster runs at once.
  size_t Parallelism() const override;

 private:
  // A task: `count` trials from q.index of q's phase and count (more than one only for an
  // RL chain piece, in rounds of `round`). RL: `delta` is how q.plans follow from the
  // plans of the chain's previous task (null for the chain's first).
  struct TaskSpec {
    experiment::TrialRequest q;
    int count = 1;
    int round = 1;
    const std::vector<std::vector<experiment::AgentResult>>* delta = nullptr;
  };
  // Each plan version of a batch, named once (step 1).
  struct Version {
    std::string hash, text;      // text: empty for a delta version (printed on demand)
    mural::v1::PlanDelta delta;  // base_hash empty: no delta
    const plans::Plan* live = nullptr;
    int k = 0, member = -1;  // an RL chain's member, or -1
  };
  using Versions = std::map<const plans::Plan*, Version>;
  // Per task: its stored results, when a resumed job has them all (step 2).
  using Restored = std::vector<std::optional<std::vector<experiment::TrialResult>>>;
  // Where each task's trials go in the batch, and each slot's (phase, opponent count).
  struct Layout {
    std::vector<size_t> first_slot;
    std::vector<std::pair<experiment::Phase, int>> key;
    size_t slots() const { return key.size(); }
  };

  absl::StatusOr<std::vector<experiment::TrialResult>> RunTasks(
      const std::vector<TaskSpec>& specs, const std::function<void(size_t)>& done);
  Versions NameVersions(const std::vector<TaskSpec>& specs);
  Restored Restore(const std::vector<TaskSpec>& specs);
  std::vector<int64_t> Enqueue(const std::vector<TaskSpec>& specs, const Versions& versions,
                               Restored& restored, const Layout& layout,
                               const std::shared_ptr<Batch>& batch)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu_);
  // The chains' last versions and recent deltas move on to this batch's (part of step 3).
  void AdvanceChains(const Versions& versions) ABSL_EXCLUSIVE_LOCKS_REQUIRED(c_->mu_);
  // Step 4. OK once every slot is filled; otherwise why the batch ends.
  absl::Status Await(const std::shared_ptr<Batch>& batch, const Layout& layout,
                     const std::vector<int64_t>& tasks, const std::vector<bool>& from_store,
                     const std::function<void(size_t)>& done);

  Coordinator* c_;
  JobRun* run_;
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_REMOTE_EXECUTOR_H_
