// The agent's one door to a soccer server. Two implementations share this interface: UDP
// (here: the Soccer Server text protocol, so the same agent plays on `mural sim serve` or on
// the real rcssserver unchanged) and in-process (arena/in_process_connection.h, which joins
// an agent to our simulator's World for trials without text or sockets). The agent sees
// only sim/protocol messages either way.
#ifndef MURAL_AGENT_CONNECTION_H_
#define MURAL_AGENT_CONNECTION_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "sim/protocol/messages.h"

namespace mural::agent {

class ServerConnection {
 public:
  virtual ~ServerConnection() = default;

  // The messages of the next cycle (sense_body, see, hear, ...). Over UDP this blocks
  // until the server's (think) in synch mode, or in real time until the cycle's
  // sense_body has come and 20 ms pass without another message; in-process it returns
  // what the world queued.
  virtual absl::StatusOr<std::vector<protocol::ServerMessage>> Receive() = 0;

  // This cycle's commands; over UDP in synch mode followed by (done).
  virtual absl::Status Send(const std::vector<protocol::PlayerCommand>& commands) = 0;

  // The init reply (side, uniform number, play mode) received on connecting.
  virtual const protocol::InitReply& init() const = 0;
};

// A player over UDP: sends (init TEAM (version V) [(goalie)]) to host:port, keeps the
// dedicated port the server answers from. `timeout_ms` bounds every wait. `synch_mode`: the
// server is known to run in synch mode, so only (think) ends a cycle from the first on;
// otherwise that is learnt from the first (think), and until then a quiet line ends one.
absl::StatusOr<std::unique_ptr<ServerConnection>> ConnectUdp(const std::string& host, int port,
                                                             const std::string& team, bool goalie,
                                                             int version = 15,
                                                             int timeout_ms = 5000,
                                                             bool synch_mode = false);

}  // namespace mural::agent

#endif  // MURAL_AGENT_CONNECTION_H_
