// The coordinator without the network: in-process "workers" lease, run and report, with
// repeats, stale tokens and abandoned leases thrown in. A record of every report's outcome
// shows each trial accepted exactly once, and the job ends with the bytes of the local
// pool's run.
#include "coordinator/coordinator.h"

#include <filesystem>
#include <map>
#include <thread>

#include "experiment/report.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"
#include "worker/pool_executor.h"
#include "worker/trial.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::ReadFile;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// RL rounds and the trials of an RL task: several whole rounds per task (rounds of 1, tasks
// of 4), or rounds cut into tasks run at once (rounds of 5, tasks of 2); other trials one
// per task, or three.
struct Sharding {
  int rl_round_size, rl_task_trials, task_trials;
};

class CoordinatorTest : public ::testing::TestWithParam<Sharding> {};

TEST_P(CoordinatorTest, EveryTrialIsAcceptedExactlyOnce) {
  const std::string db = ::testing::TempDir() + "/coordinator_test_" +
                         std::to_string(GetParam().rl_round_size) + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
  ASSERT_TRUE(store.ok());
  Coordinator::Options options;
  options.lease = absl::Milliseconds(300);
  // Leases lapse when the test says so (below), however slowly a sanitized build runs the
  // trials of a task.
  ManualClock clock;
  options.clock = &clock;
  options.rl_task_trials = GetParam().rl_task_trials;  // deltas between a chain's tasks
  options.task_trials = GetParam().task_trials;
  Coordinator c(store->get(), options);
  std::string spec_text = ReadFile("plans/experiments/singlepass.textpb");
  ASSERT_NE(spec_text.find("rl_round_size: 1\n"), std::string::npos);
  spec_text.replace(spec_text.find("rl_round_size: 1\n"), 17,
                    absl::StrCat("rl_round_size: ", GetParam().rl_round_size, "\n"));
  const std::string plan_text = ReadFile("plans/library/singlepass.mpl");
  absl::StatusOr<mural::v1::Job> job = c.Submit(spec_text, plan_text, 0.01);
  ASSERT_THAT(job, IsOk());

  std::map<std::string, int> accepted;  // "phase/k/index" -> accepted reports
  std::map<std::string, int> outcomes;  // outcome -> count
  std::map<std::string, std::shared_ptr<plans::Plan>> plans;
  const std::string worker = *c.Register("test");
  int abandoned = 0;
  for (int round = 0; round < 20000; ++round) {
    absl::StatusOr<mural::v1::Job> now = c.GetJob(job->id());
    ASSERT_TRUE(now.ok());
    if (experiment::IsTerminal(now->state())) break;
    absl::StatusOr<std::vector<mural::v1::Task>> tasks = c.Lease(worker, 4);
    ASSERT_TRUE(tasks.ok());
    if (tasks->empty()) {  // only abandoned leases are out: let them lapse
      clock.Advance(options.lease + absl::Milliseconds(1));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    for (const mural::v1::Task& t : *tasks) {
      // Every 7th lease is abandoned: it must expire and come back with a new attempt.
      if (t.attempt() == 1 && t.task() % 7 == 0) {
        ++abandoned;
        continue;
      }
      // An RL version's newest delta, applied to its base, is the version itself.
      for (const mural::v1::PlanDelta& d : t.plan_deltas()) {
        if (d.result_hash() != t.plan_hashes(d.member()) || !plans.count(d.base_hash())) continue;
        plans::Plan made = *plans[d.base_hash()];
        for (const mural::v1::AgentResult& a : d.applied()) {
          absl::StatusOr<experiment::AgentResult> r = experiment::FromProto(a);
          ASSERT_TRUE(r.ok());
          experiment::ApplyReinforcement(*r, &made);
        }
        absl::StatusOr<std::string> whole = c.Plan(d.result_hash());
        ASSERT_TRUE(whole.ok());
        EXPECT_EQ(plans::PrintPlan(made), *whole);
        ++outcomes["delta checked"];
      }
      std::vector<const plans::Plan*> member_plans;
      for (const std::string& h : t.plan_hashes()) {
        if (!plans.count(h)) {
          absl::StatusOr<std::string> text = c.Plan(h);
          ASSERT_TRUE(text.ok());
          plans[h] = std::make_shared<plans::Plan>(*plans::ParsePlan(*text, h));
        }
        member_plans.push_back(plans[h].get());
      }
      absl::StatusOr<mural::v1::ExperimentSpec> spec = c.JobSpec(t.job());  // as workers ask
      ASSERT_TRUE(spec.ok()) << spec.status();
      const experiment::Phase phase = t.phase();
      ASSERT_TRUE(worker::ModeFor(phase).has_value()) << phase;
      std::vector<experiment::TrialResult> results;
      if (t.count() > 1 && phase != experiment::Phase::PHASE_RL) {  // consecutive trials
        ++outcomes["multi-trial tasks"];
        for (int j = 0; j < t.count(); ++j) {
          experiment::TrialRequest q{phase, t.opponents(), static_cast<int>(t.index()) + j,
                                     member_plans};
          results.push_back(worker::RunRequest(*spec, q).value());
        }
      } else if (t.count() > 1) {  // a piece of an RL chain, round after round
        ++outcomes["chain pieces"];
        absl::StatusOr<experiment::ChainRun> piece = experiment::RunChainRounds(
            {t.opponents(), static_cast<int>(t.index()), static_cast<int>(t.index() + t.count()),
             t.round_size(), member_plans},
            [&](const std::vector<experiment::TrialRequest>& round, size_t) {
              std::vector<experiment::TrialResult> out;
              for (const experiment::TrialRequest& q : round) {
                out.push_back(worker::RunRequest(*spec, q).value());
              }
              return absl::StatusOr<std::vector<experiment::TrialResult>>(std::move(out));
            });
        ASSERT_TRUE(piece.ok());
        results = std::move(piece->results);
      } else {
        experiment::TrialRequest q{phase, t.opponents(), static_cast<int>(t.index()), member_plans};
        results.push_back(worker::RunRequest(*spec, q).value());
      }
      std::vector<mural::v1::TrialResult> protos;
      for (const experiment::TrialResult& r : results) protos.push_back(experiment::ToProto(r));
      std::vector<const mural::v1::TrialResult*> r;
      for (const mural::v1::TrialResult& p : protos) r.push_back(&p);
      // A stale token first, then the real report, then its repeat: one call each for odd
      // tasks of one trial, all three in one batch (ReportResults) for the others.
      std::vector<absl::StatusOr<bool>> got;
      const LeaseClaim claim{t.task(), t.attempt(), t.token(), worker};
      LeaseClaim stale = claim;
      stale.token += 1000000;
      if (t.task() % 2 == 1 && r.size() == 1) {
        got.push_back(c.Report(stale, *r[0]));
        got.push_back(c.Report(claim, *r[0]));
        got.push_back(c.Report(claim, *r[0]));
      } else {
        got = c.Report({{stale, r}, {claim, r}, {claim, r}});
        ++outcomes["batched"];
      }
      ASSERT_EQ(got.size(), 3u);
      ++outcomes[got[0].ok() ? "stale accepted" : "stale refused"];
      if (got[1].ok() && *got[1]) {
        for (int j = 0; j < std::max(1, t.count()); ++j) {
          ++accepted[absl::StrCat(experiment::PhaseName(t.phase()), "/", t.opponents(), "/",
                                  t.index() + j)];
        }
      }
      ++outcomes[got[1].ok() ? (*got[1] ? "accepted" : "repeat") : "refused"];
      ++outcomes[got[2].ok() ? (*got[2] ? "accepted twice" : "repeat") : "refused"];
    }
  }
  absl::StatusOr<mural::v1::Job> end = c.GetJob(job->id());
  ASSERT_TRUE(end.ok());
  ASSERT_EQ(end->state(), experiment::JobState::JOB_STATE_DONE) << end->reason();
  EXPECT_GT(abandoned, 0);
  EXPECT_EQ(outcomes["stale accepted"], 0);
  EXPECT_EQ(outcomes["accepted twice"], 0);
  EXPECT_GT(outcomes["batched"], 0);
  EXPECT_GT(outcomes["delta checked"], 0);
  EXPECT_GT(outcomes["chain pieces"], 0);
  EXPECT_EQ(outcomes["multi-trial tasks"] > 0, GetParam().task_trials > 1);
  // 0.01 of Singlepass: 10 training, 10 retrieval, 10 search and 20 RL trials per count.
  EXPECT_EQ(accepted.size(), 250u);
  for (const auto& [key, n] : accepted) EXPECT_EQ(n, 1) << key;

  // The same bytes as the local pool.
  absl::StatusOr<experiment::Experiment> e =
      experiment::Scaled(*experiment::ExperimentFromText(spec_text, plan_text, "spec"), 0.01);
  ASSERT_TRUE(e.ok());
  worker::PoolExecutor pool(*e, 2);
  absl::StatusOr<experiment::ExperimentRun> local = experiment::RunExperiment(*e, pool);
  ASSERT_TRUE(local.ok());
  // The job's running counts end at the totals, with the report's retrieval and search rates.
  const experiment::Report report = experiment::BuildReport(*e, *local);
  ASSERT_EQ(end->counts_size(), 4 * e->spec.opponent_counts_size());
  for (const mural::v1::Job::CountProgress& count : end->counts()) {
    const std::string phase = experiment::PhaseName(count.phase());
    EXPECT_EQ(count.done(), count.total()) << phase << " " << count.opponents();
    if (phase == "retrieval" || phase == "search") {
      EXPECT_DOUBLE_EQ(static_cast<double>(count.successes()) / count.done(),
                       report.success_rate.at(phase).at(count.opponents()))
          << phase << " " << count.opponents();
    }
    // RL's running curve ends at the count's totals and, at every round's end, is the
    // report's running success rate at that trial (within a round, pieces run at once).
    if (phase != "rl") {
      EXPECT_EQ(count.curve_size(), 0) << phase;
      continue;
    }
    ASSERT_GT(count.curve_size(), 0) << count.opponents();
    EXPECT_EQ(count.curve(count.curve_size() - 1).done(), count.done());
    EXPECT_EQ(count.curve(count.curve_size() - 1).successes(), count.successes());
    const std::vector<double>& curve = report.rl_curves.at(count.opponents());
    int checked = 0;
    for (const auto& point : count.curve()) {
      ASSERT_GE(point.done(), 1);
      ASSERT_LE(point.done(), static_cast<int>(curve.size()));
      if (point.done() % GetParam().rl_round_size != 0) continue;
      EXPECT_DOUBLE_EQ(static_cast<double>(point.successes()) / point.done(),
                       curve[point.done() - 1])
          << count.opponents() << " at " << point.done();
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
  EXPECT_GT(end->cases_size(), 0);
  EXPECT_EQ(end->eta_seconds(), 0);
  for (const auto& [name, text] : experiment::RunFiles(*e, *local)) {
    absl::StatusOr<std::string> got = c.Output(job->id(), name);
    ASSERT_TRUE(got.ok()) << name;
    EXPECT_EQ(*got, text) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Rounds, CoordinatorTest,
                         ::testing::Values(Sharding{1, 4, 1}, Sharding{5, 2, 3}),
                         [](const ::testing::TestParamInfo<Sharding>& p) {
                           return absl::StrCat("round", p.param.rl_round_size, "_rltask",
                                               p.param.rl_task_trials, "_task",
                                               p.param.task_trials);
                         });

// A lease that finds the queue empty waits (long poll) on a condition variable that
// queuing work signals: with an hour-long poll, the waiting leases come back with the
// job's first tasks (a wake that never came would hang until ctest's timeout).
TEST(CoordinatorLongPollTest, WaitingLeasesWakeWhenTasksAreQueued) {
  const std::string db = ::testing::TempDir() + "/coordinator_long_poll_test.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
  ASSERT_TRUE(store.ok());
  Coordinator::Options options;
  options.long_poll = absl::Hours(1);
  options.task_trials = 1;
  Coordinator c(store->get(), options);
  const std::string a = *c.Register("a"), b = *c.Register("b");
  std::vector<absl::StatusOr<std::vector<mural::v1::Task>>> got(2);
  std::thread first([&] { got[0] = c.Lease(a, 1); });
  std::thread second([&] { got[1] = c.Lease(b, 1); });
  // Ordering only: the leases are most likely waiting when the job's tasks are queued (if
  // not, they find them at once and the test still holds).
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_THAT(c.Submit(ReadFile("plans/experiments/singlepass.textpb"),
                       ReadFile("plans/library/singlepass.mpl"), 0.01),
              IsOk());
  first.join();
  second.join();
  for (const auto& tasks : got) {
    ASSERT_THAT(tasks, IsOk());
    EXPECT_EQ(tasks->size(), 1u);
  }
}

// A job never mixes backends: the worker that leases its first task fixes where its trials
// run (a Soccer Server here), workers of another backend (in-process) get none of its tasks,
// and the job keeps its backend across a restart of the coordinator.
TEST(CoordinatorBackendTest, AJobsTasksGoOnlyToTheBackendThatLeasedItsFirst) {
  const std::string db = ::testing::TempDir() + "/coordinator_backend_test.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
  ASSERT_TRUE(store.ok());
  Coordinator::Options options;
  options.long_poll = absl::Milliseconds(200);
  options.task_trials = 1;
  const std::string udp = "soccer-server mural sim serve --synch --port {port} --seed {seed}";
  int64_t id = 0;
  {
    Coordinator c(store->get(), options);
    const std::string local = *c.Register("local");  // no backend said: in-process
    const std::string remote = *c.Register("remote", 1, udp);
    absl::StatusOr<mural::v1::Job> job = c.Submit(ReadFile("plans/experiments/singlepass.textpb"),
                                                  ReadFile("plans/library/singlepass.mpl"), 0.01);
    ASSERT_THAT(job, IsOk());
    id = job->id();
    EXPECT_EQ(job->backend(), "");  // none yet
    absl::StatusOr<std::vector<mural::v1::Task>> first = c.Lease(remote, 1);
    ASSERT_THAT(first, IsOk());
    ASSERT_EQ(first->size(), 1u);
    EXPECT_EQ(c.GetJob(id)->backend(), udp);
    absl::StatusOr<std::vector<mural::v1::Task>> other = c.Lease(local, 4);
    ASSERT_THAT(other, IsOk());
    EXPECT_TRUE(other->empty()) << "an in-process worker got a task of a Soccer Server job";
    absl::StatusOr<std::vector<mural::v1::Task>> next = c.Lease(remote, 1);
    ASSERT_THAT(next, IsOk());
    EXPECT_EQ(next->size(), 1u);
    std::map<std::string, std::string> backends;
    for (const mural::v1::WorkerInfo& w : c.Workers()) backends[w.name()] = w.backend();
    EXPECT_EQ(backends["local"], "in-process");
    EXPECT_EQ(backends["remote"], udp);
  }
  Coordinator again(store->get(), options);
  ASSERT_TRUE(again.ResumeJobs().ok());
  EXPECT_EQ(again.GetJob(id)->backend(), udp);
  const std::string local = *again.Register("local");
  absl::StatusOr<std::vector<mural::v1::Task>> none = again.Lease(local, 4);
  ASSERT_THAT(none, IsOk());
  EXPECT_TRUE(none->empty());
  const std::string remote = *again.Register("remote", 1, udp);
  absl::StatusOr<std::vector<mural::v1::Task>> some = again.Lease(remote, 2);
  ASSERT_THAT(some, IsOk());
  EXPECT_FALSE(some->empty());
}

// A job that ended under an earlier coordinator is described from its stored spec and plan:
// name, plan, roles and opponent counts, which `mural job download --what rl` needs (a
// resumed Slurm job found none and failed "has no rl plans yet").
TEST(CoordinatorSubmitTest, AJobThatEndedBeforeThisProcessKeepsItsFacts) {
  const std::string db = ::testing::TempDir() + "/coordinator_ended_test.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
  ASSERT_TRUE(store.ok());
  JobRecord record;
  record.spec = ReadFile("plans/experiments/givengo.textpb") + "refine_rounds: 2\n";
  record.plan = ReadFile("plans/library/givengo.mpl");
  record.scale = 0.3;
  absl::StatusOr<int64_t> id = (*store)->CreateJob(record);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE((*store)->SetJobState(*id, experiment::JobState::JOB_STATE_DONE).ok());
  Coordinator c(store->get(), Coordinator::Options());
  ASSERT_TRUE(c.ResumeJobs().ok());  // a done job is not run again
  absl::StatusOr<mural::v1::Job> job = c.GetJob(*id);
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->state(), experiment::JobState::JOB_STATE_DONE);
  EXPECT_EQ(job->name(), "givengo");
  EXPECT_EQ(job->plan(), "Givengo");
  EXPECT_EQ(std::vector<std::string>(job->roles().begin(), job->roles().end()),
            (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(job->opponent_counts_size(), 5);
  EXPECT_EQ(job->refine_rounds(), 2);
}

TEST(CoordinatorSubmitTest, BadSubmissionsAreRefusedAndStoreNothing) {
  const std::string db = ::testing::TempDir() + "/coordinator_bad_test.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
  ASSERT_TRUE(store.ok());
  Coordinator c(store->get(), Coordinator::Options());
  const std::string spec = ReadFile("plans/experiments/singlepass.textpb");
  const std::string plan = ReadFile("plans/library/singlepass.mpl");
  EXPECT_THAT(c.Submit("name: 3 3", plan, 1),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("job (spec):1:")));
  EXPECT_THAT(c.Submit(spec, "(plan", 1),
              StatusIs(absl::StatusCode::kInvalidArgument, StartsWith("job (plan):1:")));
  EXPECT_THAT(c.Submit(spec, plan, -1),
              StatusIs(absl::StatusCode::kInvalidArgument, "scale must be in (0, 100], not -1"));
  EXPECT_THAT(c.Submit(std::string(2 << 20, ' '), plan, 1),
              StatusIs(absl::StatusCode::kInvalidArgument,
                       StartsWith("beyond the limits: the spec is over the limit of ")));
  EXPECT_TRUE(c.ListJobs()->empty());
  EXPECT_THAT(c.GetJob(1), StatusIs(absl::StatusCode::kNotFound, "no job 1"));
  EXPECT_THAT(c.Lease("w", 0),
              StatusIs(absl::StatusCode::kInvalidArgument, "max_tasks must be in 1..256"));
  EXPECT_THAT(c.Renew({5, 1, 5, "w"}),
              StatusIs(absl::StatusCode::kNotFound, HasSubstr(": register again")));
  EXPECT_THAT(c.Plan("sha256:nope"), StatusIs(absl::StatusCode::kNotFound, StartsWith("no plan ")));
}

}  // namespace
}  // namespace mural::coordinator
