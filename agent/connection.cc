#include "agent/connection.h"

#include <variant>

#include "absl/strings/str_cat.h"
#include "agent/udp_socket.h"
#include "base/status_macros.h"
#include "sim/protocol/codec.h"

namespace mural::agent {
namespace {

class UdpConnection : public ServerConnection {
 public:
  UdpConnection(std::unique_ptr<UdpSocket> socket, int timeout_ms, bool synch)
      : socket_(std::move(socket)), timeout_ms_(timeout_ms), synch_(synch) {}
  ~UdpConnection() override {
    (void)socket_->Send("(bye)");  // best effort: the server forgets us either way
  }

  absl::Status Handshake(const std::string& init_text) {
    MURAL_RETURN_IF_ERROR(SendText(init_text));
    MURAL_ASSIGN_OR_RETURN(const std::string reply, ReceiveText(timeout_ms_));
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(reply);
    if (!m.ok()) return absl::UnavailableError(absl::StrCat("bad init reply: ", reply));
    if (const auto* r = std::get_if<protocol::Reply>(&*m)) {
      return absl::FailedPreconditionError(absl::StrCat("server refused: ", r->text));
    }
    const auto* init = std::get_if<protocol::InitReply>(&*m);
    if (!init) return absl::UnavailableError(absl::StrCat("unexpected reply: ", reply));
    init_ = *init;
    return absl::OkStatus();
  }

  absl::StatusOr<std::vector<protocol::ServerMessage>> Receive() override {
    std::vector<protocol::ServerMessage> out;
    bool have_body = false;
    while (true) {
      // Synch mode ends a cycle with (think); in real time a cycle is over when its
      // sense_body has come and the line stays quiet for a moment. Once a (think) has come
      // the server is in synch mode and only (think) ends a cycle: before kick-off it waits
      // 50 ms before each, and a quiet window ended the cycle early, so the player answered
      // twice per cycle (once blind) and its looking around ran out of step.
      // Right after init the server sends the sense_body of the current cycle, and a synch
      // server its first (think) 50 ms later: until a cycle has ended, the quiet window
      // outlasts that pause, or the sense_body would end a cycle of its own and the
      // player's (done) would answer a think not yet sent.
      const int quiet = ended_a_cycle_ ? kQuietMs : kFirstQuietMs;
      absl::StatusOr<std::string> text = ReceiveText(have_body && !synch_ ? quiet : timeout_ms_);
      if (!text.ok()) {
        if (have_body && absl::IsDeadlineExceeded(text.status())) {
          ended_a_cycle_ = true;
          return out;
        }
        return text.status();
      }
      absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(*text);
      if (!m.ok()) continue;  // messages we do not model (e.g. player_type) are skipped
      if (std::holds_alternative<protocol::Think>(*m)) {
        synch_ = true;
        ended_a_cycle_ = true;
        return out;
      }
      if (std::holds_alternative<protocol::ServerParamText>(*m)) continue;
      have_body |= std::holds_alternative<protocol::SenseBody>(*m);
      out.push_back(*std::move(m));
    }
  }

  absl::Status Send(const std::vector<protocol::PlayerCommand>& commands) override {
    std::string text;
    for (const protocol::PlayerCommand& c : commands) text += protocol::FormatPlayerCommand(c);
    text += "(done)";
    return SendText(text);
  }

  const protocol::InitReply& init() const override { return init_; }

 private:
  // In real time, a cycle's messages are over after this long without another.
  static constexpr int kQuietMs = 20;
  // The first cycle's: longer than a synch server's 50 ms before-kick-off pause.
  static constexpr int kFirstQuietMs = 80;

  absl::Status SendText(const std::string& text) { return socket_->Send(text); }
  absl::StatusOr<std::string> ReceiveText(int timeout_ms) { return socket_->Receive(timeout_ms); }

  std::unique_ptr<UdpSocket> socket_;
  int timeout_ms_;
  bool synch_ = false;          // a (think) has come, or the server is known to be in synch mode
  bool ended_a_cycle_ = false;  // Receive has returned a cycle
  protocol::InitReply init_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<ServerConnection>> ConnectUdp(const std::string& host, int port,
                                                             const std::string& team, bool goalie,
                                                             int version, int timeout_ms,
                                                             bool synch_mode) {
  MURAL_ASSIGN_OR_RETURN(std::unique_ptr<UdpSocket> socket, UdpSocket::Open(host, port));
  auto conn = std::make_unique<UdpConnection>(std::move(socket), timeout_ms, synch_mode);
  const std::string init =
      absl::StrCat("(init ", team, " (version ", version, ")", goalie ? " (goalie)" : "", ")");
  MURAL_RETURN_IF_ERROR(conn->Handshake(init));
  return std::unique_ptr<ServerConnection>(std::move(conn));
}

}  // namespace mural::agent
