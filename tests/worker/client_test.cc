// The worker client (worker/client.h) against a real coordinator behind a real gRPC server
// on loopback. The coordinator's clock and the client's sleep are the test's: a lease lapses
// when the test moves the clock, and the coordinator is away exactly while the test says.
#include "worker/client.h"

#include <filesystem>
#include <thread>

#include "absl/strings/str_cat.h"
#include "coordinator/coordinator.h"
#include "coordinator/service.h"
#include "experiment/report.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "worker/pool_executor.h"

namespace mural::worker {
namespace {

using ::mural::testing::ReadFile;

constexpr char kWorkerToken[] = "worker-token-for-tests-0123456789";

coordinator::Coordinator::Options With(absl::Duration lease, int task_trials, int rl_task_trials) {
  coordinator::Coordinator::Options o;
  o.lease = lease;
  o.task_trials = task_trials;
  o.rl_task_trials = rl_task_trials;
  return o;
}

// A coordinator on a ManualClock with its worker service on 127.0.0.1 (a free port, the
// same one again after a restart).
class LocalCoordinator {
 public:
  explicit LocalCoordinator(const std::string& name, coordinator::Coordinator::Options options) {
    const std::string db = ::testing::TempDir() + "/client_" + name + ".db";
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
    store_ = *coordinator::Store::Open(db);
    options.clock = &clock;
    coordinator_ = std::make_unique<coordinator::Coordinator>(store_.get(), options);
    service_ = std::make_unique<coordinator::WorkerServiceImpl>(
        coordinator_.get(), coordinator::Tokens{"user-token-for-tests-0123456789", kWorkerToken});
    Start();
  }
  ~LocalCoordinator() { Stop(); }

  void Start() {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:" + std::to_string(port_),
                             grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
  }
  void Stop() {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    server_.reset();
  }
  bool serving() const { return server_ != nullptr && port_ > 0; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

  std::unique_ptr<WorkerClient> Client(std::function<void(absl::Duration)> sleep,
                                       std::atomic<bool>* stop, int threads = 1) {
    auto channel = grpc::CreateChannel("127.0.0.1:" + std::to_string(port_),
                                       grpc::InsecureChannelCredentials());
    return std::make_unique<WorkerClient>(mural::v1::WorkerService::NewStub(channel),
                                          WorkerClient::Options{.token = kWorkerToken,
                                                                .name = "test",
                                                                .threads = threads,
                                                                .sleep = std::move(sleep),
                                                                .stop = stop});
  }
  coordinator::Coordinator& c() { return *coordinator_; }
  coordinator::Store& store() { return *store_; }
  ManualClock clock;

 private:
  std::unique_ptr<coordinator::Store> store_;
  std::unique_ptr<coordinator::Coordinator> coordinator_;
  std::unique_ptr<coordinator::WorkerServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

const std::string& Spec() { return testing::SinglepassSpec(); }
const std::string& PlanText() { return testing::SinglepassPlan(); }

void NoSleep(absl::Duration) {}

// Leases batches until at least `n` tasks are held (at most 50 tries); the tasks held.
std::vector<mural::v1::Task> LeaseAtLeast(WorkerClient& w, size_t n) {
  int idle = 0;
  std::vector<mural::v1::Task> tasks;
  for (int i = 0; i < 50 && tasks.size() < n; ++i) {
    for (mural::v1::Task& t : w.LeaseBatch(&idle)) tasks.push_back(std::move(t));
  }
  return tasks;
}

// Every lease a batch brought is renewed while the tasks before it run: a trial on a real
// Soccer Server takes seconds, and a batch of 8 of them outlasts a lease. The renewer used to
// renew only the task running, and the ones queued behind it lapsed.
TEST(WorkerClientTest, TheLeasesQueuedBehindTheRunningTaskAreRenewedToo) {
  LocalCoordinator lc("queued_renewal", With(absl::Seconds(20), 1, 200));
  ASSERT_TRUE(lc.serving());
  ASSERT_TRUE(lc.c().Submit(Spec(), PlanText(), 0.01).ok());
  std::atomic<bool> stop{false};
  std::unique_ptr<WorkerClient> w = lc.Client(NoSleep, &stop);
  ASSERT_TRUE(w->Register());
  const std::vector<mural::v1::Task> tasks = LeaseAtLeast(*w, 2);
  ASSERT_GE(tasks.size(), 2u);
  for (int k = 0; k < 3; ++k) {  // 45 s of the first task, renewals every 15 s
    lc.clock.Advance(absl::Seconds(15));
    w->RenewHeld();
  }
  absl::StatusOr<WorkerClient::Results> last = w->RunTask(tasks.back());
  ASSERT_TRUE(last.ok());
  w->Report({{tasks.back(), *last}});
  EXPECT_EQ(w->counters().leases_lost, 0);
  EXPECT_EQ(w->counters().results_accepted, 1);
}

// A lease that lapsed is not this worker's any more: its report is refused once and not
// retried, and a lease the renewer found lost is not sent at all.
TEST(WorkerClientTest, ALeaseLostBeforeItsReportIsDroppedNotRetried) {
  LocalCoordinator lc("lease_loss", With(absl::Seconds(20), 1, 200));
  ASSERT_TRUE(lc.serving());
  ASSERT_TRUE(lc.c().Submit(Spec(), PlanText(), 0.01).ok());
  std::atomic<bool> stop{false};
  std::unique_ptr<WorkerClient> w = lc.Client(NoSleep, &stop);
  ASSERT_TRUE(w->Register());
  const std::vector<mural::v1::Task> tasks = LeaseAtLeast(*w, 2);
  ASSERT_GE(tasks.size(), 2u);
  absl::StatusOr<WorkerClient::Results> first = w->RunTask(tasks[0]);
  absl::StatusOr<WorkerClient::Results> second = w->RunTask(tasks[1]);
  ASSERT_TRUE(first.ok() && second.ok());
  lc.clock.Advance(absl::Seconds(21));  // both leases lapse
  w->Report({{tasks[0], *first}});      // sent, and refused: a stale lease
  EXPECT_EQ(w->counters().leases_lost, 1);
  EXPECT_EQ(w->counters().report_retries, 0);
  w->RenewHeld();                    // the second is found lost by its renewal
  w->Report({{tasks[1], *second}});  // so it is not sent
  EXPECT_EQ(w->counters().leases_lost, 2);
  EXPECT_EQ(w->counters().results_accepted, 0);
  EXPECT_EQ(*lc.store().ResultCount(1), 0);
}

// The coordinator goes away with a result unreported: the client keeps it and retries after
// each backoff; once the coordinator is back (on its second backoff here) the result is
// taken, once.
TEST(WorkerClientTest, AReportWaitsOutTheCoordinatorsAbsenceAndIsTakenOnItsReturn) {
  LocalCoordinator lc("report_retry", With(absl::Seconds(20), 1, 200));
  ASSERT_TRUE(lc.serving());
  ASSERT_TRUE(lc.c().Submit(Spec(), PlanText(), 0.01).ok());
  std::atomic<bool> stop{false};
  int backoffs = 0;
  std::unique_ptr<WorkerClient> w = lc.Client(
      [&](absl::Duration) {
        if (++backoffs == 2) lc.Start();  // back on the same port
        // gRPC reconnects on its own schedule: real naps, so the retries do not spin.
        if (backoffs > 2) absl::SleepFor(absl::Milliseconds(50));
      },
      &stop);
  ASSERT_TRUE(w->Register());
  int idle = 0;
  std::vector<mural::v1::Task> tasks;
  for (int i = 0; i < 50 && tasks.empty(); ++i) tasks = w->LeaseBatch(&idle);
  ASSERT_FALSE(tasks.empty());
  absl::StatusOr<WorkerClient::Results> r = w->RunTask(tasks[0]);
  ASSERT_TRUE(r.ok());
  lc.Stop();
  w->Report({{tasks[0], *r}});
  EXPECT_GE(backoffs, 2);
  EXPECT_GE(w->counters().report_retries, 2);
  EXPECT_EQ(w->counters().results_accepted, 1);
  EXPECT_EQ(w->counters().leases_lost, 0);
  EXPECT_EQ(*lc.store().ResultCount(1), 1);
}

// RL chains in tasks of one trial: each next plan version reaches the worker as a delta
// (the previous round's counts), and the worker makes it from the base it holds instead of
// fetching it. The job's files are the bytes of the same experiment run locally, so every
// version it made was the coordinator's.
TEST(WorkerClientTest, RLVersionsAreMadeFromDeltasAndTheJobGivesTheLocalBytes) {
  LocalCoordinator lc("deltas", With(absl::Seconds(20), 8, 1));
  ASSERT_TRUE(lc.serving());
  absl::StatusOr<mural::v1::Job> job = lc.c().Submit(Spec(), PlanText(), 0.01);
  ASSERT_TRUE(job.ok()) << job.status();
  std::atomic<bool> stop{false};
  std::unique_ptr<WorkerClient> w =
      lc.Client([](absl::Duration d) { absl::SleepFor(d); }, &stop, /*threads=*/2);
  ASSERT_TRUE(w->Register());
  std::thread serve([&] { w->Serve(); });
  experiment::JobState state = experiment::JobState::JOB_STATE_UNSPECIFIED;
  for (int i = 0; i < 1200 && !experiment::IsTerminal(state); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    state = lc.c().GetJob(job->id())->state();
  }
  stop = true;
  serve.join();
  ASSERT_EQ(state, experiment::JobState::JOB_STATE_DONE) << lc.c().GetJob(job->id())->reason();
  const WorkerClient::Counters n = w->counters();
  EXPECT_GT(n.plans_from_deltas, 0);
  EXPECT_GT(n.plans_fetched, 0);  // the skeletal and merged plans, and each chain's first
  EXPECT_EQ(n.leases_lost, 0);
  // The spec came once for the job's 250 trials, as a message, scaled by the coordinator.
  EXPECT_EQ(n.specs_fetched, 1);
  absl::StatusOr<mural::v1::ExperimentSpec> spec = lc.c().JobSpec(job->id());
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->training_trials(), 10);  // Singlepass's 1000 x 0.01
  EXPECT_EQ(lc.c().JobSpec(job->id() + 1).status(),
            absl::NotFoundError(absl::StrCat("no running job ", job->id() + 1)));

  absl::StatusOr<experiment::Experiment> e =
      experiment::Scaled(*experiment::ExperimentFromText(Spec(), PlanText(), "x"), 0.01);
  ASSERT_TRUE(e.ok());
  PoolExecutor pool(*e, 2);
  absl::StatusOr<experiment::ExperimentRun> local = experiment::RunExperiment(*e, pool);
  ASSERT_TRUE(local.ok()) << local.status();
  for (const auto& [name, text] : experiment::RunFiles(*e, *local)) {
    absl::StatusOr<std::string> remote = lc.c().Output(job->id(), name);
    ASSERT_TRUE(remote.ok()) << name;
    EXPECT_EQ(*remote, text) << name;
  }
}

// --exit-when-idle: nobody sets the stop flag; the worker stops by itself once the queue
// has been empty for the whole window after the job, having run and reported the job's
// trials (a worker that never stopped would hang this test until ctest's timeout).
TEST(WorkerClientTest, AWorkerWithExitWhenIdleStopsByItselfOnceTheQueueStaysEmpty) {
  LocalCoordinator lc("idle", With(absl::Seconds(20), 8, 200));
  ASSERT_TRUE(lc.serving());
  absl::StatusOr<mural::v1::Job> job = lc.c().Submit(Spec(), PlanText(), 0.01);
  ASSERT_TRUE(job.ok()) << job.status();
  std::atomic<bool> stop{false};
  auto channel = grpc::CreateChannel(lc.address(), grpc::InsecureChannelCredentials());
  WorkerClient w(mural::v1::WorkerService::NewStub(channel), {.token = kWorkerToken,
                                                              .name = "idle",
                                                              .threads = 2,
                                                              .stop = &stop,
                                                              .exit_when_idle = absl::Seconds(5)});
  ASSERT_TRUE(w.Register());
  w.Serve();  // returns by itself
  EXPECT_TRUE(stop);
  absl::StatusOr<mural::v1::Job> now = lc.c().GetJob(job->id());
  ASSERT_TRUE(now.ok());
  EXPECT_EQ(now->state(), experiment::JobState::JOB_STATE_DONE) << now->reason();
  EXPECT_EQ(w.counters().leases_lost, 0);
  EXPECT_GT(w.counters().results_accepted, 0);
}

}  // namespace
}  // namespace mural::worker
