#include "agent/connection.h"

#include <deque>
#include <variant>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "agent/udp_socket.h"
#include "base/status_macros.h"
#include "sim/protocol/codec.h"

namespace mural::agent {
namespace {

class UdpConnection : public ServerConnection {
 public:
  UdpConnection(std::unique_ptr<UdpSocket> socket, int timeout_ms, ServerTiming timing)
      : socket_(std::move(socket)),
        timeout_ms_(timeout_ms),
        synch_(timing == ServerTiming::kSynch),
        real_time_(timing == ServerTiming::kRealTime) {}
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

  // Appendix C: narrow and low view (a see every visual tick) until a cycle of 3 sees is
  // followed by one of 2; the first see after that comes at 0 ms of its cycle, and there
  // the view goes back to normal and high (a see every 4 ticks: 0 ms, then 50 ms of the
  // next cycle, then none). What comes meanwhile is dropped.
  absl::Status Synchronize() {
    MURAL_RETURN_IF_ERROR(SendText("(change_view narrow low)"));
    int sees = -1;  // in the cycle being counted; -1 until a sense_body starts one
    int last = -1;  // in the cycle before it
    bool armed = false;
    for (int messages = 0; messages < kSynchronizeMessages; ++messages) {
      MURAL_ASSIGN_OR_RETURN(const std::string text, ReceiveText(timeout_ms_));
      absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(text);
      if (!m.ok()) continue;
      if (std::holds_alternative<protocol::ServerParamText>(*m)) Keep(*m);
      if (std::holds_alternative<protocol::SenseBody>(*m)) {
        armed = last == 3 && sees == 2;
        last = sees;
        sees = 0;
      } else if (std::holds_alternative<protocol::See>(*m) && sees >= 0) {
        if (armed) {
          MURAL_RETURN_IF_ERROR(SendText("(change_view normal high)"));
          synchronized_ = true;
          cycle_ = 0;
          return absl::OkStatus();
        }
        ++sees;
      }
    }
    return absl::UnavailableError(
        "no see schedule of 3, 3 and 2 per cycle in narrow and low view: not a real-time "
        "Soccer Server, or it sends see in synch_see mode");
  }

  absl::StatusOr<std::vector<protocol::ServerMessage>> Receive() override {
    if (real_time_) return ReceiveRealTime();
    std::vector<protocol::ServerMessage> out;
    bool have_body = false;
    int bodies = 0;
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
        // Two sense_bodies before one (think): the server stepped a cycle without this
        // player's (done), as it does for a player that joined while it waited for the
        // others' (the new player is asked from the next cycle on).
        if (bodies > 1) missed_ += bodies - 1;
        // And what came after the (think) and is here already: rcssserver reads a
        // trainer's commands only once it has sent (think), so the referee's hear of a
        // trainer's change that was answered before this Receive comes after it. Nothing
        // else comes between a (think) and the step this player's (done) lets happen.
        ReadWaiting(&out);
        return out;
      }
      if (std::holds_alternative<protocol::ServerParamText>(*m)) Keep(*m);
      if (std::holds_alternative<protocol::SenseBody>(*m)) {
        have_body = true;
        answered_ = false;
        ++bodies;
      }
      out.push_back(*std::move(m));
    }
  }

  absl::Status Send(const std::vector<protocol::PlayerCommand>& commands) override {
    std::string text;
    for (const protocol::PlayerCommand& c : commands) {
      text += protocol::FormatPlayerCommand(c);
      if (c.kind == protocol::PlayerCommand::Kind::kChangeView) synchronized_ = false;
    }
    if (!real_time_) {
      MURAL_RETURN_IF_ERROR(SendText(text + "(done)"));
      answered_ = true;
      return absl::OkStatus();
    }
    if (text.empty()) return absl::OkStatus();
    MURAL_RETURN_IF_ERROR(SendText(text));
    // Did the next cycle's sense_body come before these commands went? Then they answer a
    // cycle that is over: the cycle was missed. What was read is the next Receive's.
    const int before = bodies_waiting_;
    Drain();
    if (before == 0 && bodies_waiting_ > 0) ++missed_;
    return absl::OkStatus();
  }

  bool AwaitsStep() override {
    if (!answered_) return false;
    while (true) {
      absl::StatusOr<std::string> text = socket_->Receive(0);
      if (!text.ok()) return true;
      const bool body = ReadAhead(*std::move(text));
      if (body) return false;
    }
  }

  absl::Status AwaitStep() override {
    while (AwaitsStep()) {
      MURAL_ASSIGN_OR_RETURN(std::string text, socket_->Receive(timeout_ms_));
      ReadAhead(std::move(text));
    }
    return absl::OkStatus();
  }

  const protocol::InitReply& init() const override { return init_; }
  int64_t missed_cycles() const override { return missed_; }
  const std::vector<protocol::ServerMessage>& server_params() const override { return params_; }

  void DropPending() override {
    if (!real_time_) return;
    Drain();  // counts the sense_bodies, so the see schedule stays known
    waiting_.clear();
    bodies_waiting_ = 0;
  }

 private:
  // Real time: the messages since the last Receive, up to and including the newest
  // sense_body, and in a cycle whose see comes at 0 ms that see too.
  absl::StatusOr<std::vector<protocol::ServerMessage>> ReceiveRealTime() {
    Drain();
    while (bodies_waiting_ == 0) {
      MURAL_ASSIGN_OR_RETURN(const std::string text, ReceiveText(timeout_ms_));
      Take(text);
    }
    if (synchronized_ && cycle_ % 3 == 0 &&
        !std::holds_alternative<protocol::See>(waiting_.back())) {
      // The see of this cycle leaves the server in the same tick as its sense_body.
      absl::StatusOr<std::string> text = ReceiveText(kEarlySeeMs);
      if (text.ok()) Take(*text);
      // No see: the schedule is lost (a view changed, datagrams dropped); stop waiting.
      if (!text.ok() || !std::holds_alternative<protocol::See>(waiting_.back())) {
        synchronized_ = false;
      }
    }
    missed_ += bodies_waiting_ - 1;
    bodies_waiting_ = 0;
    std::vector<protocol::ServerMessage> out;
    out.swap(waiting_);
    return out;
  }

  // The server's parameter messages, for server_params(); a change_player_type is news
  // of the moment, not a parameter.
  void Keep(const protocol::ServerMessage& m) {
    if (!absl::StartsWith(std::get<protocol::ServerParamText>(m).text, "(change_player_type")) {
      params_.push_back(m);
    }
  }

  // Synch mode, after a (think): the messages already waiting, without blocking, up to a
  // sense_body (which cannot come before this player's (done), but if it did it starts
  // the next cycle and is kept for it).
  void ReadWaiting(std::vector<protocol::ServerMessage>* out) {
    while (true) {
      absl::StatusOr<std::string> text = ReceiveText(0);
      if (!text.ok()) return;
      if (absl::StartsWith(*text, "(sense_body ") || absl::StartsWith(*text, "(think)")) {
        read_ahead_.push_front(*std::move(text));
        return;
      }
      absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(*text);
      if (!m.ok()) continue;
      if (std::holds_alternative<protocol::ServerParamText>(*m)) Keep(*m);
      out->push_back(*std::move(m));
    }
  }

  // Reads every datagram already waiting, without blocking.
  void Drain() {
    while (true) {
      absl::StatusOr<std::string> text = ReceiveText(0);
      if (!text.ok()) return;
      Take(*text);
    }
  }

  void Take(const std::string& text) {
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(text);
    if (!m.ok()) return;
    if (std::holds_alternative<protocol::ServerParamText>(*m)) Keep(*m);
    if (std::holds_alternative<protocol::SenseBody>(*m)) {
      ++bodies_waiting_;
      ++cycle_;
    }
    waiting_.push_back(*std::move(m));
  }

  // Messages Synchronize reads at most: about seven cycles of sense_body and 3 sees.
  static constexpr int kSynchronizeMessages = 64;
  // How long Receive waits for a see due at 0 ms after its sense_body.
  static constexpr int kEarlySeeMs = 20;

  // In real time, a cycle's messages are over after this long without another.
  static constexpr int kQuietMs = 20;
  // The first cycle's: longer than a synch server's 50 ms before-kick-off pause.
  static constexpr int kFirstQuietMs = 80;

  absl::Status SendText(const std::string& text) { return socket_->Send(text); }
  // Keeps a datagram for ReceiveText; a sense_body means the answered cycle was stepped.
  bool ReadAhead(std::string text) {
    const bool body = absl::StartsWith(text, "(sense_body ");
    if (body) answered_ = false;
    read_ahead_.push_back(std::move(text));
    return body;
  }

  absl::StatusOr<std::string> ReceiveText(int timeout_ms) {
    if (!read_ahead_.empty()) {
      std::string text = std::move(read_ahead_.front());
      read_ahead_.pop_front();
      return text;
    }
    return socket_->Receive(timeout_ms);
  }

  std::unique_ptr<UdpSocket> socket_;
  int timeout_ms_;
  bool synch_ = false;          // a (think) has come, or the server is known to be in synch mode
  bool ended_a_cycle_ = false;  // Receive has returned a cycle
  protocol::InitReply init_;
  // Real time.
  const bool real_time_;
  bool synchronized_ = false;                     // the see schedule of Appendix C holds
  int64_t cycle_ = 0;                             // sense_bodies since the view went back to normal
  std::vector<protocol::ServerMessage> waiting_;  // read, not yet returned
  int bodies_waiting_ = 0;                        // sense_bodies among them
  int64_t missed_ = 0;
  std::vector<protocol::ServerMessage> params_;
  std::deque<std::string> read_ahead_;  // datagrams AwaitStep read, for ReceiveText
  bool answered_ = false;               // synch: (done) sent, the next sense_body not yet read
};

}  // namespace

absl::StatusOr<std::unique_ptr<ServerConnection>> ConnectUdp(const std::string& host, int port,
                                                             const std::string& team, bool goalie,
                                                             int version, int timeout_ms,
                                                             ServerTiming timing) {
  MURAL_ASSIGN_OR_RETURN(std::unique_ptr<UdpSocket> socket, UdpSocket::Open(host, port));
  auto conn = std::make_unique<UdpConnection>(std::move(socket), timeout_ms, timing);
  const std::string init =
      absl::StrCat("(init ", team, " (version ", version, ")", goalie ? " (goalie)" : "", ")");
  MURAL_RETURN_IF_ERROR(conn->Handshake(init));
  if (timing == ServerTiming::kRealTime) MURAL_RETURN_IF_ERROR(conn->Synchronize());
  return std::unique_ptr<ServerConnection>(std::move(conn));
}

}  // namespace mural::agent
