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

// A child with stdout on a pipe (for the coordinator's first line) or inherited.
struct Child {
  pid_t pid = -1;
  FILE* out = nullptr;
};

Child Spawn(const std::string& binary, std::vector<std::string> args, bool capture) {
  Child c;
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
  return c;
}

void StopChild(Child& c) {
  if (c.pid <= 0) return;
  ::kill(c.pid, SIGTERM);
  int status;
  ::waitpid(c.pid, &status, 0);
  c.pid = -1;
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
};

int Up(const UpFlags& f) {
  const int workers = f.workers;
  const std::string dir = StateDir(f.state_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::cerr << "mural cluster up: cannot create " << dir << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  for (const char* t : {"user.token", "worker.token"}) {
    if (absl::Status s = EnsureToken(dir + "/" + t); !s.ok()) {
      std::cerr << "mural cluster up: " << s.message() << "\n";
      return kExitFailure;
    }
  }
  InstallStopSignals();
  Child coordinator =
      Spawn(Sibling("mural-coordinator", "coordinator"),
            {"--listen", "127.0.0.1:0", "--db", dir + "/coordinator.db", "--user-token-file",
             dir + "/user.token", "--worker-token-file", dir + "/worker.token"},
            true);
  char line[512] = {};
  std::smatch m;
  std::string first;
  if (coordinator.out && std::fgets(line, sizeof line, coordinator.out)) first = line;
  if (coordinator.pid <= 0 || !std::regex_search(first, m, std::regex(R"(listening on (\S+))"))) {
    std::cerr << "mural cluster up: the coordinator did not start\n";
    StopChild(coordinator);
    return kExitFailure;
  }
  const std::string address = m[1];
  if (absl::Status s = WriteFileAtomically(dir + "/cluster", address + "\n"); !s.ok()) {
    std::cerr << "mural cluster up: " << s.message() << "\n";
    StopChild(coordinator);
    return kExitFailure;
  }
  std::vector<Child> pool;
  for (int i = 0; i < workers; ++i) {
    pool.push_back(Spawn(Sibling("mural-worker", "worker"),
                         {"--coordinator", address, "--token-file", dir + "/worker.token",
                          "--threads", "1", "--name", absl::StrCat("local-", i + 1)},
                         false));
  }
  std::cout << "mural cluster: coordinator at " << address << ", " << workers
            << " workers; state in " << dir << " (Ctrl-C stops it)" << std::endl;
  while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (Child& w : pool) StopChild(w);
  StopChild(coordinator);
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
  flags::OnRun(up, [f] { return Up(*f); });
  flags::Group(cluster);
}

}  // namespace mural::cli
