// A Soccer Server started for one trial: the user's command line (ours, `mural sim serve
// --synch --port {port} --seed {seed}`, or the rcssserver installed on the node) with its
// placeholders filled in, run by /bin/sh -c in its own process group (so `VAR=x cmd` works),
// and stopped by its PID (SIGTERM to the group, then waited for) when the object goes. Its
// stderr is kept in a temporary file, quoted when the server exits early.
//
//   auto server = SoccerServerProcess::Start(
//       "mural sim serve --synch --port {port} --seed {seed}", scenario.seed);
//   auto field = (*server)->Connect(absl::Seconds(5));
//
// Placeholders: {seed} (the trial's scenario seed, so that a fresh server per trial plays
// what the in-process world of the same seed plays), {int_seed} (that seed mod 2^31, for
// rcssserver's player::random_seed, an int: it draws the player types; rcssserver 19 has
// no seed for its noise), {port} (players; a free one is chosen),
// {trainer_port} (= {port}+1, the offline coach) and {coach_port} (= {port}+2). {port} is
// required: it is how this process finds the server.
#ifndef MURAL_ARENA_SOCCER_SERVER_H_
#define MURAL_ARENA_SOCCER_SERVER_H_

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "arena/field.h"

namespace mural::arena {

class SoccerServerProcess {
 public:
  // Errors: InvalidArgument for a command without {port}; Unavailable when no free port
  // triple is found or the shell cannot be started.
  static absl::StatusOr<std::unique_ptr<SoccerServerProcess>> Start(const std::string& command,
                                                                    uint64_t seed);
  ~SoccerServerProcess();
  SoccerServerProcess(const SoccerServerProcess&) = delete;
  SoccerServerProcess& operator=(const SoccerServerProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  const std::string& command() const { return command_; }  // as run, placeholders filled

  // A UDP field on the server once its trainer port answers, retried until `timeout`.
  // Errors: DeadlineExceeded naming the command when it never answers (or exited).
  absl::StatusOr<std::unique_ptr<Field>> Connect(absl::Duration timeout);

 private:
  SoccerServerProcess(pid_t pid, int port, std::string command, std::string stderr_path)
      : pid_(pid),
        port_(port),
        command_(std::move(command)),
        stderr_path_(std::move(stderr_path)) {}
  bool Exited();  // reaps it if it has
  void Stop();
  // How it ended (status or signal) and the last lines of its stderr.
  std::string ExitReason() const;

  pid_t pid_;
  int port_;
  std::string command_;
  std::string stderr_path_;  // the server's stderr, removed with this object
  bool reaped_ = false;
  int status_ = 0;  // waitpid's, once reaped
};

// The command with its placeholders filled in; InvalidArgument without {port}.
absl::StatusOr<std::string> FillServerCommand(const std::string& command, uint64_t seed, int port);

}  // namespace mural::arena

#endif  // MURAL_ARENA_SOCCER_SERVER_H_
