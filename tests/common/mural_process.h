// A binary as a child process of a test: started with arguments, its stdout read line by
// line (its stderr inherited, or written to a file when named), signalled and stopped by its PID
// (SIGTERM, then waited for; SIGKILL and a test failure if it hangs) when the object goes away.
// MuralProcess runs `mural`; MURAL_BIN (its path) is defined by the test's target.
#ifndef MURAL_TESTS_COMMON_MURAL_PROCESS_H_
#define MURAL_TESTS_COMMON_MURAL_PROCESS_H_

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

extern char** environ;

namespace mural::testing {

class MuralProcess {
 public:
#ifdef MURAL_BIN
  explicit MuralProcess(std::vector<std::string> args) : MuralProcess(MURAL_BIN, std::move(args)) {}
#endif
  MuralProcess(const std::string& binary, std::vector<std::string> args,
               const std::string& stderr_path = "") {
    int out[2];
    if (::pipe(out) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    if (!stderr_path.empty()) {
      posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(),
                                       O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    args.insert(args.begin(), binary);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);
    out_ = ::fdopen(out[0], "r");
  }
  MuralProcess(const MuralProcess&) = delete;
  MuralProcess& operator=(const MuralProcess&) = delete;
  ~MuralProcess() {
    Stop();
    if (out_) std::fclose(out_);
  }

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void Signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  // The next line of stdout ("" at its end).
  std::string Line() {
    char buf[4096];
    return out_ && std::fgets(buf, sizeof buf, out_) ? std::string(buf) : "";
  }
  // Waits for the exit; its status (-1 when it did not exit normally).
  int Wait() {
    int status = 0;
    if (pid_ > 0 && ::waitpid(pid_, &status, 0) == pid_) pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // Waits at most `limit` for the exit: its status, or -1 when it did not exit normally;
  // std::nullopt while it still runs after `limit` (then it is left running: Kill or Stop).
  std::optional<int> WaitFor(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (pid_ > 0) {
      const pid_t done = ::waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      if (done < 0 || std::chrono::steady_clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return pid_ > 0 ? std::nullopt : std::optional<int>(-1);
  }
  // SIGKILL and wait: for a process that may be stuck where SIGTERM is not handled.
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  // SIGTERM and wait. A process still running a minute later is hung, not slow: it is
  // killed and the test fails saying so, instead of waiting for ctest's timeout.
  void Stop() {
    if (pid_ <= 0) return;
    const pid_t pid = pid_;
    ::kill(pid_, SIGTERM);
    if (!WaitFor(std::chrono::seconds(60)).has_value()) {
      Kill();
      ADD_FAILURE() << "process " << pid << " did not stop within 60 s of SIGTERM; killed";
    }
  }

 private:
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
};

// `mural sim serve --port 0 ARGS...`, with the ports it printed on its first line.
class SimServer {
 public:
  explicit SimServer(std::vector<std::string> extra = {}) : process_(Args(std::move(extra))) {
    std::smatch m;
    const std::string first = process_.Line();
    if (std::regex_search(first, m, std::regex(R"(:(\d+) trainer (\d+) coach (\d+))"))) {
      player_port = std::stoi(m[1]);
      trainer_port = std::stoi(m[2]);
      coach_port = std::stoi(m[3]);
    }
  }
  bool ok() const { return process_.running() && player_port > 0; }
  // SIGTERM and wait: the server lost under its clients.
  void Stop() { process_.Stop(); }
  int player_port = 0, trainer_port = 0, coach_port = 0;

 private:
  static std::vector<std::string> Args(std::vector<std::string> extra) {
    std::vector<std::string> args = {"sim", "serve", "--port", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  MuralProcess process_;
};

}  // namespace mural::testing

#endif  // MURAL_TESTS_COMMON_MURAL_PROCESS_H_
