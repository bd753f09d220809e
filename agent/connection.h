// The agent's one door to a soccer server. Two implementations share this interface: UDP
// (here: the Soccer Server text protocol, so the same agent plays on `mural sim serve` or on
// the real rcssserver unchanged) and in-process (arena/in_process_connection.h, which joins
// an agent to our simulator's World for trials without text or sockets). The agent sees
// only sim/protocol messages either way.
#ifndef MURAL_AGENT_CONNECTION_H_
#define MURAL_AGENT_CONNECTION_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/protocol/messages.h"

namespace mural::agent {

class ServerConnection {
 public:
  virtual ~ServerConnection() = default;

  // The messages of the next cycle (sense_body, see, hear, parameter messages, ...). Over UDP this
  // blocks until the server's (think) in synch mode, or in real time until the cycle's sense_body
  // has come and 20 ms pass without another message; in-process it returns what the world queued.
  virtual absl::StatusOr<std::vector<protocol::ServerMessage>> Receive() = 0;

  // This cycle's commands; over UDP in synch mode followed by (done).
  virtual absl::Status Send(const std::vector<protocol::PlayerCommand>& commands) = 0;

  // The init reply (side, uniform number, play mode) received on connecting.
  virtual const protocol::InitReply& init() const = 0;

  // The parameter messages the server sent after init (server_param, player_param, the
  // player_type lines), kept for world models made later: Receive passes them on once, as
  // they come. Empty in-process, where a player gets its type's player_type just before
  // the change_player_type that gives it.
  virtual const std::vector<protocol::ServerMessage>& server_params() const {
    static const std::vector<protocol::ServerMessage> kNone;
    return kNone;
  }

  // The cycles the server stepped without this player's commands. In real time a cycle is
  // missed when its sense_body was still unread as the next one came (Receive returned
  // both), or when the commands answering it went out after the next sense_body had come.
  // In synch mode the server waits for every player it asked to think, so only a player
  // that joined while the server waited for the others misses one (its first Receive
  // returns two sense_bodies). Always 0 in-process.
  virtual int64_t missed_cycles() const { return 0; }

  // Synch mode over UDP: whether this player has answered a cycle (sent its (done)) and
  // the server has not yet sent that cycle's step (no sense_body has come since; what has
  // come is read, without blocking, and kept for the next Receive). Always false elsewhere.
  virtual bool AwaitsStep() { return false; }

  // Synch mode over UDP, once every player has answered a cycle: blocks until the server
  // has stepped it (this player's next sense_body has come; it stays for the next Receive).
  // A trainer command sent after it takes effect between this cycle's step and the next
  // cycle's commands, as it does in-process; sent before it, it races the last (done) and
  // may take effect before the step. Returns at once when AwaitsStep() is false.
  virtual absl::Status AwaitStep() { return absl::OkStatus(); }

  // Real time: drops every message already waiting (an idle player's backlog), so that the
  // next Receive starts with the cycle to come. Nothing to do elsewhere.
  virtual void DropPending() {}
};

// How a server's cycles end. kSynch: with (think), once every player said (done). kRealTime:
// every simulator_step, whatever the players do; the player then synchronizes with the
// server's visual clock (Appendix C of the dissertation; connection.cc). kLearn: unknown;
// a (think) says synch mode, and until one comes a quiet line ends a cycle.
enum class ServerTiming { kLearn, kSynch, kRealTime };

// A player over UDP: sends (init TEAM (version V) [(goalie)]) to host:port, keeps the
// dedicated port the server answers from. `timeout_ms` bounds every wait.
//
// With kRealTime the connection first synchronizes with the server's visual clock, as
// Appendix C describes (Tom Howard's procedure): in narrow and low view a see comes every
// 37.5 ms tick, 3, 3 and 2 to a cycle; at the first see after a cycle of 2 the view goes
// back to normal and high, and from then on sees come at 0 ms of one cycle and 50 ms of the
// next, none in the third. That takes up to about seven cycles, whose messages are dropped.
// Receive then returns as soon as a cycle's sense_body has come, and in the cycles whose see
// comes at 0 ms, with that see; the see at 50 ms is in the next cycle's messages. A
// change_view the agent sends ends the schedule (Receive no longer waits for a see).
absl::StatusOr<std::unique_ptr<ServerConnection>> ConnectUdp(
    const std::string& host, int port, const std::string& team, bool goalie, int version = 15,
    int timeout_ms = 5000, ServerTiming timing = ServerTiming::kLearn);

}  // namespace mural::agent

#endif  // MURAL_AGENT_CONNECTION_H_
