// The cluster with real processes on loopback: a coordinator and workers, each started and
// stopped by this test by its PID, jobs submitted with `mural job`. Whatever the number of
// workers, their crashes and stalls, or a coordinator killed and restarted, a job's plans
// and report are the bytes `mural run` writes for the same spec and scale. Every wait is
// bounded.
#include "tests/common/cluster.h"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "coordinator/store.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "mural/v1/cluster.grpc.pb.h"
#include "tests/common/files.h"
#include "tests/common/mural_process.h"

namespace mural {
namespace {

using testing::MuralProcess;
using testing::ReadFile;
using testing::WriteFile;

using testing::Cluster;

// What `mural run` writes for the spec and scale, into DIR.
std::string Reference(const std::string& dir, const std::string& spec, const std::string& scale) {
  const std::string out = dir + "/reference";
  MuralProcess p(MURAL_BIN, {"run", spec, "--scale", scale, "--threads", "2", "--out", out});
  EXPECT_EQ(p.Wait(), 0);
  return out;
}

void ExpectSameFiles(const std::string& reference, const std::string& got) {
  int compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(reference)) {
    const std::string name = entry.path().filename();
    EXPECT_EQ(ReadFile(entry.path()), ReadFile(got + "/" + name)) << name;
    ++compared;
  }
  EXPECT_GE(compared, 6);
}

constexpr const char* kSpec = "plans/experiments/singlepass.textpb";

// kSpec with its plan file made absolute and `extra` added, as DIR/specs/NAME; its path.
std::string SpecWith(const std::string& dir, const std::string& name, const std::string& extra) {
  std::string spec = ReadFile(kSpec);
  const std::string from = "plan_file: \"../library/singlepass.mpl\"";
  EXPECT_NE(spec.find(from), std::string::npos);
  spec.replace(
      spec.find(from), from.size(),
      "plan_file: \"" + std::filesystem::absolute("plans/library/singlepass.mpl").string() + "\"");
  std::filesystem::create_directories(dir + "/specs");
  WriteFile(dir + "/specs/" + name, spec + extra);
  return dir + "/specs/" + name;
}

TEST(ClusterTest, OneWorkerAndThreeWorkersGiveTheBytesOfMuralRun) {
  for (int n : {1, 3}) {
    Cluster c("workers" + std::to_string(n));
    // With 3 workers, tasks of several trials too: the bytes do not change.
    if (n == 3) c.coordinator_args = {"--task-trials", "4", "--rl-task-trials", "7"};
    ASSERT_TRUE(c.StartCoordinator());
    for (int i = 0; i < n; ++i) c.AddWorker();
    const std::string id = c.Submit(kSpec, "0.01");
    ASSERT_FALSE(id.empty());
    EXPECT_THAT(c.WaitForEnd(id), ::testing::HasSubstr(": done")) << n;
    ExpectSameFiles(Reference(c.dir(), kSpec, "0.01"), c.Fetch(id));
  }
}

TEST(ClusterTest, TokensAndRolesAreChecked) {
  Cluster c("tokens");
  ASSERT_TRUE(c.StartCoordinator());
  WriteFile(c.dir() + "/wrong.token", "not-a-token-anyone-knows-0123\n");
  {
    MuralProcess p = c.Job({"list"}, "wrong.token");
    EXPECT_EQ(p.Wait(), 1);
  }
  {
    MuralProcess p = c.Job({"list"}, "worker.token");  // a worker token on the user API
    EXPECT_EQ(p.Wait(), 1);
  }
  {
    MuralProcess p = c.Job({"list"}, "missing.token");
    EXPECT_EQ(p.Wait(), 2);
  }
  // A worker with the user token is refused at registration and exits.
  MuralProcess& w = c.AddWorker("user.token");
  EXPECT_EQ(w.Wait(), 1);
  // Nothing was stored by any of them.
  MuralProcess list = c.Job({"list"});
  EXPECT_EQ(list.Line(), "");
  EXPECT_EQ(list.Wait(), 0);
  // A scale out of range is refused by `mural job submit` itself (experiment::ParseScale),
  // before any RPC: a usage error.
  MuralProcess bad = c.Job({"submit", kSpec, "--scale", "1000"});
  EXPECT_EQ(bad.Wait(), 2);
}

// Token files that are not files (a FIFO, which blocked both daemons before; a directory)
// stop the daemons at once with exit 2.
TEST(ClusterTest, DaemonsRefuseTokenFilesThatAreNotFilesAtOnce) {
  Cluster c("token_fifo");
  const std::string fifo = c.dir() + "/token.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& token : {fifo, c.dir()}) {
    MuralProcess coordinator(COORDINATOR_BIN,
                             {"--listen", "127.0.0.1:0", "--db", c.db(), "--user-token-file", token,
                              "--worker-token-file", c.dir() + "/worker.token"});
    MuralProcess worker(WORKER_BIN, {"--coordinator", "127.0.0.1:1", "--token-file", token});
    for (MuralProcess* p : {&coordinator, &worker}) {
      const std::optional<int> code = p->WaitFor(std::chrono::seconds(10));
      if (!code) p->Kill();
      EXPECT_EQ(code, std::optional<int>(2)) << token;
    }
  }
}

// `mural job submit` sends the plan its spec's plan_file names, resolved against the spec
// file's directory (not the working directory): the coordinator gets that plan's text and
// never a path.
TEST(ClusterTest, SubmitSendsThePlanBesideTheSpec) {
  Cluster c("beside");
  ASSERT_TRUE(c.StartCoordinator());
  std::filesystem::create_directories(c.dir() + "/specs");
  std::string plan = ReadFile("plans/library/singlepass.mpl");
  ASSERT_NE(plan.find("(plan Singlepass"), std::string::npos);
  plan.replace(plan.find("(plan Singlepass"), 16, "(plan Besidepass");
  WriteFile(c.dir() + "/beside.mpl", plan);
  std::string spec = ReadFile(kSpec);
  const std::string from = "plan_file: \"../library/singlepass.mpl\"";
  ASSERT_NE(spec.find(from), std::string::npos);
  spec.replace(spec.find(from), from.size(), "plan_file: \"../beside.mpl\"");
  WriteFile(c.dir() + "/specs/beside.textpb", spec);
  const std::string id = c.Submit(c.dir() + "/specs/beside.textpb", "0.01");
  ASSERT_FALSE(id.empty());
  MuralProcess status = c.Job({"status", id});
  EXPECT_NE(status.Line().find("(Besidepass, scale 0.01)"), std::string::npos);
  EXPECT_EQ(status.Wait(), 0);
}

// §6.1 item 3 on the cluster: a spec's generalize_grid reaches the coordinator's merge. The
// job is the bytes of `mural run` on the same spec (whose driver's use of the grid
// GeneralizedMergeTest pins), and its report says how the plan was merged.
TEST(ClusterTest, AGeneralizedMergeIsTheBytesOfMuralRun) {
  Cluster c("generalize");
  ASSERT_TRUE(c.StartCoordinator());
  c.AddWorker();
  const std::string general = SpecWith(c.dir(), "general.textpb", "generalize_grid: 3\n");
  const std::string id = c.Submit(general, "0.02");
  ASSERT_FALSE(id.empty());
  EXPECT_THAT(c.WaitForEnd(id), ::testing::HasSubstr(": done"));
  const std::string got = c.Fetch(id);
  ExpectSameFiles(Reference(c.dir(), general, "0.02"), got);
  EXPECT_THAT(ReadFile(got + "/report.json"), ::testing::HasSubstr("\"generalize_grid\": 3"));
  EXPECT_THAT(ReadFile(got + "/report.md"),
              ::testing::HasSubstr("goto-position points in the same 3 m cells"));
}

// §6.1 item 2 on the cluster: refinement rounds are more phases of the same job. A
// coordinator killed while round 2 runs resumes it from the stored results of the rounds
// before, and the job's files, each round's plan among them, are the bytes of `mural run`.
TEST(ClusterTest, RefinementRoundsResumeMidRoundWithTheBytesOfMuralRun) {
  Cluster c("refine");
  ASSERT_TRUE(c.StartCoordinator());
  c.AddWorker();
  c.AddWorker();
  const std::string refine = SpecWith(c.dir(), "refine.textpb", "refine_rounds: 2\n");
  const std::string id = c.Submit(refine, "0.05");
  ASSERT_FALSE(id.empty());
  // Until the job is in round 2 (its status says so), then the coordinator goes.
  bool killed = false;
  for (int i = 0; i < 15000 && !killed; ++i) {  // at most about 5 minutes
    MuralProcess p = c.Job({"status", id});
    const std::string line = p.Line();
    p.Wait();
    if (line.find("refinement round 2 of 2") != std::string::npos) {
      c.coordinator().Signal(SIGKILL);
      c.coordinator().Wait();
      killed = true;
    } else if (line.find(": done") != std::string::npos) {
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ASSERT_TRUE(killed) << "the job ended before round 2 was seen";
  ASSERT_TRUE(c.StartCoordinator());  // same port: the workers reconnect by themselves
  EXPECT_THAT(c.WaitForEnd(id, /*seconds=*/300), ::testing::HasSubstr(": done"));
  const std::string got = c.Fetch(id, /*refined=*/true);
  const std::string reference = Reference(c.dir(), refine, "0.05");
  ExpectSameFiles(reference, got);
  for (const char* f : {"refined-1.mpl", "refined-2.mpl"}) {
    EXPECT_FALSE(ReadFile(got + "/" + f).empty()) << f;
  }
  // The rounds are stored beside the pipeline, each trial once.
  c.StopCoordinator();
  absl::StatusOr<std::unique_ptr<coordinator::Store>> store = coordinator::Store::Open(c.db());
  ASSERT_TRUE(store.ok());
  absl::StatusOr<std::map<coordinator::ResultKey, std::string>> rows =
      (*store)->Results(std::stoll(id));
  ASSERT_TRUE(rows.ok());
  std::map<std::pair<int, std::string>, int> per_round;
  for (const auto& [key, row] : *rows) ++per_round[{key.round, experiment::PhaseName(key.phase)}];
  for (int r = 1; r <= 2; ++r) {
    EXPECT_EQ((per_round[{r, "retrieval"}]), 5 * 50) << r;
    EXPECT_EQ((per_round[{r, "rl"}]), 5 * 100) << r;
    EXPECT_EQ((per_round[{r, "search"}]), 0) << r;
    EXPECT_GT((per_round[{r, "train"}]), 0) << r;
  }
  EXPECT_EQ((per_round[{0, "train"}]), 5 * 50);
}

TEST(ClusterTest, ACoordinatorKilledMidJobResumesWithTheSameBytes) {
  Cluster c("restart");
  ASSERT_TRUE(c.StartCoordinator());
  c.AddWorker();
  c.AddWorker();
  const std::string id = c.Submit("plans/experiments/givengo.textpb", "0.05");
  ASSERT_FALSE(id.empty());
  // Let it get going, then SIGKILL: no chance to flush or say goodbye.
  for (int i = 0; i < 100; ++i) {
    MuralProcess p = c.Job({"status", id});
    const std::string line = p.Line();
    p.Wait();
    if (line.find("train 5") != std::string::npos ||
        line.find("application") != std::string::npos) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  c.coordinator().Signal(SIGKILL);
  c.coordinator().Wait();
  ASSERT_TRUE(c.StartCoordinator());  // same port: the workers reconnect by themselves
  EXPECT_THAT(c.WaitForEnd(id), ::testing::HasSubstr(": done"));
  ExpectSameFiles(Reference(c.dir(), "plans/experiments/givengo.textpb", "0.05"), c.Fetch(id));
  c.StopCoordinator();
  absl::StatusOr<std::unique_ptr<coordinator::Store>> store = coordinator::Store::Open(c.db());
  ASSERT_TRUE(store.ok());
  EXPECT_EQ(*(*store)->IntegrityCheck(), "ok");
}

// Issue 13: one job through many failures at once. The coordinator is SIGKILLed 3 times and
// workers 12 times (each replaced by a fresh process) while the job trains and applies;
// then every trial's result is stored exactly once, the SQLite file is sound, and the
// outputs are the bytes of `mural run`. Leases of 1 s, so killed workers' tasks come back
// quickly; every wait is bounded.
TEST(ClusterTest, ManyKillsOfTheCoordinatorAndWorkersInOneJobChangeNothing) {
  Cluster c("chaos");
  ASSERT_TRUE(c.StartCoordinator(/*lease_seconds=*/1));
  std::vector<MuralProcess*> workers;
  for (int i = 0; i < 3; ++i) workers.push_back(&c.AddWorker());
  const std::string scale = "0.3";  // 7,500 trials: 1,500 each of training, retrieval and
                                    // search, 3,000 RL
  const std::string id = c.Submit(kSpec, scale);
  ASSERT_FALSE(id.empty());
  // (ended, trials done) from `mural job status`.
  auto status = [&] {
    MuralProcess p = c.Job({"status", id});
    const std::string line = p.Line();
    p.Wait();
    int done = 0;
    static const std::regex kPhase(R"((train|retrieval|search|rl) (\d+)/(\d+))");
    for (auto it = std::sregex_iterator(line.begin(), line.end(), kPhase);
         it != std::sregex_iterator(); ++it) {
      done += std::stoi((*it)[2]);
    }
    const bool ended =
        line.find(": done") != std::string::npos || line.find(": failed") != std::string::npos;
    return std::pair{ended, done};
  };
  // The kills are paced by the job's progress, not by the clock: kill i once the job has done
  // i/14 of its trials, so all twelve land while it runs however fast this machine (or
  // sanitizer) runs it. (Paced by a 300 ms clock, a quiet machine finished the job first.)
  int worker_kills = 0, coordinator_kills = 0, mid_job = 0;
  for (int round = 0; round < 12; ++round) {
    const int due = (round + 1) * 7500 / 14;
    for (int i = 0; i < 6000; ++i) {  // at most about 5 minutes
      const auto [ended, done] = status();
      if (ended || done >= due) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    MuralProcess* doomed = workers[static_cast<size_t>(round) % workers.size()];
    doomed->Signal(SIGKILL);
    doomed->Wait();
    ++worker_kills;
    workers[static_cast<size_t>(round) % workers.size()] = &c.AddWorker();
    if (round % 4 == 1) {
      c.coordinator().Signal(SIGKILL);
      c.coordinator().Wait();
      ++coordinator_kills;
      ASSERT_TRUE(c.StartCoordinator(/*lease_seconds=*/1));  // same port
    }
    mid_job += status().first ? 0 : 1;
  }
  EXPECT_EQ(worker_kills, 12);
  EXPECT_EQ(coordinator_kills, 3);
  EXPECT_EQ(mid_job, 12) << "the job ended before the last kill";
  EXPECT_THAT(c.WaitForEnd(id, /*seconds=*/300), ::testing::HasSubstr(": done"));
  ExpectSameFiles(Reference(c.dir(), kSpec, scale), c.Fetch(id));
  c.StopCoordinator();
  absl::StatusOr<std::unique_ptr<coordinator::Store>> store = coordinator::Store::Open(c.db());
  ASSERT_TRUE(store.ok());
  EXPECT_EQ(*(*store)->IntegrityCheck(), "ok");
  // Exactly once: one row per trial of every phase, opponent count and index, none missing.
  // Singlepass at 0.3: 300 training, 300 test (retrieval and search) and 600 RL per count.
  absl::StatusOr<std::map<coordinator::ResultKey, std::string>> rows =
      (*store)->Results(std::stoll(id));
  ASSERT_TRUE(rows.ok());
  std::map<std::string, int> per_phase;
  for (const auto& [key, row] : *rows) ++per_phase[experiment::PhaseName(key.phase)];
  EXPECT_EQ(per_phase["train"], 5 * 300);
  EXPECT_EQ(per_phase["retrieval"], 5 * 300);
  EXPECT_EQ(per_phase["search"], 5 * 300);
  EXPECT_EQ(per_phase["rl"], 5 * 600);
  for (const auto& [key, row] : *rows) {
    const int n = key.phase == experiment::Phase::PHASE_RL ? 600 : 300;
    EXPECT_TRUE(key.index >= 0 && key.index < n && key.opponents >= 1 && key.opponents <= 5)
        << experiment::PhaseName(key.phase) << " " << key.opponents << " " << key.index;
  }
}

TEST(ClusterTest, AWorkerKilledOrStalledPastItsLeaseChangesNothing) {
  Cluster c("workers_fail");
  ASSERT_TRUE(c.StartCoordinator(/*lease_seconds=*/1));
  MuralProcess& doomed = c.AddWorker();
  MuralProcess& stalled = c.AddWorker();
  c.AddWorker();
  const std::string id = c.Submit(kSpec, "0.02");
  ASSERT_FALSE(id.empty());
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  doomed.Signal(SIGKILL);
  stalled.Signal(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // past the 1 s lease
  stalled.Signal(SIGCONT);  // its late report must be refused, not counted
  EXPECT_THAT(c.WaitForEnd(id), ::testing::HasSubstr(": done"));
  ExpectSameFiles(Reference(c.dir(), kSpec, "0.02"), c.Fetch(id));
}

// A worker that runs its trials on Soccer Servers it starts (--soccer-server; ours here, one
// per trial, seeded with the trial's scenario seed): the job's first lease fixes its
// backend, `mural job status` says where its trials ran, and an in-process worker that joins
// mid-job gets none of its tasks.
TEST(ClusterTest, AJobOnSoccerServerWorkersStaysOnThemAndSaysSo) {
  Cluster c("soccer_server");
  ASSERT_TRUE(c.StartCoordinator());
  const std::string cmd = std::string(MURAL_BIN) + " sim serve --synch --port {port} --seed {seed}";
  c.worker_args = {"--soccer-server", cmd};
  c.AddWorker();
  const std::string id = c.Submit(kSpec, "0.002");  // 50 trials
  ASSERT_FALSE(id.empty());
  std::string line;
  for (int i = 0; i < 600 && line.find("trials on soccer-server") == std::string::npos; ++i) {
    MuralProcess p = c.Job({"status", id});
    line = p.Line();
    p.Wait();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_THAT(line, ::testing::HasSubstr(", trials on soccer-server " + cmd));
  c.worker_args.clear();
  c.AddWorker();  // in-process: w1
  EXPECT_THAT(c.WaitForEnd(id, 600), ::testing::HasSubstr(": done"));
  MuralProcess workers(MURAL_BIN, {"workers", "--coordinator", c.address(), "--token-file",
                                   c.dir() + "/user.token"});
  std::map<std::string, std::string> by_name;
  for (std::string l; !(l = workers.Line()).empty();) {
    by_name[l.substr(l.find("  ") + 2, 2)] = l;
  }
  EXPECT_EQ(workers.Wait(), 0);
  EXPECT_THAT(by_name["w0"], ::testing::HasSubstr("50 accepted  trials on soccer-server " + cmd));
  EXPECT_THAT(by_name["w1"], ::testing::HasSubstr(" 0 leased, 0 accepted\n"));
  const std::string out = c.Fetch(id);
  EXPECT_FALSE(ReadFile(out + "/merged.mpl").empty());
}

TEST(ClusterTest, WatchCancelAndWorkers) {
  Cluster c("watch_cancel");
  ASSERT_TRUE(c.StartCoordinator());
  c.AddWorker();
  // A small job, watched to its end: the last line says done, and the exit is 0.
  const std::string small = c.Submit(kSpec, "0.01");
  ASSERT_FALSE(small.empty());
  {
    MuralProcess watch = c.Job({"watch", small});
    std::string line, last;
    for (int i = 0; i < 10000 && !(line = watch.Line()).empty(); ++i) last = line;
    EXPECT_NE(last.find(": done; train 50/50"), std::string::npos) << last;
    // With the pace and the live success rates per mode and opponent count.
    EXPECT_NE(last.find("1 workers, "), std::string::npos) << last;
    EXPECT_NE(last.find(" trials/s"), std::string::npos) << last;
    for (const char* mode : {"retrieval 1:", "search 1:", "rl 1:"}) {
      EXPECT_NE(last.find(mode), std::string::npos) << mode << " in " << last;
    }
    EXPECT_EQ(watch.Wait(), 0);
  }
  {
    MuralProcess workers(MURAL_BIN, {"workers", "--coordinator", c.address(), "--token-file",
                                     c.dir() + "/user.token"});
    const std::string line = workers.Line();
    EXPECT_NE(line.find("active"), std::string::npos) << line;
    EXPECT_NE(line.find("250 accepted"), std::string::npos) << line;
    EXPECT_EQ(workers.Wait(), 0);
  }
  // A big one, cancelled: it stops, says so, and cannot be cancelled twice.
  const std::string big = c.Submit("plans/experiments/uefa_fourwaypass.textpb", "1");
  ASSERT_FALSE(big.empty());
  {
    MuralProcess cancel = c.Job({"cancel", big});
    EXPECT_NE(cancel.Line().find(": cancelled"), std::string::npos);
    EXPECT_EQ(cancel.Wait(), 0);
  }
  EXPECT_EQ(c.Job({"cancel", big}).Wait(), 1);
  EXPECT_THAT(c.WaitForEnd(big, 10), ::testing::HasSubstr(": cancelled"));
  EXPECT_EQ(c.Job({"watch", big}).Wait(), 1);
  EXPECT_EQ(c.Job({"status", "999"}).Wait(), 1);  // NOT_FOUND
  EXPECT_EQ(c.Job({"status", "x"}).Wait(), 2);
}

// `mural job watch --json`: nothing but JSON lines on stdout, each the job (its id) in
// protobuf's JSON mapping, its trials never going back, the last one done. The job is
// submitted before any worker is there, so the watch sees it move.
TEST(ClusterTest, WatchJsonIsOneJobPerLine) {
  Cluster c("watch_json");
  ASSERT_TRUE(c.StartCoordinator());
  const std::string id = c.Submit(kSpec, "0.01");
  ASSERT_FALSE(id.empty());
  MuralProcess watch = c.Job({"watch", id, "--json"});
  c.AddWorker();
  std::vector<mural::v1::Job> seen;
  std::string line;
  for (int i = 0; i < 100000; ++i) {
    // A line longer than MuralProcess::Line's buffer comes in pieces.
    std::string piece = watch.Line();
    line += piece;
    if (piece.empty() || line.back() != '\n') {
      if (piece.empty()) break;
      continue;
    }
    mural::v1::Job job;
    ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(line, &job).ok()) << line;
    EXPECT_EQ(std::to_string(job.id()), id) << line;
    EXPECT_NE(line.find("\"id\":\"" + id + "\""), std::string::npos) << line;
    seen.push_back(job);
    line.clear();
  }
  EXPECT_EQ(line, "") << "a last line without its newline";
  EXPECT_EQ(watch.Wait(), 0);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().state(), mural::v1::JOB_STATE_DONE);
  EXPECT_GT(seen.size(), 1u) << "a job watched from before its first trial";
  int64_t before = -1;
  for (const mural::v1::Job& job : seen) {
    int64_t done = 0;
    for (const auto& p : job.progress()) done += p.done();
    EXPECT_GE(done, before);
    before = done;
  }
  EXPECT_EQ(before, 250);  // 50 training, retrieval and search trials, 100 RL
}

TEST(ClusterTest, ClusterUpIsTheEmbeddedDefault) {
  const std::string state = ::testing::TempDir() + "/cluster_up_state";
  std::filesystem::remove_all(state);
  MuralProcess up(MURAL_BIN, {"cluster", "up", "--workers", "2", "--state-dir", state});
  EXPECT_NE(up.Line().find("mural cluster: coordinator at 127.0.0.1:"), std::string::npos);
  // No --coordinator, no --token-file: the state dir says where and how.
  MuralProcess submit(MURAL_BIN,
                      {"job", "submit", kSpec, "--scale", "0.01", "--wait", "--state-dir", state});
  EXPECT_EQ(submit.Line(), "1\n");
  EXPECT_EQ(submit.Wait(), 0);
  MuralProcess report(MURAL_BIN,
                      {"job", "report", "1", "--state-dir", state, "-o", state + "/out"});
  while (!report.Line().empty()) {
  }
  EXPECT_EQ(report.Wait(), 0);
  const std::string reference = Reference(state, kSpec, "0.01");
  EXPECT_EQ(ReadFile(state + "/out/report.json"), ReadFile(reference + "/report.json"));
  EXPECT_TRUE(std::filesystem::exists(state + "/cluster"));
  up.Signal(SIGTERM);
  EXPECT_EQ(up.Wait(), 0);
  EXPECT_FALSE(std::filesystem::exists(state + "/cluster"));
  // The tokens are private to their owner.
  const auto perms = std::filesystem::status(state + "/user.token").permissions();
  EXPECT_EQ(perms & std::filesystem::perms::group_read, std::filesystem::perms::none);
}

// A test CA, and certificates it signs, made with the openssl command (DIR/NAME.pem and
// NAME.key): "server" for 127.0.0.1, "client" for client authentication.
bool MakeCertificates(const std::string& dir) {
  WriteFile(dir + "/server.ext", "subjectAltName=IP:127.0.0.1,DNS:localhost\n");
  WriteFile(dir + "/client.ext", "extendedKeyUsage=clientAuth\n");
  const std::string key = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  const std::string d = "'" + dir + "'";
  const std::vector<std::string> commands = {
      "openssl req -x509 " + key + " -keyout " + d + "/ca.key -out " + d +
          "/ca.pem -days 2 -subj '/CN=mural test CA'",
      "openssl req " + key + " -keyout " + d + "/server.key -out " + d +
          "/server.csr -subj '/CN=localhost'",
      "openssl x509 -req -in " + d + "/server.csr -CA " + d + "/ca.pem -CAkey " + d +
          "/ca.key -CAcreateserial -days 2 -extfile " + d + "/server.ext -out " + d + "/server.pem",
      "openssl req " + key + " -keyout " + d + "/client.key -out " + d +
          "/client.csr -subj '/CN=mural worker'",
      "openssl x509 -req -in " + d + "/client.csr -CA " + d + "/ca.pem -CAkey " + d +
          "/ca.key -CAcreateserial -days 2 -extfile " + d + "/client.ext -out " + d +
          "/client.pem"};
  for (const std::string& c : commands) {
    if (std::system((c + " >/dev/null 2>&1").c_str()) != 0) {
      ADD_FAILURE() << c;
      return false;
    }
  }
  return true;
}

TEST(ClusterTest, OverTlsAJobRunsAndPlaintextClientsAreTurnedAway) {
  Cluster c("tls");
  ASSERT_TRUE(MakeCertificates(c.dir()));
  const std::string d = c.dir();
  c.coordinator_args = {"--tls-cert", d + "/server.pem", "--tls-key", d + "/server.key"};
  c.worker_args = {"--tls-ca", d + "/ca.pem"};
  c.job_args = {"--tls-ca", d + "/ca.pem"};
  ASSERT_TRUE(c.StartCoordinator());
  c.AddWorker();
  const std::string id = c.Submit(kSpec, "0.01");
  ASSERT_FALSE(id.empty());
  EXPECT_THAT(c.WaitForEnd(id), ::testing::HasSubstr(": done"));
  ExpectSameFiles(Reference(c.dir(), kSpec, "0.01"), c.Fetch(id));
  // A plaintext client cannot talk to a TLS server: UNAVAILABLE, exit 1.
  c.job_args.clear();
  {
    MuralProcess p = c.Job({"list"});
    EXPECT_EQ(p.Wait(), 1);
  }
  // A CA file that is not PEM is a usage error, before any call.
  WriteFile(d + "/junk.pem", "not a certificate\n");
  c.job_args = {"--tls-ca", d + "/junk.pem"};
  {
    MuralProcess p = c.Job({"list"});
    EXPECT_EQ(p.Wait(), 2);
  }
}

TEST(ClusterTest, WithAClientCaEveryClientNeedsACertificate) {
  Cluster c("mtls");
  ASSERT_TRUE(MakeCertificates(c.dir()));
  const std::string d = c.dir();
  c.coordinator_args = {"--tls-cert",      d + "/server.pem", "--tls-key",
                        d + "/server.key", "--client-ca",     d + "/ca.pem"};
  const std::vector<std::string> with_cert = {"--tls-ca",        d + "/ca.pem", "--tls-cert",
                                              d + "/client.pem", "--tls-key",   d + "/client.key"};
  c.worker_args = with_cert;
  ASSERT_TRUE(c.StartCoordinator());
  c.job_args = {"--tls-ca", d + "/ca.pem"};  // TLS, but no client certificate
  {
    MuralProcess p = c.Job({"list"});
    EXPECT_EQ(p.Wait(), 1);
  }
  c.job_args = with_cert;
  c.AddWorker();
  const std::string id = c.Submit(kSpec, "0.01");
  ASSERT_FALSE(id.empty());
  EXPECT_THAT(c.WaitForEnd(id), ::testing::HasSubstr(": done"));
}

TEST(ClusterTest, PlaintextBeyondLoopbackIsRefusedAtStart) {
  Cluster c("insecure");
  const std::string d = c.dir();
  // Refused before it binds anything: no address but loopback is ever used here.
  MuralProcess p(COORDINATOR_BIN, {"--listen", "0.0.0.0:0", "--db", c.db(), "--user-token-file",
                                   d + "/user.token", "--worker-token-file", d + "/worker.token"});
  EXPECT_EQ(p.Line(), "");
  EXPECT_EQ(p.Wait(), 2);
  // A certificate without its key, likewise.
  ASSERT_TRUE(MakeCertificates(d));
  MuralProcess q(COORDINATOR_BIN,
                 {"--listen", "127.0.0.1:0", "--db", c.db(), "--user-token-file", d + "/user.token",
                  "--worker-token-file", d + "/worker.token", "--tls-cert", d + "/server.pem"});
  EXPECT_EQ(q.Wait(), 2);
  EXPECT_FALSE(std::filesystem::exists(c.db()));  // nothing was created
}

// A command's exit status and its stderr (short-lived commands only: it waits for the exit).
std::pair<int, std::string> RunForStderr(const std::string& dir, const std::string& command) {
  const std::string err = dir + "/stderr.txt";
  // A hung daemon fails the test in two minutes (exit 124) instead of at ctest's timeout.
  const int status = std::system(("timeout -k 5 120 " + command + " >/dev/null 2>" + err).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadFile(err)};
}

TEST(ClusterTest, DaemonsPrintTheirFlagsAndNameWhatIsWrongWithACertificate) {
  Cluster c("operator");
  const std::string d = c.dir();
  for (const char* bin : {COORDINATOR_BIN, WORKER_BIN}) {
    MuralProcess help(bin, {"--help"});
    std::string text, line;
    while (!(line = help.Line()).empty()) text += line;
    EXPECT_EQ(help.Wait(), 0) << bin;
    EXPECT_NE(text.find("Flags:"), std::string::npos) << bin;
    EXPECT_EQ(text.find("No flags matched"), std::string::npos) << bin;
  }
  {
    MuralProcess help(COORDINATOR_BIN, {"--help"});
    std::string text, line;
    while (!(line = help.Line()).empty()) text += line;
    help.Wait();
    for (const char* flag : {"--max-trials-per-phase", "--max-trials ", "--max-cycle-limit",
                             "--max-spec-bytes", "--max-plan-bytes", "--max-workers",
                             "--worker-expiry-seconds", "--max-counted-cores", "--reflection"}) {
      EXPECT_NE(text.find(flag), std::string::npos) << flag;
    }
  }
  ASSERT_TRUE(MakeCertificates(d));
  const std::string base =
      std::string(COORDINATOR_BIN) + " --listen 127.0.0.1:0 --http-listen off --db " + c.db() +
      " --user-token-file " + d + "/user.token --worker-token-file " + d + "/worker.token";
  // The server's certificate with the client's key: named, before anything listens.
  auto [code, err] =
      RunForStderr(d, base + " --tls-cert " + d + "/server.pem --tls-key " + d + "/client.key");
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("client.key is not the private key of the certificate in"), std::string::npos)
      << err;
  EXPECT_NE(err.find("do not match"), std::string::npos) << err;
  // A client whose certificate and key differ, likewise (it was "empty address list").
  auto [jcode, jerr] =
      RunForStderr(d, std::string(MURAL_BIN) + " job list --coordinator 127.0.0.1:1 --token-file " +
                          d + "/user.token --tls-ca " + d + "/ca.pem --tls-cert " + d +
                          "/client.pem --tls-key " + d + "/server.key");
  EXPECT_EQ(jcode, 2);
  EXPECT_NE(jerr.find("do not match"), std::string::npos) << jerr;
  // An expired server certificate: a warning at start (it still starts: the operator decides).
  ASSERT_EQ(std::system(("openssl x509 -in " + d + "/server.pem -signkey " + d +
                         "/server.key -days -1 -out " + d + "/expired.pem >/dev/null 2>&1")
                            .c_str()),
            0);
  {
    // exec: the shell becomes the coordinator, so its PID is the one stopped here.
    MuralProcess expired(
        "/bin/sh", {"-c", "exec " + base + " --tls-cert " + d + "/expired.pem --tls-key " + d +
                              "/server.key 2>" + d + "/expired.err"});
    EXPECT_NE(expired.Line().find("listening on"), std::string::npos);
    expired.Stop();
  }
  EXPECT_NE(ReadFile(d + "/expired.err").find("expired on"), std::string::npos)
      << ReadFile(d + "/expired.err");
}

TEST(ClusterTest, BearerIsCaseInsensitiveAndReflectionIsOffUnlessAsked) {
  for (const bool reflection : {false, true}) {
    Cluster c(reflection ? "reflection_on" : "reflection_off");
    if (reflection) c.coordinator_args = {"--reflection"};
    ASSERT_TRUE(c.StartCoordinator());
    auto channel = grpc::CreateChannel(c.address(), grpc::InsecureChannelCredentials());
    auto users = mural::v1::UserService::NewStub(channel);
    for (const char* scheme : {"Bearer ", "bearer ", "BEARER "}) {
      grpc::ClientContext ctx;
      ctx.AddMetadata("authorization", std::string(scheme) + "user-token-for-tests-0123456789");
      ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      mural::v1::ListJobsResponse resp;
      const grpc::Status s = users->ListJobs(&ctx, mural::v1::ListJobsRequest(), &resp);
      EXPECT_TRUE(s.ok()) << scheme << s.error_message();
    }
    // Reflection, asked with one empty request: UNIMPLEMENTED unless served.
    grpc::GenericStub generic(channel);
    grpc::CompletionQueue cq;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    grpc::ByteBuffer request, response;
    grpc::Slice empty("");
    request = grpc::ByteBuffer(&empty, 1);
    std::unique_ptr<grpc::GenericClientAsyncResponseReader> call = generic.PrepareUnaryCall(
        &ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", request, &cq);
    call->StartCall();
    grpc::Status status;
    call->Finish(&response, &status, reinterpret_cast<void*>(1));
    void* tag = nullptr;
    bool ok = false;
    ASSERT_TRUE(cq.Next(&tag, &ok));
    EXPECT_EQ(status.error_code() == grpc::StatusCode::UNIMPLEMENTED, !reflection)
        << status.error_code() << " " << status.error_message();
    cq.Shutdown();
    while (cq.Next(&tag, &ok)) {
    }
  }
}

}  // namespace
}  // namespace mural
