// The daemons' logs as an operator meets them (real processes, started and stopped by PID,
// on port 0): --log-level chooses what goes to stderr, the ready lines stay on stdout at
// every level, and a level that is not one of the six is refused naming them. Each check
// reads a log after a line that is printed later than what it looks for (the ready line, or
// the exit), so none depends on timing.

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/daemon_dir.h"
#include "tests/common/files.h"
#include "tests/common/flag_output.h"
#include "tests/common/mural_process.h"
#include "tests/common/run_bounded.h"

namespace mural {
namespace {

using ::testing::HasSubstr;
using testing::MuralProcess;
using ::testing::Not;
using testing::ReadFile;
using testing::RunBounded;

constexpr char kLevels[] = "{trace,debug,info,warn,error,off}";

class DaemonLogTest : public ::testing::Test {
 protected:
  std::vector<std::string> CoordinatorArgs(const std::vector<std::string>& extra) const {
    return daemons_.CoordinatorArgs(extra);
  }
  // One thread, named w1.
  std::vector<std::string> WorkerArgs(const std::string& coordinator,
                                      std::vector<std::string> extra) const {
    extra.insert(extra.begin(), {"--threads", "1", "--name", "w1"});
    return daemons_.WorkerArgs(coordinator, extra);
  }

  // SIGTERM by its PID: a clean stop, exit 0. Under ThreadSanitizer a signal the kernel
  // hands to a thread TSan does not see enter an intercepted call is never run (seen in the
  // fresh-clone tsan stage: a coordinator slept on through its SIGTERM, 2 runs of 2); so
  // the signal is sent again every 10 s, up to a minute. A daemon that ignores SIGTERM
  // still fails here.
  static void StopCleanly(MuralProcess& p) {
    std::optional<int> code;
    for (int i = 0; i < 6 && !code; ++i) {
      p.Signal(SIGTERM);
      code = p.WaitFor(std::chrono::seconds(10));
    }
    EXPECT_EQ(code, 0);
  }

  // "mural-coordinator[PID] LEVEL: ": how a log line of that process at that level starts
  // after its time.
  static std::string Prefix(const std::string& daemon, const MuralProcess& p,
                            const std::string& level) {
    return absl::StrCat(daemon, "[", p.pid(), "] ", level, ": ");
  }

  testing::DaemonDir daemons_;
  const std::string dir_ = daemons_.path();
};

TEST_F(DaemonLogTest, TheCoordinatorLogsWhatItsLevelLetsThroughAndAlwaysItsReadyLine) {
  struct Case {
    std::vector<std::string> flag;
    bool info, debug;
  };
  const std::vector<Case> cases = {{{"--log-level", "off"}, false, false},
                                   {{"--log-level", "warn"}, false, false},
                                   {{}, true, false},  // info, the default
                                   {{"--log-level", "debug"}, true, true}};
  for (const Case& c : cases) {
    const std::string what = c.flag.empty() ? "default" : c.flag[1];
    const std::string err = dir_ + "/coordinator-" + what + ".err";
    MuralProcess p(COORDINATOR_BIN, CoordinatorArgs(c.flag), err);
    EXPECT_THAT(p.Line(), HasSubstr("mural-coordinator: listening on 127.0.0.1:")) << what;
    const std::string info = Prefix("mural-coordinator", p, "info");
    const std::string debug = Prefix("mural-coordinator", p, "debug");
    StopCleanly(p);
    EXPECT_EQ(p.Line(), "mural-coordinator: stopped\n") << what;
    const std::string log = ReadFile(err);
    // Said before the ready line (the database) and after the stop.
    EXPECT_EQ(log.find(info + "database " + dir_ + "/coordinator.db (start epoch 1)") !=
                  std::string::npos,
              c.info)
        << what << ":\n"
        << log;
    EXPECT_EQ(log.find(info + "stopping: ") != std::string::npos, c.info) << what << ":\n" << log;
    EXPECT_EQ(log.find(debug + "job limits: 10000000 trials per phase") != std::string::npos,
              c.debug)
        << what << ":\n"
        << log;
    if (!c.info) {
      EXPECT_THAT(log, Not(HasSubstr("mural-coordinator["))) << what;
    }
    std::filesystem::remove(dir_ + "/coordinator.db");
  }
}

TEST_F(DaemonLogTest, TheWorkerLogsWhatItsLevelLetsThroughAndAlwaysItsReadyLine) {
  MuralProcess coordinator(COORDINATOR_BIN, CoordinatorArgs({"--log-level", "off"}));
  const std::string ready = coordinator.Line();
  const size_t at = ready.find("127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << ready;
  const std::string address = ready.substr(at, ready.find('\n') - at);
  for (const std::string level : {"warn", "info"}) {
    const std::string err = dir_ + "/worker-" + level + ".err";
    MuralProcess w(WORKER_BIN, WorkerArgs(address, {"--log-level", level}), err);
    EXPECT_EQ(w.Line(), "mural-worker: registered with " + address + ", 1 threads\n") << level;
    const std::string info = Prefix("mural-worker", w, "info");
    StopCleanly(w);
    const std::string log = ReadFile(err);
    if (level == "warn") {
      EXPECT_THAT(log, Not(HasSubstr("mural-worker["))) << log;
    } else {
      EXPECT_THAT(log, HasSubstr(info + "registering with " + address +
                                 " (plaintext) as \"w1\" with 1 threads, trials in-process\n"));
      EXPECT_THAT(log, HasSubstr(info + "registered as w1#"));
      EXPECT_THAT(log, HasSubstr(info + "exiting: 0 tasks leased"));
    }
  }
}

TEST_F(DaemonLogTest, AtDebugTheWorkerSaysWhyItRetries) {
  // No coordinator there: registration fails and is retried; each retry says why at debug.
  const std::string err = dir_ + "/worker-debug.err";
  MuralProcess w(WORKER_BIN, WorkerArgs("127.0.0.1:1", {"--log-level", "debug"}), err);
  const std::string debug = Prefix("mural-worker", w, "debug") + "registering: ";
  std::string log;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((log = ReadFile(err)).find(debug) == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_THAT(log, HasSubstr(debug)) << log;
  EXPECT_THAT(log, HasSubstr("; retrying\n"));
  StopCleanly(w);
  EXPECT_EQ(w.Line(), "");  // never registered, so no ready line
}

TEST_F(DaemonLogTest, ALevelThatIsNotOneOfTheSixIsRefusedNamingThem) {
  for (const std::string bad : {"loud", "WARN", "warning", "critical"}) {
    const std::string why = "--log-level: " + bad + " not in " + kLevels + " ";
    const std::vector<std::string> c = CoordinatorArgs({"--log-level", bad});
    testing::ExpectUsageError(RunBounded(COORDINATOR_BIN, c, dir_), "mural-coordinator", why,
                              absl::StrJoin(c, " "));
    const std::vector<std::string> w = WorkerArgs("127.0.0.1:1", {"--log-level", bad});
    testing::ExpectUsageError(RunBounded(WORKER_BIN, w, dir_), "mural-worker", why,
                              absl::StrJoin(w, " "));
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/coordinator.db"));  // refused before it opened
}

TEST_F(DaemonLogTest, ClusterUpLogsAtItsLevelAndGivesItToTheDaemons) {
  const std::string err = dir_ + "/cluster.err";
  MuralProcess up(
      MURAL_BIN,
      {"cluster", "up", "--workers", "1", "--state-dir", dir_ + "/state", "--log-level", "debug"},
      err);
  const std::string debug = Prefix("mural cluster up", up, "debug");
  const std::string info = Prefix("mural cluster up", up, "info");
  EXPECT_THAT(up.Line(), HasSubstr("mural cluster: coordinator at 127.0.0.1:"));
  // The coordinator's debug lines came before its ready line, which came before this line.
  const std::string log = ReadFile(err);
  EXPECT_THAT(log, HasSubstr(debug + "mural-coordinator: started, pid "));
  EXPECT_THAT(log, HasSubstr("] debug: job limits: "));
  EXPECT_THAT(log, HasSubstr(debug + "worker local-1: started, pid "));
  StopCleanly(up);
  EXPECT_THAT(ReadFile(err), HasSubstr(info + "stopping 1 workers and the coordinator\n"));
}

}  // namespace
}  // namespace mural
