// A cluster of real processes on loopback for system tests: a coordinator (COORDINATOR_BIN)
// and workers (WORKER_BIN), each started and stopped by the test by its PID, and `mural job`
// (MURAL_BIN) to drive it. The test's target defines the three paths.
#ifndef MURAL_TESTS_COMMON_CLUSTER_H_
#define MURAL_TESTS_COMMON_CLUSTER_H_

#include <chrono>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/mural_process.h"

namespace mural::testing {

class Cluster {
 public:
  explicit Cluster(const std::string& name) : dir_(::testing::TempDir() + "/cluster_" + name) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    WriteFile(dir_ + "/user.token", "user-token-for-tests-0123456789\n");
    WriteFile(dir_ + "/worker.token", "worker-token-for-tests-0123456789\n");
  }
  ~Cluster() {
    workers_.clear();
    coordinator_.reset();
  }

  // Arguments added to every coordinator, worker and `mural job` this cluster starts
  // (TLS files).
  std::vector<std::string> coordinator_args, worker_args, job_args;

  // Port 0 the first time; the same port on a restart.
  bool StartCoordinator(int lease_seconds = 20) {
    std::vector<std::string> args = {"--listen",
                                     "127.0.0.1:" + std::to_string(port_),
                                     "--http-listen",
                                     "127.0.0.1:0",
                                     "--db",
                                     db(),
                                     "--user-token-file",
                                     dir_ + "/user.token",
                                     "--worker-token-file",
                                     dir_ + "/worker.token",
                                     "--lease-seconds",
                                     std::to_string(lease_seconds)};
    // A lease of a second or two lapses now and then even for a healthy worker on a slow
    // (sanitized, shared) machine; the tests with such leases are about what a lapse
    // changes, so the number of attempts must not end their job.
    if (lease_seconds <= 2) args.insert(args.end(), {"--max-attempts", "1000"});
    args.insert(args.end(), coordinator_args.begin(), coordinator_args.end());
    coordinator_ = std::make_unique<MuralProcess>(COORDINATOR_BIN, std::move(args));
    std::smatch m;
    const std::string line = coordinator_->Line();
    if (!std::regex_search(line, m, std::regex(R"(listening on (127\.0\.0\.1:(\d+)))"))) {
      return false;
    }
    address_ = m[1];
    port_ = std::stoi(m[2]);
    return true;
  }
  MuralProcess& coordinator() { return *coordinator_; }
  void StopCoordinator() { coordinator_.reset(); }

  MuralProcess& AddWorker(const std::string& token_file = "worker.token") {
    std::vector<std::string> args = {
        "--coordinator", address_, "--token-file", dir_ + "/" + token_file,
        "--threads",     "1",      "--name",       "w" + std::to_string(workers_.size())};
    args.insert(args.end(), worker_args.begin(), worker_args.end());
    workers_.push_back(std::make_unique<MuralProcess>(WORKER_BIN, std::move(args)));
    return *workers_.back();
  }

  // `mural job ARGS... --coordinator ADDR --token-file user.token`.
  MuralProcess Job(std::vector<std::string> args, const std::string& token_file = "user.token") {
    args.insert(args.begin(), "job");
    args.insert(args.end(), {"--coordinator", address_, "--token-file", dir_ + "/" + token_file});
    args.insert(args.end(), job_args.begin(), job_args.end());
    return MuralProcess(MURAL_BIN, std::move(args));
  }

  std::string Submit(const std::string& spec, const std::string& scale) {
    MuralProcess p = Job({"submit", spec, "--scale", scale});
    std::string id = p.Line();
    if (!id.empty() && id.back() == '\n') id.pop_back();
    return p.Wait() == 0 ? id : "";
  }

  // Polls `mural job status` until the job is done or failed, at most `seconds`.
  std::string WaitForEnd(const std::string& id, int seconds = 120) {
    std::string line;
    for (int i = 0; i < seconds * 5; ++i) {
      MuralProcess p = Job({"status", id});
      line = p.Line();
      p.Wait();
      if (line.find(": done") != std::string::npos || line.find(": failed") != std::string::npos ||
          line.find(": cancelled") != std::string::npos) {
        return line;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return line;
  }

  // Downloads everything into DIR/out-ID (with `refined`, each refinement round's plan too).
  std::string Fetch(const std::string& id, bool refined = false) {
    const std::string out = dir_ + "/out-" + id;
    std::vector<std::string> whats = {"merged", "rl"};
    if (refined) whats.push_back("refined");
    for (const std::string& what : whats) {
      MuralProcess p = Job({"download", id, "--what", what, "-o", out});
      while (!p.Line().empty()) {
      }
      EXPECT_EQ(p.Wait(), 0) << what;
    }
    MuralProcess r = Job({"report", id, "-o", out});
    while (!r.Line().empty()) {
    }
    EXPECT_EQ(r.Wait(), 0);
    return out;
  }

  std::string db() const { return dir_ + "/coordinator.db"; }
  const std::string& address() const { return address_; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string address_;
  int port_ = 0;
  std::unique_ptr<MuralProcess> coordinator_;
  std::vector<std::unique_ptr<MuralProcess>> workers_;
};

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_CLUSTER_H_
