// One conformance suite for every experiment::Executor (experiment/driver.h), so the driver
// can count on one contract whichever runs its trials (DESIGN §2: "same driver, same order,
// same bytes out"):
//   * a deterministic fake, whose results are a pure function of the request (plan state
//     included), so the contract checks run without the simulator;
//   * worker::PoolExecutor, threads on this machine;
//   * the coordinator's RemoteExecutor: a real Coordinator, its gRPC services on loopback
//     port 0, and real worker::WorkerClient threads leasing, running and reporting.
// Each must give its reference's results byte for byte (experiment::ToProto, serialized; the
// reference is the plain pool, one thread, requests in order, or FakeTrial in a loop for the
// fake), call done(i) once per request and never two at once, run chains whose rounds see
// the rounds before and end with RunChainRounds' plans, and fail a batch it cannot run.
//
// RemoteExecutor is Coordinator's private class, made only by a job's own thread
// (Coordinator::RunJob in coordinator.cc, over the job's JobRun), so the narrowest honest way
// to drive it is a submitted job: the driver asks it the same requests it asks the pool for
// the same spec, and the job's stored per-trial results, its progress (the driver's count of
// done calls) and its output files are compared with the pool's. What a job never asks (a
// hand-made batch, a chain from another start, an empty batch) is skipped for it, saying why.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/synchronization/mutex.h"
#include "base/clock.h"
#include "base/random.h"
#include "coordinator/coordinator.h"
#include "coordinator/service.h"
#include "experiment/driver.h"
#include "experiment/report.h"
#include "experiment/spec.h"
#include "experiment/trial_result.h"
#include "gmock/gmock.h"
#include "google/protobuf/text_format.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "mural/v1/cluster.grpc.pb.h"
#include "plans/printer.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"
#include "worker/client.h"
#include "worker/pool_executor.h"

namespace mural::experiment {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

// Singlepass with its five opponent counts and a few trials each: small enough for the
// sanitizer builds, yet every phase and both kinds of remote RL task occur (several rounds in
// one task; a round cut into tasks), and the merged plan has cases enough that chains in
// rounds of 1, 2 and 3 give different RL results (RoundSizesShowInTheResults).
std::string SpecText(int rl_round_size) {
  mural::v1::ExperimentSpec spec;
  EXPECT_TRUE(google::protobuf::TextFormat::ParseFromString(testing::SinglepassSpec(), &spec));
  spec.set_training_trials(16);
  spec.set_test_trials(2);
  spec.set_rl_trials(16);
  spec.set_rl_round_size(rl_round_size);
  std::string text;
  EXPECT_TRUE(google::protobuf::TextFormat::PrintToString(spec, &text));
  return text;
}

// The trials the driver asks for SpecText's spec, per phase: 5 counts x (16, 2, 2, 16).
const std::map<Phase, int> kTrialsPerPhase = {{Phase::PHASE_TRAIN, 80},
                                              {Phase::PHASE_RETRIEVAL, 10},
                                              {Phase::PHASE_SEARCH, 10},
                                              {Phase::PHASE_RL, 80}};
constexpr size_t kTrials = 180;

std::string Bytes(const TrialResult& r) { return ToProto(r).SerializeAsString(); }

// The fake's trial: a pure function of the request, the plans' counts included, so a chain
// that applied its results out of order, or to the wrong round, gives other results. The
// error is the pool's (worker::RunRequest) for a phase with no mode.
absl::StatusOr<TrialResult> FakeTrial(const TrialRequest& q) {
  if (q.phase < Phase::PHASE_TRAIN || q.phase > Phase::PHASE_RL) {
    return absl::InvalidArgumentError(absl::StrCat("a trial of no known phase (", q.phase, ")"));
  }
  uint64_t h = SplitMix64(SplitMix64(SplitMix64(q.phase) ^ q.opponents) ^ q.index);
  for (const plans::Plan* p : q.plans) {
    h = SplitMix64(h ^ (static_cast<uint64_t>(p->success) << 32) ^
                   static_cast<uint64_t>(p->failure));
  }
  TrialResult r;
  r.success = true;
  r.cycles = 1 + static_cast<int>(h % 200);
  for (size_t m = 0; m < q.plans.size(); ++m) {
    AgentResult& a = r.agents.emplace_back();
    a.role = absl::StrCat("member ", m);
    a.success = ((h >> (8 + 2 * m)) & 3) != 0;  // 3 in 4
    a.steps.push_back({1, a.success, std::nullopt});
    r.success = r.success && a.success;
  }
  return r;
}

// FakeTrial over a batch, and finishing it out of request order: two threads take the
// requests from the last to the first. The first failure (in time) fails the batch, as in
// the pool.
class FakeExecutor : public Executor {
 public:
  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    const size_t n = requests.size();
    std::vector<TrialResult> out(n);
    std::atomic<size_t> taken{0};
    absl::Mutex mu;  // serializes done, guards failure
    absl::Status failure;
    auto work = [&] {
      for (size_t t = taken++; t < n; t = taken++) {
        const size_t i = n - 1 - t;
        absl::StatusOr<TrialResult> r = FakeTrial(requests[i]);
        absl::MutexLock lock(&mu);
        if (!r.ok()) {
          if (failure.ok()) failure = r.status();
          continue;
        }
        out[i] = *std::move(r);
        if (done) done(i);
      }
    };
    std::thread other(work);
    work();
    other.join();
    if (!failure.ok()) return failure;
    return out;
  }
};

// The fake's reference: FakeTrial in request order, in the calling thread.
class FakeLoop : public Executor {
 public:
  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    std::vector<TrialResult> out;
    for (size_t i = 0; i < requests.size(); ++i) {
      absl::StatusOr<TrialResult> r = FakeTrial(requests[i]);
      if (!r.ok()) return r.status();
      out.push_back(*std::move(r));
      if (done) done(i);
    }
    return out;
  }
};

// Forwards every call to an executor and checks its contract as it happens: done(i) only
// for i within the call, once each, never while another done of the call runs, never after
// the call returned; on success one result per request and every request done.
class CheckedExecutor : public Executor {
 public:
  explicit CheckedExecutor(Executor& inner) : inner_(inner) {}

  absl::StatusOr<std::vector<TrialResult>> Run(const std::vector<TrialRequest>& requests,
                                               const std::function<void(size_t)>& done) override {
    auto call = std::make_shared<Call>(requests.size());
    absl::StatusOr<std::vector<TrialResult>> out = inner_.Run(requests, Watch(call, done));
    Finish(*call, out.ok() ? out->size() : 0, out.ok(), &runs_);
    return out;
  }
  absl::StatusOr<ChainRun> RunChain(const ChainSegment& segment,
                                    const std::function<void(size_t)>& done) override {
    auto call = std::make_shared<Call>(static_cast<size_t>(segment.end - segment.first));
    absl::StatusOr<ChainRun> out = inner_.RunChain(segment, Watch(call, done));
    if (out.ok()) {
      EXPECT_EQ(out->plans.size(), segment.plans.size());
    }
    Finish(*call, out.ok() ? out->results.size() : 0, out.ok(), &chains_);
    return out;
  }

  int runs() {
    absl::MutexLock lock(&mu_);
    return runs_;
  }
  int chains() {
    absl::MutexLock lock(&mu_);
    return chains_;
  }
  // How often each request of the last call finished was done.
  std::vector<int> last_done() {
    absl::MutexLock lock(&mu_);
    return last_done_;
  }

 private:
  struct Call {
    explicit Call(size_t n) : times(n) {}
    std::vector<std::atomic<int>> times;
    std::atomic<int> inside{0};
    std::atomic<bool> returned{false};
  };

  // `call` is shared: an executor that kept the callback past its call must find it.
  static std::function<void(size_t)> Watch(std::shared_ptr<Call> call,
                                           const std::function<void(size_t)>& done) {
    return [call, &done](size_t i) {
      if (call->returned) {
        ADD_FAILURE() << "done(" << i << ") after its call returned";
        return;
      }
      if (call->inside.fetch_add(1) != 0) ADD_FAILURE() << "done(" << i << ") beside another";
      if (i >= call->times.size()) {
        ADD_FAILURE() << "done(" << i << ") in a call of " << call->times.size();
      } else if (call->times[i].fetch_add(1) != 0) {
        ADD_FAILURE() << "done(" << i << ") twice";
      }
      if (done) done(i);
      call->inside.fetch_sub(1);
    };
  }

  void Finish(Call& call, size_t results, bool ok, int* calls) {
    call.returned = true;
    std::vector<int> times;
    for (const std::atomic<int>& t : call.times) times.push_back(t.load());
    if (ok) {
      EXPECT_EQ(results, times.size());
      for (size_t i = 0; i < times.size(); ++i) EXPECT_EQ(times[i], 1) << "done(" << i << ")";
    }
    absl::MutexLock lock(&mu_);
    ++*calls;
    last_done_ = std::move(times);
  }

  Executor& inner_;
  absl::Mutex mu_;
  int runs_ ABSL_GUARDED_BY(mu_) = 0;
  int chains_ ABSL_GUARDED_BY(mu_) = 0;
  std::vector<int> last_done_ ABSL_GUARDED_BY(mu_);
};

// What a whole experiment gave: every trial's result as bytes, the output files (the
// merged plan, each chain's ending plans in PrintPlan's form, the report), and the done
// calls per phase as the driver's progress counted them.
struct Observed {
  std::map<std::tuple<Phase, int, int>, std::string> results;  // (phase, count, index) ->
  std::map<std::string, std::string> files;                    // RunFiles: name -> text
  std::map<Phase, int> done;
};

// The one place the driver is called (on an experiment Scaled where it was made).
absl::StatusOr<ExperimentRun> RunDriver(const Experiment& e, Executor& executor,
                                        std::map<Phase, int>* done) {
  return RunExperiment(e, executor, [done](Phase p, int d, int) {
    (*done)[p] = std::max((*done)[p], d);  // progress calls are serialized by the driver
  });
}

Observed ObserveRun(const Experiment& e, Executor& executor) {
  Observed o;
  absl::StatusOr<ExperimentRun> run = RunDriver(e, executor, &o.done);
  EXPECT_THAT(run, IsOk());
  if (!run.ok()) return o;
  for (const auto& [phase, by_count] : run->results) {
    for (const auto& [k, results] : by_count) {
      for (size_t i = 0; i < results.size(); ++i) {
        o.results[{phase, k, static_cast<int>(i)}] = Bytes(results[i]);
      }
    }
  }
  for (auto& [name, text] : RunFiles(e, *run)) o.files[name] = std::move(text);
  return o;
}

void ExpectSameBytes(const Observed& got, const Observed& want) {
  EXPECT_EQ(got.results.size(), want.results.size());
  for (const auto& [key, bytes] : want.results) {
    const auto& [phase, k, index] = key;
    auto it = got.results.find(key);
    ASSERT_NE(it, got.results.end()) << PhaseName(phase) << " " << k << " #" << index;
    EXPECT_EQ(it->second, bytes) << PhaseName(phase) << " " << k << " #" << index;
  }
  EXPECT_EQ(got.files.size(), want.files.size());
  for (const auto& [name, text] : want.files) {
    auto it = got.files.find(name);
    ASSERT_NE(it, got.files.end()) << name;
    EXPECT_EQ(it->second, text) << name;
  }
  EXPECT_EQ(got.done, want.done);
}

// The driver over an executor the test can reach, every call of it checked.
Observed ObserveChecked(const Experiment& e, Executor& subject) {
  CheckedExecutor checked(subject);
  Observed o = ObserveRun(e, checked);
  EXPECT_GE(checked.runs(), 2);                                // training; retrieval and search
  EXPECT_EQ(checked.chains(), e.spec.opponent_counts_size());  // a chain per count
  return o;
}

// --- the backends: what is under test, and the reference its results must equal ---------

class Backend {
 public:
  virtual ~Backend() = default;
  // The executor under test, when the test can call it; null for the remote, which only a
  // job's driver calls.
  virtual Executor* direct() = 0;
  virtual Executor& reference() = 0;
  // The driver's requests for the spec through the executor under test.
  virtual Observed Observe(const Experiment& e, const std::string& spec_text) = 0;
};

class FakeBackend : public Backend {
 public:
  Executor* direct() override { return &subject_; }
  Executor& reference() override { return reference_; }
  Observed Observe(const Experiment& e, const std::string&) override {
    return ObserveChecked(e, subject_);
  }

 private:
  FakeExecutor subject_;
  FakeLoop reference_;
};

// Three threads on two cores: trials finish in any order.
class PoolBackend : public Backend {
 public:
  explicit PoolBackend(const Experiment& e) : subject_(e, 3), reference_(e, 1) {}
  Executor* direct() override { return &subject_; }
  Executor& reference() override { return reference_; }
  Observed Observe(const Experiment& e, const std::string&) override {
    return ObserveChecked(e, subject_);
  }

 private:
  worker::PoolExecutor subject_;
  worker::PoolExecutor reference_;
};

constexpr char kUserToken[] = "user-token-for-conformance-0123456789";
constexpr char kWorkerToken[] = "worker-token-for-conformance-0123456789";

// A Coordinator on a ManualClock (no lease lapses unless the test moves it, however slowly a
// sanitized build runs a task) with its worker and user services on 127.0.0.1, a free port.
// Observe starts two WorkerClients of one thread each, so a batch's tasks may go to either
// and arrive in any order.
class RemoteBackend : public Backend {
 public:
  explicit RemoteBackend(const Experiment& e, int max_attempts = 5) : reference_(e, 1) {
    const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string db = absl::StrCat(::testing::TempDir(), "/conformance_",
                                        absl::StrReplaceAll(t->name(), {{"/", "_"}}), ".db");
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
    absl::StatusOr<std::unique_ptr<coordinator::Store>> store = coordinator::Store::Open(db);
    EXPECT_THAT(store, IsOk());
    if (!store.ok()) return;
    store_ = *std::move(store);
    coordinator::Coordinator::Options o;
    o.clock = &clock_;
    o.max_attempts = max_attempts;
    o.long_poll = absl::Milliseconds(100);  // idle workers notice the stop sooner
    o.task_trials = 2;                      // a batch is several tasks
    o.rl_task_trials = 2;  // rounds of 1: two per task; rounds of 3: cut into tasks of 2 and 1
    coordinator_ = std::make_unique<coordinator::Coordinator>(store_.get(), o);
    const coordinator::Tokens tokens{kUserToken, kWorkerToken};
    worker_service_ = std::make_unique<coordinator::WorkerServiceImpl>(coordinator_.get(), tokens);
    user_service_ = std::make_unique<coordinator::UserServiceImpl>(coordinator_.get(), tokens);
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(worker_service_.get());
    builder.RegisterService(user_service_.get());
    server_ = builder.BuildAndStart();
  }
  ~RemoteBackend() override {
    stop_ = true;  // the workers finish what they hold (nothing, once the job ended)
    for (std::thread& t : serving_) t.join();
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    coordinator_.reset();  // joins the job threads before the store goes
  }

  Executor* direct() override { return nullptr; }
  Executor& reference() override { return reference_; }
  bool serving() const { return server_ != nullptr && port_ > 0; }
  coordinator::Coordinator& c() { return *coordinator_; }
  ManualClock& clock() { return clock_; }
  std::shared_ptr<grpc::Channel> Channel() {
    return grpc::CreateChannel(absl::StrCat("127.0.0.1:", port_),
                               grpc::InsecureChannelCredentials());
  }

  void StartWorkers(int n) {
    for (int w = 0; w < n; ++w) {
      auto client = std::make_unique<worker::WorkerClient>(
          mural::v1::WorkerService::NewStub(Channel()),
          worker::WorkerClient::Options{.token = kWorkerToken,
                                        .name = absl::StrCat("conformance-", w),
                                        .threads = 1,
                                        .stop = &stop_});
      ASSERT_TRUE(client->Register());
      serving_.emplace_back([c = client.get()] { c->Serve(); });
      workers_.push_back(std::move(client));
    }
  }

  // The job as WatchJob streams it (`mural job submit --wait`'s wait), at its end.
  mural::v1::Job WatchToTheEnd(int64_t id) {
    auto stub = mural::v1::UserService::NewStub(Channel());
    grpc::ClientContext ctx;
    ctx.AddMetadata("authorization", absl::StrCat("Bearer ", kUserToken));
    mural::v1::WatchJobRequest req;
    req.set_id(id);
    std::unique_ptr<grpc::ClientReader<mural::v1::Job>> reader = stub->WatchJob(&ctx, req);
    mural::v1::Job job, last;
    while (reader->Read(&job)) last = job;
    const grpc::Status s = reader->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
    return last;
  }

  // Through RemoteExecutor: a job. Its stored results are what the workers reported, as they
  // reported them.
  Observed Observe(const Experiment& e, const std::string& spec_text) override {
    Observed o;
    EXPECT_TRUE(serving());
    if (!serving()) return o;
    StartWorkers(2);
    absl::StatusOr<mural::v1::Job> job = c().Submit(spec_text, testing::SinglepassPlan(), 1);
    EXPECT_THAT(job, IsOk());
    if (!job.ok()) return o;
    const mural::v1::Job end = WatchToTheEnd(job->id());
    EXPECT_EQ(end.state(), JobState::JOB_STATE_DONE) << end.reason();
    for (const mural::v1::Job::PhaseProgress& p : end.progress()) {
      EXPECT_EQ(p.done(), p.total()) << PhaseName(p.phase());
      o.done[p.phase()] = p.done();
    }
    // Arrivals per phase and count, as the executor itself counted them: each slot once.
    for (const mural::v1::Job::CountProgress& n : end.counts()) {
      EXPECT_EQ(n.done(), n.total()) << PhaseName(n.phase()) << " " << n.opponents();
    }
    absl::StatusOr<std::map<coordinator::ResultKey, std::string>> stored =
        store_->Results(job->id());
    EXPECT_THAT(stored, IsOk());
    if (stored.ok()) {
      for (const auto& [key, bytes] : *stored) {
        o.results[{key.phase, key.opponents, key.index}] = bytes;
      }
    }
    std::vector<std::string> names = {"merged.mpl", "report.json", "report.md", "curves.svg"};
    for (int k : e.spec.opponent_counts()) {
      for (const mural::v1::RoleStart& m : e.spec.team()) {
        names.push_back(absl::StrCat("rl-", m.role(), "-", k, "opp.mpl"));
      }
    }
    for (const std::string& name : names) {
      absl::StatusOr<std::string> text = c().Output(job->id(), name);
      EXPECT_THAT(text, IsOk()) << name;
      if (text.ok()) o.files[name] = *std::move(text);
    }
    return o;
  }

 private:
  worker::PoolExecutor reference_;
  ManualClock clock_;
  std::unique_ptr<coordinator::Store> store_;
  std::unique_ptr<coordinator::Coordinator> coordinator_;
  std::unique_ptr<coordinator::WorkerServiceImpl> worker_service_;
  std::unique_ptr<coordinator::UserServiceImpl> user_service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::vector<std::unique_ptr<worker::WorkerClient>> workers_;
  std::vector<std::thread> serving_;
};

enum class Kind { kFake, kPool, kRemote };

std::string KindName(Kind kind) {
  switch (kind) {
    case Kind::kFake:
      return "Fake";
    case Kind::kPool:
      return "Pool";
    case Kind::kRemote:
      return "Remote";
  }
  return "?";
}
void PrintTo(Kind kind, std::ostream* os) { *os << KindName(kind); }

class ExecutorConformanceTest : public ::testing::TestWithParam<Kind> {
 protected:
  void Load(int rl_round_size) {
    spec_text_ = SpecText(rl_round_size);
    absl::StatusOr<Experiment> e =
        Scaled(*ExperimentFromText(spec_text_, testing::SinglepassPlan(), "conformance"), 1);
    ASSERT_THAT(e, IsOk());
    e_ = *std::move(e);
  }

  std::unique_ptr<Backend> Make() {
    switch (GetParam()) {
      case Kind::kFake:
        return std::make_unique<FakeBackend>();
      case Kind::kPool:
        return std::make_unique<PoolBackend>(e_);
      case Kind::kRemote:
        return std::make_unique<RemoteBackend>(e_);
    }
    return nullptr;
  }

  // The driver's requests for the spec (training, then retrieval and search beside the
  // RL chains) through the backend, against the same through its reference.
  void ExpectTheReferenceBytes(int rl_round_size) {
    ASSERT_NO_FATAL_FAILURE(Load(rl_round_size));
    std::unique_ptr<Backend> backend = Make();
    const Observed want = ObserveRun(e_, backend->reference());
    ASSERT_EQ(want.done, kTrialsPerPhase);
    ASSERT_EQ(want.results.size(), kTrials);
    ExpectSameBytes(backend->Observe(e_, spec_text_), want);
  }

  std::vector<const plans::Plan*> Skeletal() const {
    return std::vector<const plans::Plan*>(e_.spec.team_size(), &e_.plan);
  }

  std::string spec_text_;
  Experiment e_;
};

INSTANTIATE_TEST_SUITE_P(Executors, ExecutorConformanceTest,
                         ::testing::Values(Kind::kFake, Kind::kPool, Kind::kRemote),
                         [](const ::testing::TestParamInfo<Kind>& info) {
                           return KindName(info.param);
                         });

constexpr char kNotFromAJob[] =
    "RemoteExecutor is Coordinator's private class, run only by a job's driver, which never "
    "asks this; its batches and chains are checked by the TheDriversTrials... cases";

// Training for every count in one batch, then retrieval and search interleaved in one batch
// beside a chain per count (rounds of 1: the dissertation's sequential run).
TEST_P(ExecutorConformanceTest, TheDriversTrialsGiveTheReferenceBytesInRoundsOfOne) {
  ExpectTheReferenceBytes(1);
}

// Rounds of 3 over chains of 10 (3 + 3 + 3 + 1): every trial of a round sees the same
// plans. The remote cuts each round of 3 into tasks of 2 and 1 that run at once.
TEST_P(ExecutorConformanceTest, TheDriversTrialsGiveTheReferenceBytesInRoundsOfThree) {
  ExpectTheReferenceBytes(3);
}

// Every phase and three counts mixed in one batch, indices descending: not an order the
// driver makes, so nothing may depend on it.
TEST_P(ExecutorConformanceTest, AMixedBatchComesBackInRequestOrder) {
  ASSERT_NO_FATAL_FAILURE(Load(1));
  std::unique_ptr<Backend> backend = Make();
  if (backend->direct() == nullptr) GTEST_SKIP() << kNotFromAJob;
  std::vector<TrialRequest> requests;
  for (int k : {3, 1, 5}) {
    for (Phase p :
         {Phase::PHASE_SEARCH, Phase::PHASE_TRAIN, Phase::PHASE_RL, Phase::PHASE_RETRIEVAL}) {
      requests.push_back({p, k, 1, Skeletal()});
    }
    requests.push_back({Phase::PHASE_TRAIN, k, 0, Skeletal()});
  }
  absl::StatusOr<std::vector<TrialResult>> want = backend->reference().Run(requests, nullptr);
  ASSERT_THAT(want, IsOk());
  CheckedExecutor checked(*backend->direct());
  absl::StatusOr<std::vector<TrialResult>> got = checked.Run(requests, nullptr);
  ASSERT_THAT(got, IsOk());
  ASSERT_EQ(got->size(), requests.size());
  for (size_t i = 0; i < requests.size(); ++i) {
    EXPECT_EQ(Bytes((*got)[i]), Bytes((*want)[i]))
        << i << ": " << PhaseName(requests[i].phase) << " " << requests[i].opponents;
  }
}

// A segment from trial 1 to 6 of count 3, each member from its own plan state: RunChain
// gives RunChainRounds' results over the reference and ends with its plans, in rounds of 1
// and of 3, and leaves the plans it was given as they were.
TEST_P(ExecutorConformanceTest, AChainSegmentEndsWithThePlansOfRunChainRounds) {
  ASSERT_NO_FATAL_FAILURE(Load(1));
  std::unique_ptr<Backend> backend = Make();
  if (backend->direct() == nullptr) GTEST_SKIP() << kNotFromAJob;
  plans::Plan reinforced = e_.plan;
  reinforced.success += 7;
  reinforced.failure += 2;
  const std::string printed[] = {plans::PrintPlan(e_.plan), plans::PrintPlan(reinforced)};
  for (int round : {1, 3}) {
    const ChainSegment segment{3, 1, 6, round, {&e_.plan, &reinforced}};
    absl::StatusOr<ChainRun> want =
        RunChainRounds(segment, [&](const std::vector<TrialRequest>& r, size_t) {
          return backend->reference().Run(r, nullptr);
        });
    ASSERT_THAT(want, IsOk());
    CheckedExecutor checked(*backend->direct());
    absl::StatusOr<ChainRun> got = checked.RunChain(segment, nullptr);
    ASSERT_THAT(got, IsOk());
    ASSERT_EQ(got->results.size(), 5u) << "rounds of " << round;
    for (size_t i = 0; i < got->results.size(); ++i) {
      EXPECT_EQ(Bytes(got->results[i]), Bytes(want->results[i]))
          << "trial " << 1 + i << ", rounds of " << round;
    }
    ASSERT_EQ(got->plans.size(), 2u);
    for (size_t m = 0; m < 2; ++m) {
      EXPECT_EQ(plans::PrintPlan(got->plans[m]), plans::PrintPlan(want->plans[m]))
          << "member " << m << ", rounds of " << round;
    }
    EXPECT_EQ(plans::PrintPlan(e_.plan), printed[0]);
    EXPECT_EQ(plans::PrintPlan(reinforced), printed[1]);
  }
}

TEST_P(ExecutorConformanceTest, AnEmptyBatchAndAnEmptyChainRunNothing) {
  ASSERT_NO_FATAL_FAILURE(Load(1));
  std::unique_ptr<Backend> backend = Make();
  if (backend->direct() == nullptr) GTEST_SKIP() << kNotFromAJob;
  CheckedExecutor checked(*backend->direct());
  int done = 0;
  absl::StatusOr<std::vector<TrialResult>> got = checked.Run({}, [&](size_t) { ++done; });
  ASSERT_THAT(got, IsOk());
  EXPECT_TRUE(got->empty());
  absl::StatusOr<ChainRun> chain =
      checked.RunChain({3, 4, 4, 2, Skeletal()}, [&](size_t) { ++done; });
  ASSERT_THAT(chain, IsOk());
  EXPECT_TRUE(chain->results.empty());
  ASSERT_EQ(chain->plans.size(), 2u);
  for (const plans::Plan& p : chain->plans) {
    EXPECT_EQ(plans::PrintPlan(p), plans::PrintPlan(e_.plan));
  }
  EXPECT_EQ(done, 0);
}

// The error contracts differ, by design:
//   * fake and pool: Run returns the trial's own error (INVALID_ARGUMENT naming the phase,
//     for a request whose phase has no mode) and no results; the failing request is never
//     done. (With several failures the pool returns the first in time, not in request order.)
//   * remote: a trial's error never reaches the driver as such. The worker logs it and drops
//     the task (WorkerClient::RunTask gives nothing back), the lease lapses, the task is
//     leased again up to max_attempts, then the batch ends ABORTED ("task N: A leases
//     expired without a result") and the job fails with that reason (the job keeps the
//     message, not the code). A job never asks for a phase without a mode, so here the test
//     is the worker that drops its task.
TEST_P(ExecutorConformanceTest, ARequestThatCannotRunFailsItsBatch) {
  ASSERT_NO_FATAL_FAILURE(Load(1));
  if (GetParam() != Kind::kRemote) {
    std::unique_ptr<Backend> backend = Make();
    CheckedExecutor checked(*backend->direct());
    const std::vector<TrialRequest> requests = {{Phase::PHASE_TRAIN, 1, 0, Skeletal()},
                                                {Phase::PHASE_UNSPECIFIED, 1, 0, Skeletal()},
                                                {Phase::PHASE_SEARCH, 3, 0, Skeletal()}};
    EXPECT_THAT(checked.Run(requests, nullptr),
                StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("no known phase (0)")));
    ASSERT_EQ(checked.last_done().size(), 3u);
    EXPECT_EQ(checked.last_done()[1], 0);
    return;
  }
  RemoteBackend cluster(e_, /*max_attempts=*/1);
  ASSERT_TRUE(cluster.serving());
  absl::StatusOr<mural::v1::Job> job = cluster.c().Submit(spec_text_, testing::SinglepassPlan(), 1);
  ASSERT_THAT(job, IsOk());
  auto stub = mural::v1::WorkerService::NewStub(cluster.Channel());
  auto authorize = [](grpc::ClientContext& ctx) {
    ctx.AddMetadata("authorization", absl::StrCat("Bearer ", kWorkerToken));
  };
  mural::v1::RegisterWorkerResponse registered;
  {
    grpc::ClientContext ctx;
    authorize(ctx);
    mural::v1::RegisterWorkerRequest req;
    req.set_name("drops-its-task");
    ASSERT_TRUE(stub->RegisterWorker(&ctx, req, &registered).ok());
  }
  mural::v1::LeaseTasksResponse leased;
  // Each LeaseTasks waits (long poll) for the job's first batch to be queued.
  for (int i = 0; i < 600 && leased.tasks_size() == 0; ++i) {
    grpc::ClientContext ctx;
    authorize(ctx);
    mural::v1::LeaseTasksRequest req;
    req.set_worker_id(registered.worker_id());
    req.set_max_tasks(1);
    ASSERT_TRUE(stub->LeaseTasks(&ctx, req, &leased).ok());
  }
  ASSERT_EQ(leased.tasks_size(), 1);
  cluster.clock().Advance(cluster.c().lease() + absl::Milliseconds(1));  // it lapses
  const mural::v1::Job end = cluster.WatchToTheEnd(job->id());
  EXPECT_EQ(end.state(), JobState::JOB_STATE_FAILED);
  EXPECT_THAT(end.reason(), HasSubstr(absl::StrCat("task ", leased.tasks(0).task(),
                                                   ": 1 leases expired without a result")));
}

// The simulated cases can fail: in SpecText's spec the round size shows in the RL results of
// the plain pool, so a chain the remote ran in other rounds (or on plans made wrong from
// deltas) would not give the reference bytes. Should a change to the simulator or the agents
// make two of these equal, SpecText needs other trial counts.
TEST(ReferenceTest, RoundSizesShowInTheResults) {
  std::map<int, std::string> rl;  // round size -> every RL result's bytes, in order
  for (int round : {1, 2, 3}) {
    absl::StatusOr<Experiment> e =
        Scaled(*ExperimentFromText(SpecText(round), testing::SinglepassPlan(), "conformance"), 1);
    ASSERT_THAT(e, IsOk());
    worker::PoolExecutor pool(*e, 1);
    const Observed o = ObserveRun(*e, pool);
    for (const auto& [key, bytes] : o.results) {
      if (std::get<0>(key) == Phase::PHASE_RL) rl[round] += bytes;
    }
  }
  EXPECT_NE(rl[1], rl[2]);
  EXPECT_NE(rl[2], rl[3]);
  EXPECT_NE(rl[1], rl[3]);
}

// The fake can catch a chain applied wrong: its results follow the plan state, so rounds of
// another size give other results.
TEST(FakeExecutorTest, ChainsInRoundsOfAnotherSizeGiveOtherResults) {
  absl::StatusOr<Experiment> e =
      Scaled(*ExperimentFromText(SpecText(1), testing::SinglepassPlan(), "conformance"), 1);
  ASSERT_THAT(e, IsOk());
  FakeLoop fake;
  std::vector<std::string> runs;
  for (int round : {1, 3}) {
    absl::StatusOr<ChainRun> chain =
        fake.RunChain({3, 0, 12, round, {&e->plan, &e->plan}}, nullptr);
    ASSERT_THAT(chain, IsOk());
    std::string bytes;
    for (const TrialResult& r : chain->results) bytes += Bytes(r);
    runs.push_back(bytes);
  }
  EXPECT_NE(runs[0], runs[1]);
}

}  // namespace
}  // namespace mural::experiment
