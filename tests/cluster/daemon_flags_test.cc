// The daemons' flags as an operator meets them (real processes): --help lists every flag
// with its help and default, and a bad value, an unknown flag or a missing flag stops the
// daemon at once with exit 2 and one line naming the flag, before it listens or connects.
// A daemon that took a bad flag would serve (or retry its coordinator) until RunBounded
// kills it, failing the test.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/daemon_dir.h"
#include "tests/common/files.h"
#include "tests/common/flag_output.h"
#include "tests/common/run_bounded.h"

namespace mural {
namespace {

using testing::Exited;
using testing::RunBounded;
using ::testing::StartsWith;

class DaemonFlagsTest : public ::testing::Test {
 protected:
  // A coordinator command line that would start, with `extra` at its end.
  std::vector<std::string> Coordinator(const std::vector<std::string>& extra) const {
    return daemons_.CoordinatorArgs(extra);
  }
  // A worker command line that would start (retrying a coordinator that is not there).
  std::vector<std::string> Worker(const std::vector<std::string>& extra) const {
    return daemons_.WorkerArgs("127.0.0.1:1", extra);
  }

  // `binary ARGS...`: refused as a usage error of `daemon`.
  void ExpectUsageError(const std::string& binary, const std::string& daemon,
                        const std::vector<std::string>& args, const std::string& what) {
    testing::ExpectUsageError(RunBounded(binary, args, dir_), daemon, what,
                              daemon + " " + absl::StrJoin(args, " "));
  }

  testing::DaemonDir daemons_;
  const std::string dir_ = daemons_.path();
};

TEST_F(DaemonFlagsTest, HelpListsEveryFlagWithItsHelpAndDefault) {
  const std::map<std::string, std::vector<std::string>> flags = {
      {COORDINATOR_BIN,
       {"--listen",
        "--health-listen",
        "--http-listen",
        "--db",
        "--user-token-file",
        "--worker-token-file",
        "--backup",
        "--viewer-token-file",
        "--lease-seconds",
        "--max-attempts",
        "--task-trials",
        "--rl-task-trials",
        "--tls-cert",
        "--tls-key",
        "--client-ca",
        "--allow-insecure",
        "--reflection",
        "--max-trials-per-phase",
        "--max-trials",
        "--max-cycle-limit",
        "--max-spec-bytes",
        "--max-plan-bytes",
        "--worker-expiry-seconds",
        "--max-workers",
        "--max-counted-cores",
        "--log-level"}},
      {WORKER_BIN,
       {"--coordinator", "--token-file", "--threads", "--name", "--soccer-server", "--tls-ca",
        "--tls-cert", "--tls-key", "--metrics-listen", "--exit-when-idle", "--log-level"}}};
  for (const auto& [binary, names] : flags) {
    const Exited r = RunBounded(binary, {"--help"}, dir_);
    EXPECT_EQ(r.code, 0) << binary;
    EXPECT_THAT(r.out, StartsWith("Usage: ")) << binary;
    const std::map<std::string, std::string> rows = testing::FlagRows(r.out);
    EXPECT_EQ(rows.size(), names.size() + 1) << r.out;  // and -h,--help
    for (const std::string& name : names) {
      const auto row = std::find_if(rows.begin(), rows.end(), [&](const auto& r) {
        return r.first == name || r.first.rfind(name + " ", 0) == 0;
      });
      ASSERT_NE(row, rows.end()) << binary << ": " << name << "\n" << r.out;
      EXPECT_NE(row->second, "") << binary << ": " << name << " has no help";
    }
  }
  const std::map<std::string, std::string> coordinator =
      testing::FlagRows(RunBounded(COORDINATOR_BIN, {"-h"}, dir_).out);
  EXPECT_EQ(coordinator.at("--lease-seconds INT:1.."), "task lease length (default: 20)");
  EXPECT_EQ(coordinator.at("--max-trials-per-phase INT:1.."),
            "a job's trials of one phase, all opponent counts, after --scale (default: "
            "10000000)");
  EXPECT_EQ(coordinator.at("--db FILE"), "SQLite file holding jobs and results (required)");
  const std::map<std::string, std::string> worker =
      testing::FlagRows(RunBounded(WORKER_BIN, {"-h"}, dir_).out);
  EXPECT_EQ(worker.at("--threads INT:1..4096|auto"),
            "trial threads; auto: the cores of the CPU limit of this container's cgroup "
            "(default: the machine's cores)");
  for (const auto& rows : {coordinator, worker}) {
    EXPECT_EQ(rows.at("--log-level LEVEL:{trace,debug,info,warn,error,off}"),
              "log to stderr what is at least this severe (default: info)");
  }
}

TEST_F(DaemonFlagsTest, TheCoordinatorRefusesBadFlagsBeforeItStarts) {
  const std::string c = "mural-coordinator";
  for (const std::string flag :
       {"--lease-seconds", "--max-attempts", "--task-trials", "--rl-task-trials",
        "--max-trials-per-phase", "--max-trials", "--max-cycle-limit", "--max-spec-bytes",
        "--max-plan-bytes", "--worker-expiry-seconds", "--max-workers", "--max-counted-cores"}) {
    for (const std::string value : {"0", "-1", "x", "1.5", "", " 3", "0x10"}) {
      ExpectUsageError(COORDINATOR_BIN, c, Coordinator({flag, value}), flag + ": ");
    }
  }
  ExpectUsageError(COORDINATOR_BIN, c, Coordinator({"--lease-seconds"}), "--lease-seconds: ");
  ExpectUsageError(COORDINATOR_BIN, c, Coordinator({"--frobnicate"}), "unknown flag --frobnicate ");
  ExpectUsageError(COORDINATOR_BIN, c, Coordinator({"--reflection=0"}),
                   "--reflection takes no value ");
  ExpectUsageError(COORDINATOR_BIN, c, {"--listen", "127.0.0.1:0"}, "--db is required ");
  for (const std::string value : {"x", "127.0.0.1", "127.0.0.1:x", "127.0.0.1:65536", ":80", ""}) {
    ExpectUsageError(COORDINATOR_BIN, c, Coordinator({"--http-listen", value}), "--http-listen: ");
  }
  ExpectUsageError(COORDINATOR_BIN, c,
                   Coordinator({"--lease-seconds", "20", "--worker-expiry-seconds", "39"}),
                   "--worker-expiry-seconds must be at least twice --lease-seconds ");
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/coordinator.db"));  // nothing was created
}

TEST_F(DaemonFlagsTest, TheWorkerRefusesBadFlagsBeforeItConnects) {
  const std::string w = "mural-worker";
  for (const std::string value : {"0", "-1", "x", "4097", "", "+2", "Auto", "auto2", " auto"}) {
    ExpectUsageError(WORKER_BIN, w, Worker({"--threads", value}), "--threads: ");
  }
  ExpectUsageError(WORKER_BIN, w, Worker({"--frobnicate"}), "unknown flag --frobnicate ");
  ExpectUsageError(WORKER_BIN, w, Worker({"extra"}), "unexpected argument 'extra' ");
  ExpectUsageError(WORKER_BIN, w, {"--coordinator", "127.0.0.1:1"}, "--token-file is required ");
  for (const std::string value : {"x", "127.0.0.1", "127.0.0.1:x", "127.0.0.1:65536", ":80"}) {
    ExpectUsageError(WORKER_BIN, w, Worker({"--metrics-listen", value}), "--metrics-listen: ");
  }
}

}  // namespace
}  // namespace mural
