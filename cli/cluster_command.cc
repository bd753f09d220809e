#include "cli/cluster_command.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <regex>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/log.h"
#include "base/stop_signal.h"

extern char** environ;

namespace mural::cli {
namespace {

std::atomic<bool>& stop = StopFlag();

// A daemon binary: next to `mural` when installed, else in the build tree beside cli/.
std::string Sibling(const std::string& name, const std::string& build_subdir) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  for (const std::filesystem::path& p :
       {self.parent_path() / name, self.parent_path().parent_path() / build_subdir / name}) {
    if (std::filesystem::exists(p, ec)) return p.string();
  }
  return name;  // from PATH
}

// A child with stdout on a pipe (for the coordinator's first line) or inherited; its
// stderr (its log) is always inherited.
struct Child {
  std::string name;  // in this command's log: "mural-coordinator", "worker local-1"
  pid_t pid = -1;
  FILE* out = nullptr;
};

Child Spawn(const std::string& name, const std::string& binary, std::vector<std::string> args,
            bool capture) {
  Child c{.name = name};
  int fds[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (capture && ::pipe(fds) == 0) {
    posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
  }
  args.insert(args.begin(), binary);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  if (posix_spawnp(&c.pid, binary.c_str(), &actions, nullptr, argv.data(), environ) != 0) {
    c.pid = -1;
  }
  posix_spawn_file_actions_destroy(&actions);
  if (capture && fds[1] >= 0) {
    ::close(fds[1]);
    c.out = ::fdopen(fds[0], "r");
  }
  if (c.pid > 0) {
    spdlog::debug("{}: started, pid {}", name, c.pid);
  } else {
    spdlog::error("{}: cannot start {}", name, binary);
  }
  return c;
}

// A child that ended by itself (a crash, a refused token) is said once: nothing else would
// tell the operator that the cluster runs short.
void NoticeExit(Child& c) {
  int status = 0;
  if (c.pid <= 0 || ::waitpid(c.pid, &status, WNOHANG) != c.pid) return;
  if (WIFEXITED(status)) {
    spdlog::warn("{} (pid {}) exited with status {}", c.name, c.pid, WEXITSTATUS(status));
  } else {
    spdlog::warn("{} (pid {}) was killed by signal {}", c.name, c.pid, WTERMSIG(status));
  }
  c.pid = -1;
}

void StopChild(Child& c) {
  if (c.pid > 0) {
    ::kill(c.pid, SIGTERM);
    int status;
    ::waitpid(c.pid, &status, 0);
    c.pid = -1;
  }
  if (c.out) std::fclose(c.out);
  c.out = nullptr;
}

// A token of 32 hex digits from the kernel's generator, written 0600 unless the file exists.
absl::Status EnsureToken(const std::string& path) {
  if (std::filesystem::exists(path)) return absl::OkStatus();
  std::ifstream random("/dev/urandom", std::ios::binary);
  unsigned char bytes[16];
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
    return absl::InternalError("cannot read /dev/urandom");
  }
  std::string hex;
  for (unsigned char b : bytes) absl::StrAppend(&hex, absl::Hex(b, absl::kZeroPad2));
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return absl::InternalError(absl::StrCat(path, ": cannot create"));
  const std::string line = hex + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  return ok ? absl::OkStatus() : absl::InternalError(absl::StrCat(path, ": cannot write"));
}

struct UpFlags {
  int workers = 2;
  std::string state_dir;
  spdlog::level::level_enum log_level = spdlog::level::info;  // this command's and its children's
};

// The state directory with both tokens in it; false, having said why, when it cannot be.
bool PrepareStateDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    spdlog::error("cannot create {}: {}", dir, ec.message());
    return false;
  }
  for (const char* t : {"user.token", "worker.token"}) {
    if (absl::Status s = EnsureToken(dir + "/" + t); !s.ok()) {
      spdlog::error("{}", s.message());
      return false;
    }
  }
  return true;
}

// The coordinator, started on a free port, and the address from its ready line (empty, the
// coordinator stopped and the reason said, when it did not get that far).
std::string StartCoordinator(const UpFlags& f, const std::string& dir, Child& coordinator) {
  coordinator =
      Spawn("mural-coordinator", Sibling("mural-coordinator", "coordinator"),
            // No HTTP: its default port is one per machine, and several clusters
            // may run side by side (docs/monitoring.md).
            {"--listen", "127.0.0.1:0", "--http-listen", "off", "--db", dir + "/coordinator.db",
             "--user-token-file", dir + "/user.token", "--worker-token-file", dir + "/worker.token",
             "--log-level", log::LevelName(f.log_level)},
            true);
  char line[512] = {};
  std::smatch m;
  std::string first;
  if (coordinator.out && std::fgets(line, sizeof line, coordinator.out)) first = line;
  if (coordinator.pid <= 0 || !std::regex_search(first, m, std::regex(R"(listening on (\S+))"))) {
    spdlog::error("the coordinator did not start");
    StopChild(coordinator);
    return "";
  }
  const std::string address = m[1];
  if (absl::Status s = WriteFileAtomically(dir + "/cluster", address + "\n"); !s.ok()) {
    spdlog::error("{}", s.message());
    StopChild(coordinator);
    return "";
  }
  return address;
}

int Up(const UpFlags& f) {
  log::Init("mural cluster up", f.log_level);
  const std::string dir = StateDir(f.state_dir);
  if (!PrepareStateDir(dir)) return kExitFailure;
  InstallStopSignals();
  Child coordinator;
  const std::string address = StartCoordinator(f, dir, coordinator);
  if (address.empty()) return kExitFailure;
  std::vector<Child> pool;
  for (int i = 0; i < f.workers; ++i) {
    const std::string name = absl::StrCat("local-", i + 1);
    pool.push_back(
        Spawn(absl::StrCat("worker ", name), Sibling("mural-worker", "worker"),
              {"--coordinator", address, "--token-file", dir + "/worker.token", "--threads", "1",
               "--name", name, "--log-level", log::LevelName(f.log_level)},
              false));
  }
  std::cout << "mural cluster: coordinator at " << address << ", " << f.workers
            << " workers; state in " << dir << " (Ctrl-C stops it)" << std::endl;
  while (!stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    NoticeExit(coordinator);
    for (Child& w : pool) NoticeExit(w);
  }
  spdlog::info("stopping {} workers and the coordinator", f.workers);
  for (Child& w : pool) StopChild(w);
  StopChild(coordinator);
  std::error_code ec;
  std::filesystem::remove(dir + "/cluster", ec);
  std::cout << "mural cluster: stopped" << std::endl;
  return kExitOk;
}

}  // namespace

std::string StateDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x) return std::string(x) + "/mural";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.local/state/mural";
  return ".mural-state";
}

void AddClusterCommand(CLI::App& root) {
  CLI::App& cluster = *root.add_subcommand("cluster", "A cluster on this machine.");
  auto f = std::make_shared<UpFlags>();
  CLI::App& up = *cluster.add_subcommand(
      "up", "Start a coordinator and workers on loopback until Ctrl-C or SIGTERM.");
  flags::AddInteger(up, "--workers", f->workers, "worker processes", true)
      ->check(flags::InRange(0, 64));
  up.add_option("--state-dir", f->state_dir,
                "tokens, database, address (default $XDG_STATE_HOME/mural)")
      ->type_name("DIR");
  log::AddLevelFlag(up, f->log_level);
  flags::OnRun(up, [f] { return Up(*f); });
  flags::Group(cluster);
}

}  // namespace mural::cli
