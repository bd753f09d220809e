// The trainer (offline coach) over UDP: places players and the ball for a scenario, sets
// the play mode and reads the ground truth with (look). It never decides for players.
//
//   absl::StatusOr<std::unique_ptr<TrainerClient>> t = TrainerClient::Connect("127.0.0.1", 6001);
//   (*t)->MovePlayer("Ref", 1, -10, 0, 0);
//   (*t)->ChangeMode("play_on");
//   absl::StatusOr<protocol::GlobalView> truth = (*t)->Look();
#ifndef MURAL_AGENT_TRAINER_H_
#define MURAL_AGENT_TRAINER_H_

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "agent/udp_socket.h"
#include "agent/world/world_model.h"
#include "sim/protocol/messages.h"

namespace mural::agent {

class TrainerClient {
 public:
  // Sends (init (version V)) to the trainer port and waits for (init ok) and the
  // server_param after it.
  static absl::StatusOr<std::unique_ptr<TrainerClient>> Connect(const std::string& host, int port,
                                                                int version = 15,
                                                                int timeout_ms = 5000);
  ~TrainerClient();

  // Whether the server runs in synch mode, from the server_param it sent on connecting
  // (true when that does not say).
  bool synch_mode() const { return synch_mode_; }
  // The server's number of player types, from its player_param (1 when that does not say),
  // and those of its player_type lines that came after it, by id.
  int player_types() const { return player_types_; }
  const std::map<int, PlayerType>& types() const { return types_; }

  // Sends trainer commands (text, checked by our codec first), each in a datagram of its
  // own after the reply to the one before, and returns the reply to the last one, matched
  // to its command: `(ok move)` answers move, `(ok look ...)` look; a
  // late `(ok ...)` of an earlier command, see_global, parameters and the server's
  // `(warning message_not_null_terminated)` are skipped. An `(error ...)` is
  // INVALID_ARGUMENT, any other `(warning ...)` FAILED_PRECONDITION, with the server's
  // reason. `(done)` gets no reply; a text of (done) alone is INVALID_ARGUMENT.
  absl::StatusOr<protocol::ServerMessage> Send(const std::string& command);

  // The names of a text's top-level commands: "(move (ball) 0 0)(look)" -> {move, look}.
  static std::vector<std::string> CommandNames(absl::string_view text);
  // The text of each top-level command: "(move (ball) 0 0) (look)" -> {"(move (ball) 0 0)",
  // "(look)"}.
  static std::vector<absl::string_view> CommandTexts(absl::string_view text);

  absl::Status MoveBall(double x, double y, double vx = 0, double vy = 0);
  absl::Status MovePlayer(const std::string& team, int unum, double x, double y, double body_deg,
                          double vx = 0, double vy = 0);
  absl::Status ChangeMode(const std::string& mode);
  absl::Status Recover();
  absl::Status ChangePlayerType(const std::string& team, int unum, int type);
  absl::StatusOr<protocol::GlobalView> Look();

 private:
  TrainerClient(std::unique_ptr<UdpSocket> socket, int timeout_ms)
      : socket_(std::move(socket)), timeout_ms_(timeout_ms) {}
  TrainerClient(const TrainerClient&) = delete;
  TrainerClient& operator=(const TrainerClient&) = delete;
  absl::StatusOr<std::string> ReceiveText();
  absl::StatusOr<protocol::ServerMessage> AwaitReply(const std::string& name);
  absl::Status SendText(const std::string& text);

  std::unique_ptr<UdpSocket> socket_;  // to the trainer port, then the port that answered
  int timeout_ms_;
  bool synch_mode_ = true;
  int player_types_ = 1;
  std::map<int, PlayerType> types_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_TRAINER_H_
