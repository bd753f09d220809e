// A short-lived command run to its end, with a bound: its exit code, stdout and stderr. A
// command still running when the bound passes is killed by its PID and the test fails, so a
// command that blocks (on a FIFO, reading /dev/zero, serving when it should have refused its
// flags) cannot hang the test.
//
//   Exited r = RunBounded(COORDINATOR_BIN, {"--frobnicate"}, scratch_dir);
//   EXPECT_EQ(r.code, 2);
//   EXPECT_EQ(r.err, "mural-coordinator: unknown flag --frobnicate (see ...)\n");
//
// With MURAL_BIN defined (the test target's `mural`), RunBounded(args, ...) runs `mural`.
#ifndef MURAL_TESTS_COMMON_RUN_BOUNDED_H_
#define MURAL_TESTS_COMMON_RUN_BOUNDED_H_

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "gtest/gtest.h"
#include "tests/common/files.h"

extern char** environ;

namespace mural::testing {

// A fresh directory for a test's files (RunBounded's output among them), removed with all
// in it when the object goes away.
class ScratchDir {
 public:
  ScratchDir() {
    char tmpl[] = "/tmp/mural_test.XXXXXX";
    if (::mkdtemp(tmpl) != nullptr) {
      path_ = tmpl;
    } else {
      ADD_FAILURE() << "cannot make a scratch directory under /tmp";
    }
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct Exited {
  int code = -1;  // -1: killed after the wait (or did not start)
  std::string out;
  std::string err;
};

// `binary ARGS...` in `cwd` (empty: this test's), stdout and stderr to files in `scratch`.
inline Exited RunBounded(const std::string& binary, std::vector<std::string> args,
                         const std::string& scratch, const std::string& cwd = "",
                         std::chrono::milliseconds limit = std::chrono::seconds(10)) {
  const std::string out_path = scratch + "/stdout", err_path = scratch + "/stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  args.insert(args.begin(), binary);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, binary.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  Exited r;
  if (spawned != 0) {
    ADD_FAILURE() << "cannot start " << binary;
    return r;
  }
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  pid_t done = 0;
  while ((done = ::waitpid(pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    std::string command;
    for (size_t i = 1; i < args.size() && i < 4; ++i) command += " " + args[i];
    ADD_FAILURE() << binary << command << " still running after " << limit.count() << " ms; killed";
  } else if (done == pid && WIFEXITED(status)) {
    r.code = WEXITSTATUS(status);
  }
  r.out = ReadFile(out_path);
  r.err = ReadFile(err_path);
  return r;
}

#ifdef MURAL_BIN
inline Exited RunBounded(std::vector<std::string> args, const std::string& scratch,
                         const std::string& cwd = "",
                         std::chrono::milliseconds limit = std::chrono::seconds(10)) {
  return RunBounded(MURAL_BIN, std::move(args), scratch, cwd, limit);
}
#endif

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_RUN_BOUNDED_H_
