// The simulator's network face: a UDP server speaking the Soccer Server text protocol, so
// that external clients (and our own agents over UDP) can play against it exactly as
// against rcssserver.
//
//   ServerOptions options;             // 127.0.0.1, ports 6000/6001/6002, real time
//   options.synch = true;
//   absl::StatusOr<std::unique_ptr<UdpServer>> server = UdpServer::Start(options);
//   (*server)->Run(&stop);             // until `stop` becomes true (another thread/signal)
//
// Ports: players talk to `port`, the trainer (offline coach) to `port + 1`, online coaches
// to `port + 2`; with port 0 a free P with P+1 and P+2 free too (see *_port()). Each
// client, after its init, is answered from a dedicated socket, and all its later messages
// go there, as with the real server.
//
// Timing: real-time mode runs rcssserver's StandardTimer from the server's start: a step
// and sense_body every simulator_step (100 ms), each player's see on its own visual clock
// (ticks of 37.5 ms on a 10 ms clock, so at a fixed offset within the cycle that depends on
// when the player connected and on its view mode). Before kick-off the clock stands at 0
// and nothing moves, but connected players get sense_body and see every cycle.
// server_param tells clients which mode runs (synch_mode). Synch mode runs cycles from the first
// player on, as the Soccer Server does: before kick-off the clock stands (nothing moves, the time
// stays 0) and each `(think)` follows a 50 ms pause; from kick-off on it sends `(think)`
// after each cycle's sensory messages and steps as soon as every client it asked (every
// player, and the trainer when its eye is on) has answered `(done)`, without sleeping. A
// client that joins during a cycle is asked from the next one on.
//
// Bad input gets `(error ...)` and changes nothing; no input crashes the server.
// Not thread-safe: Run() owns the server; Stop requests come through the atomic flag.
#ifndef MURAL_SIM_UDP_SERVER_H_
#define MURAL_SIM_UDP_SERVER_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "sim/params.h"

namespace mural::sim {

struct ServerOptions {
  // Loopback by default: the real server listens on every interface with no way to
  // restrict it; we do not.
  std::string bind = "127.0.0.1";
  int port = 6000;  // players; trainer port + 1, coach port + 2; 0: three consecutive free ports
  bool synch = false;
  uint64_t seed = 1;
  ServerParams params;
  std::string log_path;  // rcg game log, when set
};

class UdpServer {
 public:
  static absl::StatusOr<std::unique_ptr<UdpServer>> Start(const ServerOptions& options);
  ~UdpServer();

  int player_port() const;
  int trainer_port() const;
  int coach_port() const;

  // Serves until *stop is true (checked at least every 20 ms). Returns an error only for a
  // failure of the sockets themselves.
  absl::Status Run(const std::atomic<bool>* stop);

  // Cycles simulated so far (for tests and benchmarks).
  int64_t cycles() const;

 private:
  struct Impl;
  explicit UdpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mural::sim

#endif  // MURAL_SIM_UDP_SERVER_H_
