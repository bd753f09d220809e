// The coordinator against a failing cluster and a hostile worker (issue 13): a batch that
// ends while one of its tasks is still leased, reports across a restart, leases quoted by
// another worker, results that do not fit, jobs beyond the limits, a flooded registry.
// Each case is the reproduction from the issue, run in-process against a real SQLite file.
#include <filesystem>
#include <thread>

#include "coordinator/coordinator.h"
#include "experiment/limits.h"
#include "experiment/spec.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::ReadFile;
using ::mural::testing::StatusIs;
using ::testing::AllOf;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Lt;
using ::testing::SizeIs;
using ::testing::StartsWith;

std::string FreshDb(const std::string& name) {
  const std::string db = ::testing::TempDir() + "/hardening_" + name + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  return db;
}

std::unique_ptr<Store> OpenStore(const std::string& db) {
  absl::StatusOr<std::unique_ptr<Store>> s = Store::Open(db);
  EXPECT_THAT(s, IsOk());
  return s.ok() ? *std::move(s) : nullptr;
}

const std::string& Spec() { return testing::SinglepassSpec(); }
const std::string& PlanText() { return testing::SinglepassPlan(); }

// A result of the right shape for Singlepass (two team members), whatever it says.
mural::v1::TrialResult TwoAgentResult() {
  mural::v1::TrialResult r;
  r.add_agents()->set_role("A");
  r.add_agents()->set_role("B");
  return r;
}

// Leases until it gets at least one task, at most ~10 s.
std::vector<mural::v1::Task> LeaseSome(Coordinator& c, const std::string& worker, int n) {
  for (int i = 0; i < 20; ++i) {
    absl::StatusOr<std::vector<mural::v1::Task>> got = c.Lease(worker, n);
    EXPECT_THAT(got, IsOk());
    if (got.ok() && !got->empty()) return *got;
  }
  return {};
}

LeaseClaim ClaimOf(const mural::v1::Task& t, const std::string& worker) {
  return {t.task(), t.attempt(), t.token(), worker};
}

// Issue 13.1: one task's lease runs out with max_attempts = 1 while another stays leased;
// the job fails and its batch returns; then the second task's holder reports. That report
// once wrote through pointers into the returned batch (heap-use-after-free under ASan).
TEST(CoordinatorHardeningTest, AReportAfterItsBatchFailedFindsNoTask) {
  std::unique_ptr<Store> store = OpenStore(FreshDb("uaf"));
  Coordinator::Options o;
  o.lease = absl::Milliseconds(300);
  o.max_attempts = 1;
  o.task_trials = 1;
  ManualClock clock;
  o.clock = &clock;
  Coordinator c(store.get(), o);
  absl::StatusOr<mural::v1::Job> job = c.Submit(Spec(), PlanText(), 0.01);
  ASSERT_THAT(job, IsOk());
  const std::string w = *c.Register("w");
  const std::vector<mural::v1::Task> got = LeaseSome(c, w, 2);
  ASSERT_EQ(got.size(), 2u);
  const mural::v1::Task& kept = got[1];  // got[0] is left to lapse
  // The second lease is renewed at 200 ms (to 500 ms); at 350 ms only the first has lapsed.
  clock.Advance(absl::Milliseconds(200));
  ASSERT_TRUE(c.Renew(ClaimOf(kept, w)).ok());
  clock.Advance(absl::Milliseconds(150));
  // The batch notices within its one-second wait, and the job fails on the first lease.
  const experiment::JobState failed = experiment::JobState::JOB_STATE_FAILED;
  experiment::JobState state = experiment::JobState::JOB_STATE_UNSPECIFIED;
  for (int i = 0; i < 200 && state != failed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    state = c.GetJob(job->id())->state();
  }
  ASSERT_EQ(state, failed);
  EXPECT_NE(c.GetJob(job->id())->reason().find("leases expired"), std::string::npos);
  // The failed job's tasks are gone from the lease table: the claim names no task.
  EXPECT_THAT(c.Report(ClaimOf(kept, w), TwoAgentResult()),
              StatusIs(absl::StatusCode::kNotFound, StartsWith("no task ")));
  EXPECT_TRUE(store->Results(job->id())->empty());
  EXPECT_THAT(c.Renew(ClaimOf(kept, w)),
              StatusIs(absl::StatusCode::kNotFound, StartsWith("no task ")));
}

// Cancelling a job in flight ends its batches the same way: nothing of it stays leasable.
TEST(CoordinatorHardeningTest, ACancelledJobLeavesNoLeasableTaskAndTakesNoReport) {
  std::unique_ptr<Store> store = OpenStore(FreshDb("cancel"));
  Coordinator::Options o;
  o.task_trials = 1;
  Coordinator c(store.get(), o);
  absl::StatusOr<mural::v1::Job> job = c.Submit(Spec(), PlanText(), 0.01);
  ASSERT_TRUE(job.ok());
  const std::string w = *c.Register("w");
  const std::vector<mural::v1::Task> got = LeaseSome(c, w, 1);
  ASSERT_EQ(got.size(), 1u);
  ASSERT_TRUE(c.Cancel(job->id()).ok());
  // The batch notices within its one-second wait.
  absl::StatusOr<bool> late = c.Report(ClaimOf(got[0], w), TwoAgentResult());
  for (int i = 0; i < 40 && late.ok(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    late = c.Report(ClaimOf(got[0], w), TwoAgentResult());
  }
  // Refused while the batch has not noticed (the job has ended), or once it has dropped the
  // job's tasks (the claim names no task).
  EXPECT_THAT(late, AnyOf(StatusIs(absl::StatusCode::kFailedPrecondition,
                                   HasSubstr(" has ended: cancelled")),
                          StatusIs(absl::StatusCode::kNotFound, StartsWith("no task "))));
  const absl::StatusOr<std::vector<mural::v1::Task>> after = c.Lease(w, 8);
  ASSERT_THAT(after, IsOk());
  EXPECT_TRUE(after->empty()) << after->front().DebugString();
  EXPECT_TRUE(store->Results(job->id())->empty());
}

// Issue 13.3: task ids and tokens started again at 1 in every process, so a lease granted by
// the previous coordinator matched a task of the next one and its result was stored as
// another trial's. Now ids carry the epoch and tokens are random.
TEST(CoordinatorHardeningTest, AReportForALeaseOfThePreviousProcessIsRefused) {
  const std::string db = FreshDb("restart");
  mural::v1::Task old;
  int64_t job_id = 0;
  Coordinator::Options o;
  o.task_trials = 8;
  {
    std::unique_ptr<Store> store = OpenStore(db);
    Coordinator first(store.get(), o);
    absl::StatusOr<mural::v1::Job> job = first.Submit(Spec(), PlanText(), 0.01);
    ASSERT_TRUE(job.ok());
    job_id = job->id();
    const std::string w = *first.Register("w");
    const std::vector<mural::v1::Task> got = LeaseSome(first, w, 1);
    ASSERT_EQ(got.size(), 1u);
    old = got[0];
  }  // the coordinator stops (its job stays unfinished)
  std::unique_ptr<Store> store = OpenStore(db);
  Coordinator second(store.get(), o);
  ASSERT_TRUE(second.ResumeJobs().ok());
  const std::string w1 = *second.Register("w");  // the old worker, registered again
  const std::string w2 = *second.Register("other");
  const std::vector<mural::v1::Task> fresh = LeaseSome(second, w2, 1);
  ASSERT_EQ(fresh.size(), 1u);
  EXPECT_NE(fresh[0].task(), old.task());
  EXPECT_EQ(fresh[0].task() >> 32, (old.task() >> 32) + 1) << "one epoch more";
  EXPECT_NE(fresh[0].token(), old.token());
  // The old lease is no task of this process, under the old id and the new one alike.
  std::vector<mural::v1::TrialResult> eight(old.count() > 0 ? old.count() : 1, TwoAgentResult());
  std::vector<const mural::v1::TrialResult*> results;
  for (const auto& r : eight) results.push_back(&r);
  EXPECT_THAT(second.Report({{ClaimOf(old, w1), results}})[0],
              StatusIs(absl::StatusCode::kNotFound, StartsWith("no task ")));
  EXPECT_THAT(second.Report({{ClaimOf(old, "w#1.1"), results}})[0],
              StatusIs(absl::StatusCode::kNotFound, HasSubstr(": register again")));
  EXPECT_TRUE(store->Results(job_id)->empty());
  // The live lease of this process is untouched and takes its report.
  std::vector<mural::v1::TrialResult> n(fresh[0].count() > 0 ? fresh[0].count() : 1,
                                        TwoAgentResult());
  std::vector<const mural::v1::TrialResult*> fresh_results;
  for (const auto& r : n) fresh_results.push_back(&r);
  const std::vector<absl::StatusOr<bool>> ok =
      second.Report({{ClaimOf(fresh[0], w2), fresh_results}});
  ASSERT_THAT(ok[0], IsOk());
  EXPECT_TRUE(*ok[0]);
  EXPECT_EQ(store->Results(job_id)->size(), n.size());
}

// Issue 13.4: any holder of the worker token could renew, release or report another
// worker's lease, lease under an unregistered id, and fail a job with a result of the wrong
// team size.
TEST(CoordinatorHardeningTest, ALeaseBelongsToItsWorkerAndABadResultNeverFailsTheJob) {
  std::unique_ptr<Store> store = OpenStore(FreshDb("owner"));
  Coordinator::Options o;
  o.task_trials = 1;
  o.max_attempts = 1;  // a bad result must not spend the only attempt
  Coordinator c(store.get(), o);
  absl::StatusOr<mural::v1::Job> job = c.Submit(Spec(), PlanText(), 0.01);
  ASSERT_TRUE(job.ok());
  EXPECT_THAT(c.Lease("nobody#1.1", 1),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr(": register again")));
  const std::string good = *c.Register("good");
  const std::string bad = *c.Register("bad");
  const mural::v1::Task t = LeaseSome(c, good, 1).at(0);
  LeaseClaim stolen = ClaimOf(t, bad);
  const auto no_live_lease =
      StatusIs(absl::StatusCode::kFailedPrecondition, HasSubstr(": no live lease of this worker"));
  EXPECT_THAT(c.Renew(stolen), no_live_lease);
  EXPECT_THAT(c.Release(stolen), no_live_lease);
  EXPECT_THAT(c.Report(stolen, TwoAgentResult()), no_live_lease);
  LeaseClaim wrong_attempt = ClaimOf(t, good);
  wrong_attempt.attempt = 2;
  EXPECT_THAT(c.Renew(wrong_attempt), no_live_lease);
  EXPECT_TRUE(c.Renew(ClaimOf(t, good)).ok());

  // Three wrong results in a row, each from a fresh lease of the same task.
  mural::v1::TrialResult three = TwoAgentResult();
  three.add_agents()->set_role("C");
  LeaseClaim holder = ClaimOf(t, good);
  for (int i = 0; i < 3; ++i) {
    EXPECT_THAT(c.Report(holder, three),
                StatusIs(absl::StatusCode::kInvalidArgument,
                         HasSubstr("3 team members, not 2; the task is leased again")));
    EXPECT_THAT(c.Renew(holder), no_live_lease);  // it ended
    // The task is leased again, still on its first attempt.
    bool found = false;
    for (int tries = 0; tries < 200 && !found; ++tries) {
      const absl::StatusOr<std::vector<mural::v1::Task>> leased = c.Lease(bad, 8);
      ASSERT_TRUE(leased.ok());
      for (const mural::v1::Task& again : *leased) {
        if (again.task() == t.task()) {
          EXPECT_EQ(again.attempt(), 1);
          holder = ClaimOf(again, bad);
          found = true;
        }
      }
    }
    ASSERT_TRUE(found);
  }
  EXPECT_EQ(c.GetJob(job->id())->state(), experiment::JobState::JOB_STATE_TRAINING);
  ASSERT_TRUE(c.Report(holder, TwoAgentResult()).ok());
  EXPECT_EQ(store->Results(job->id())->size(), 1u);
}

// Issue 13.5: training_trials 2147483647 was accepted and grew the coordinator to 3 GB, again
// after every restart.
TEST(CoordinatorHardeningTest, JobsBeyondTheLimitsAreRefusedAtSubmitAndFailAtResume) {
  const std::string db = FreshDb("limits");
  std::unique_ptr<Store> store = OpenStore(db);
  Coordinator::Options o;
  o.limits.max_trials_per_phase = 1000;
  o.limits.max_trials = 2500;
  Coordinator c(store.get(), o);
  auto set = [](std::string spec, const std::string& field, const std::string& value) {
    const size_t at = spec.find(field + ":");
    EXPECT_NE(at, std::string::npos) << field;
    spec.replace(at, spec.find('\n', at) - at, field + ": " + value);
    return spec;
  };
  // 100 trials per count and phase: 500 per phase, 2000 in all, within the limits.
  const std::string small =
      set(set(set(Spec(), "training_trials", "100"), "test_trials", "100"), "rl_trials", "100");
  ASSERT_TRUE(experiment::CheckLimits(*experiment::ParseSpec(small, "small"), o.limits).ok());
  auto with = [&](const std::string& field, const std::string& value) {
    return set(small, field, value);
  };
  struct Case {
    std::string spec;
    double scale;
    std::string says;
  };
  const std::vector<Case> cases = {
      {with("training_trials", "2147483647"), 1,
       "training_trials 2147483647 (after --scale) x 5 opponent counts = 10737418235 training "
       "trials, "
       "over the limit of 1000 per phase"},
      {with("training_trials", "2147483647"), 100, "over the limit of 1000 per phase"},
      {with("rl_trials", "300"), 1, "rl_trials 300 (after --scale) x 5 opponent counts = 1500 rl"},
      {with("test_trials", "160"), 1, "the job has 2600 trials in all, over the limit of 2500"},
      {with("cycle_limit", "100000"), 1, "cycle_limit 100000 is over the limit of 6000"},
  };
  for (const Case& k : cases) {
    EXPECT_THAT(c.Submit(k.spec, PlanText(), k.scale),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr(k.says)));
  }
  EXPECT_TRUE(c.ListJobs()->empty());
  // A job stored under laxer limits (an older coordinator) fails at resume, with the reason.
  JobRecord stored;
  stored.spec = with("training_trials", "2147483647");
  stored.plan = PlanText();
  stored.scale = 1;
  stored.state = experiment::JobState::JOB_STATE_TRAINING;
  const int64_t id = *store->CreateJob(stored);
  ASSERT_TRUE(c.ResumeJobs().ok());
  absl::StatusOr<mural::v1::Job> j = c.GetJob(id);
  ASSERT_TRUE(j.ok());
  EXPECT_EQ(j->state(), experiment::JobState::JOB_STATE_FAILED);
  EXPECT_NE(j->reason().find("beyond the limits: training_trials 2147483647"), std::string::npos)
      << j->reason();
}

// Issue 13.7: registrations piled up for good, fake core counts steered the fair split, and
// errors quoted a caller's input at any length.
TEST(CoordinatorHardeningTest, TheRegistryIsBoundedAndForgetsSilentWorkers) {
  std::unique_ptr<Store> store = OpenStore(FreshDb("registry"));
  Coordinator::Options o;
  o.max_workers = 3;
  o.worker_expiry = absl::Milliseconds(300);
  ManualClock clock;
  o.clock = &clock;
  Coordinator c(store.get(), o);
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) ids.push_back(*c.Register("w"));
  EXPECT_THAT(c.Register("w"),
              StatusIs(absl::StatusCode::kResourceExhausted,
                       "the registry holds 3 workers, its limit; try again later"));
  clock.Advance(absl::Milliseconds(400));
  const absl::StatusOr<std::string> later = c.Register("w");
  ASSERT_THAT(later, IsOk());
  EXPECT_EQ(c.Workers().size(), 1u);
  EXPECT_THAT(c.Lease(ids[0], 1),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr(": register again")));
}

TEST(CoordinatorHardeningTest, ClaimedCoresOfWorkersThatDoNotLeaseDoNotShrinkTheFairShare) {
  std::unique_ptr<Store> store = OpenStore(FreshDb("cores"));
  Coordinator::Options o;
  o.task_trials = 1;  // 50 training tasks queued at once
  Coordinator c(store.get(), o);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(c.Register("fake", 4096).ok());
  const std::string real = *c.Register("real", 1);
  ASSERT_TRUE(c.Submit(Spec(), PlanText(), 0.01).ok());
  // The only worker leasing: it may take its whole batch.
  EXPECT_EQ(LeaseSome(c, real, 8).size(), 8u);
}

TEST(CoordinatorHardeningTest, ErrorsQuoteAtMostAHundredBytesOfTheCallersInput) {
  std::unique_ptr<Store> store = OpenStore(FreshDb("quote"));
  Coordinator c(store.get(), Coordinator::Options());
  const std::string huge(10 << 20, 'h');
  const absl::StatusOr<std::string> plan = c.Plan(huge);
  EXPECT_THAT(plan, StatusIs(absl::StatusCode::kNotFound,
                             AllOf(StartsWith("no plan "), HasSubstr("(10485760 bytes)"),
                                   SizeIs(Lt(200u)))));
  EXPECT_THAT(c.Lease(huge, 1), StatusIs(absl::StatusCode::kNotFound,
                                         AllOf(StartsWith("unknown worker "),
                                               HasSubstr("(10485760 bytes)"), SizeIs(Lt(200u)))));
}

}  // namespace
}  // namespace mural::coordinator
