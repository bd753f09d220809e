// Where skill trials are played: our simulator in-process, or any Soccer-Server-compatible
// server over UDP, in synch mode or real time (players on its player port, the trainer on port + 1
// for placing objects and reading the ground truth with look).
//
// A field keeps a pool of connected players per team and hands them to trials; between
// trials they are parked off the pitch (a real server cannot disconnect players, and a
// team has at most 11).
#ifndef MURAL_ARENA_FIELD_H_
#define MURAL_ARENA_FIELD_H_

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "agent/connection.h"
#include "sim/world.h"

namespace mural::arena {

using Vec2 = Eigen::Vector2d;

struct Truth {
  Vec2 ball_pos{0, 0}, ball_vel{0, 0};
  struct Player {
    Vec2 pos{0, 0};
    double body = 0;  // radians
  };
  std::map<std::pair<std::string, int>, Player> players;  // by (team, uniform number)
  int time = 0;
};

class Field {
 public:
  virtual ~Field() = default;

  // The index-th pooled player of `team` (connected on first use).
  struct Player {
    agent::ServerConnection* connection;
    std::string team;
    int unum;
  };
  virtual absl::StatusOr<Player> GetPlayer(const std::string& team, int index) = 0;

  // The trainer's commands. An error is the server's (error ...) reply, or a lost server.
  virtual absl::Status MovePlayer(const std::string& team, int unum, const Vec2& pos,
                                  double body_deg) = 0;
  virtual absl::Status MoveBall(const Vec2& pos, const Vec2& vel) = 0;
  // The trainer's substitution: the player gets player type `type` (0 the default; the
  // server has player_types() of them) and fresh stamina.
  virtual absl::Status ChangePlayerType(const std::string& team, int unum, int type) = 0;
  virtual int player_types() const = 0;
  // How far from a player of `type` the ball may be for its kick to take effect
  // (player_size + ball_size + kickable_margin); the default type's for a type not known.
  virtual double KickableArea(int type) const = 0;
  virtual absl::Status PlayOn() = 0;
  // Moves every pooled player off the pitch (start of a trial).
  virtual absl::Status ParkAll() = 0;
  // After the trial's agents have sent this cycle's commands: pooled players not in the
  // trial send nothing (over UDP they still answer (done), or synch mode would wait) and
  // the world advances one cycle.
  virtual absl::Status FinishCycle(const std::vector<agent::ServerConnection*>& active) = 0;
  virtual absl::StatusOr<Truth> Look() = 0;

  // A remote server whose clock runs in real time (its server_param said synch_mode 0):
  // its players act each on its own thread, and FinishCycle only drops idle players'
  // messages. False for synch mode and in-process.
  virtual bool real_time() const { return false; }

  // The in-process world, or nullptr for a remote server.
  virtual sim::World* world() { return nullptr; }
};

// A fresh in-process World with the given seed (noise on by default).
std::unique_ptr<Field> InProcessField(uint64_t seed,
                                      const sim::ServerParams& params = sim::ServerParams());

// A remote server: players at host:port, trainer at host:port+1, in synch mode or in real
// time as its server_param says.
absl::StatusOr<std::unique_ptr<Field>> UdpField(const std::string& host, int port);

}  // namespace mural::arena

#endif  // MURAL_ARENA_FIELD_H_
