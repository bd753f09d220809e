// A scratch directory with the two token files in it, and command lines of the daemons
// that would start there: what the tests that run mural-coordinator and mural-worker as
// processes share.
//
//   testing::DaemonDir d;
//   RunBounded(COORDINATOR_BIN, d.CoordinatorArgs({"--log-level", "warn"}), d.path());
#ifndef MURAL_TESTS_COMMON_DAEMON_DIR_H_
#define MURAL_TESTS_COMMON_DAEMON_DIR_H_

#include <string>
#include <vector>

#include "tests/common/files.h"
#include "tests/common/run_bounded.h"

namespace mural::testing {

class DaemonDir {
 public:
  DaemonDir() {
    WriteFile(dir_ + "/user.token", "user-token-for-tests-0123456789\n");
    WriteFile(dir_ + "/worker.token", "worker-token-for-tests-0123456789\n");
  }
  const std::string& path() const { return dir_; }

  // mural-coordinator on 127.0.0.1:0 (no HTTP) with its database and tokens here, then `extra`.
  std::vector<std::string> CoordinatorArgs(const std::vector<std::string>& extra) const {
    return With(
        {"--listen", "127.0.0.1:0", "--http-listen", "off", "--db", dir_ + "/coordinator.db",
         "--user-token-file", dir_ + "/user.token", "--worker-token-file", dir_ + "/worker.token"},
        extra);
  }
  // mural-worker to `coordinator` with the worker token here, then `extra`.
  std::vector<std::string> WorkerArgs(const std::string& coordinator,
                                      const std::vector<std::string>& extra) const {
    return With({"--coordinator", coordinator, "--token-file", dir_ + "/worker.token"}, extra);
  }

 private:
  static std::vector<std::string> With(std::vector<std::string> args,
                                       const std::vector<std::string>& extra) {
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  ScratchDir scratch_;
  const std::string dir_ = scratch_.path();
};

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_DAEMON_DIR_H_
