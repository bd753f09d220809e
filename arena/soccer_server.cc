#include "arena/soccer_server.h"

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"

extern char** environ;

namespace mural::arena {
namespace {

// A UDP socket bound to 127.0.0.1:port (0: any free port); -1 if it cannot be.
int BindUdp(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Three consecutive free UDP ports on loopback (players, trainer, coach), or 0. Free when
// looked at: the server binds them a moment later, and a start that loses the race fails
// to connect and says so.
int FreePortTriple() {
  for (int attempt = 0; attempt < 50; ++attempt) {
    const int fd = BindUdp(0);
    if (fd < 0) return 0;
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    const int port = ntohs(a.sin_port);
    std::vector<int> held = {fd};
    bool ok = port + 2 <= 65535;
    for (int k = 1; ok && k <= 2; ++k) {
      const int next = BindUdp(port + k);
      if (next < 0) ok = false;
      held.push_back(next);
    }
    for (int h : held) {
      if (h >= 0) ::close(h);
    }
    if (ok) return port;
  }
  return 0;
}

}  // namespace

absl::StatusOr<std::string> FillServerCommand(const std::string& command, uint64_t seed, int port) {
  if (command.find("{port}") == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(
        "soccer server command '", command,
        "' has no {port}: it is how the server is found (players on {port}, the "
        "trainer on {trainer_port} = {port}+1, the coach on {coach_port} = {port}+2)"));
  }
  return absl::StrReplaceAll(command, {{"{seed}", absl::StrCat(seed)},
                                       {"{int_seed}", absl::StrCat(seed % 2147483648ULL)},
                                       {"{port}", absl::StrCat(port)},
                                       {"{trainer_port}", absl::StrCat(port + 1)},
                                       {"{coach_port}", absl::StrCat(port + 2)}});
}

absl::StatusOr<std::unique_ptr<SoccerServerProcess>> SoccerServerProcess::Start(
    const std::string& command, uint64_t seed) {
  const int port = FreePortTriple();
  if (port == 0) return absl::UnavailableError("no three consecutive free UDP ports on loopback");
  absl::StatusOr<std::string> filled = FillServerCommand(command, seed, port);
  if (!filled.ok()) return filled.status();
  // The shell runs the line as a shell would (`VAR=x cmd`, `cd dir && cmd`), in a process
  // group of its own that the destructor stops whole. Its stdout (a ready line, a banner)
  // would mix with ours and is dropped; its stderr goes to a file whose end an error quotes
  // when the server exits (rcssserver says there why it would not start).
  char stderr_path[] = "/tmp/mural-soccer-server-XXXXXX";
  const int stderr_fd = ::mkstemp(stderr_path);
  if (stderr_fd < 0) {
    return absl::UnavailableError(
        absl::StrCat("no file for the server's stderr: ", std::strerror(errno)));
  }
  ::close(stderr_fd);
  const std::string script = *filled;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path, O_WRONLY | O_APPEND, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> argv = {const_cast<char*>("/bin/sh"), const_cast<char*>("-c"),
                             const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, "/bin/sh", &actions, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    ::unlink(stderr_path);
    return absl::UnavailableError(
        absl::StrCat("cannot start '", *filled, "': ", std::strerror(rc)));
  }
  return std::unique_ptr<SoccerServerProcess>(
      new SoccerServerProcess(pid, port, *filled, stderr_path));
}

bool SoccerServerProcess::Exited() {
  if (reaped_) return true;
  if (::waitpid(pid_, &status_, WNOHANG) == pid_) reaped_ = true;
  return reaped_;
}

std::string SoccerServerProcess::ExitReason() const {
  std::string how = WIFEXITED(status_) ? absl::StrCat("exited with status ", WEXITSTATUS(status_))
                    : WIFSIGNALED(status_)
                        ? absl::StrCat("was killed by signal ", WTERMSIG(status_))
                        : "exited";
  std::string tail;
  if (std::FILE* f = std::fopen(stderr_path_.c_str(), "r")) {
    char buf[4096];
    const size_t n = std::fread(buf, 1, sizeof buf, f);
    std::fclose(f);
    tail.assign(buf, n);
  }
  // The last few lines say why; the banner before them does not.
  while (!tail.empty() && (tail.back() == '\n' || tail.back() == ' ')) tail.pop_back();
  std::vector<std::string> lines = absl::StrSplit(tail, '\n');
  if (lines.size() > 4) lines.erase(lines.begin(), lines.end() - 4);
  tail = absl::StrJoin(lines, " | ");
  return tail.empty() ? how : absl::StrCat(how, "; its stderr: ", tail);
}

SoccerServerProcess::~SoccerServerProcess() {
  Stop();
  ::unlink(stderr_path_.c_str());
}

void SoccerServerProcess::Stop() {
  // The group outlives the shell when the shell forked the server: stopped is when no
  // process of the group is left (the shell reaped, so its zombie does not count).
  auto group_gone = [this] { return Exited() && ::kill(-pid_, 0) != 0; };
  if (group_gone()) return;
  ::kill(-pid_, SIGTERM);  // its process group: the shell, the server and what it started
  for (int i = 0; i < 300 && !group_gone(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!group_gone()) {
    ::kill(-pid_, SIGKILL);
    if (!Exited()) ::waitpid(pid_, &status_, 0);
  }
}

absl::StatusOr<std::unique_ptr<Field>> SoccerServerProcess::Connect(absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  absl::Status last;
  while (absl::Now() < deadline) {
    if (Exited()) {
      return absl::UnavailableError(absl::StrCat("soccer server '", command_, "' ", ExitReason()));
    }
    // Until the server has bound its trainer port, an init sent there waits out the
    // trainer's whole receive timeout: try only once the port is taken.
    if (const int fd = BindUdp(port_ + 1); fd >= 0) {
      ::close(fd);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    absl::StatusOr<std::unique_ptr<Field>> field = UdpField("127.0.0.1", port_);
    if (field.ok()) return field;
    last = field.status();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return absl::DeadlineExceededError(
      absl::StrCat("soccer server '", command_, "' did not answer on ", port_ + 1, " within ",
                   absl::FormatDuration(timeout), ": ", last.message()));
}

}  // namespace mural::arena
