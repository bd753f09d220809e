// The real-time bench (`mural bench realtime`): how many cycles players miss on a Soccer
// Server whose clock does not wait for them. Each player connects over UDP, synchronizes with
// the server's visual clock (agent/connection.h) and follows the ball with the FollowBall
// RAM, reading and answering its cycles on its own thread, or, for comparison, all players
// served one after another from one thread.
//
//   arena::RealTimeBenchOptions o;  // 12 players, 300 cycles, our real-time server
//   absl::StatusOr<arena::RealTimeFigures> f = arena::RunRealTimeBench(o);
#ifndef MURAL_ARENA_REALTIME_BENCH_H_
#define MURAL_ARENA_REALTIME_BENCH_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace mural::arena {

struct RealTimeBenchOptions {
  int players = 12;  // six per team
  int cycles = 300;  // each player reads this many cycles once play is on
  bool one_thread = false;
  // A running real-time server (players on port, trainer on port + 1); empty host: start
  // our simulator's real-time server in this process on free loopback ports.
  std::string host;
  int port = 0;
  uint64_t seed = 1;  // our server's
};

struct RealTimeFigures {
  std::vector<int64_t> missed;  // per player, in connection order
  std::vector<int64_t> cycles;  // per player: the cycles it read (sense_bodies)
  int64_t missed_total = 0;
  double missed_per_player_per_1000 = 0;  // missed_total * 1000 / the cycles read in all
  int64_t missed_max = 0;                 // the most any one player missed
  double seconds = 0;                     // wall time of play
};

// Errors: a server that cannot be reached, runs in synch mode, or goes away.
absl::StatusOr<RealTimeFigures> RunRealTimeBench(const RealTimeBenchOptions& options);

}  // namespace mural::arena

#endif  // MURAL_ARENA_REALTIME_BENCH_H_
