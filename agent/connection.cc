#include "agent/connection.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <variant>

#include "absl/strings/str_cat.h"
#include "sim/protocol/codec.h"

namespace mural::agent {
namespace {

class UdpConnection : public ServerConnection {
 public:
  UdpConnection(int fd, sockaddr_in server, int timeout_ms)
      : fd_(fd), server_(server), timeout_ms_(timeout_ms) {}
  ~UdpConnection() override {
    (void)SendText("(bye)");  // best effort: the server forgets us either way
    ::close(fd_);
  }

  absl::Status Handshake(const std::string& init_text) {
    if (absl::Status s = SendText(init_text); !s.ok()) return s;
    absl::StatusOr<std::string> reply = ReceiveText(timeout_ms_);
    if (!reply.ok()) return reply.status();
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(*reply);
    if (!m.ok()) return absl::UnavailableError(absl::StrCat("bad init reply: ", *reply));
    if (const auto* r = std::get_if<protocol::Reply>(&*m)) {
      return absl::FailedPreconditionError(absl::StrCat("server refused: ", r->text));
    }
    const auto* init = std::get_if<protocol::InitReply>(&*m);
    if (!init) return absl::UnavailableError(absl::StrCat("unexpected reply: ", *reply));
    init_ = *init;
    return absl::OkStatus();
  }

  absl::StatusOr<std::vector<protocol::ServerMessage>> Receive() override {
    std::vector<protocol::ServerMessage> out;
    bool have_body = false;
    while (true) {
      // Synch mode ends a cycle with (think); in real time a cycle is over when its
      // sense_body has come and the line stays quiet for a moment.
      absl::StatusOr<std::string> text = ReceiveText(have_body ? kQuietMs : timeout_ms_);
      if (!text.ok()) {
        if (have_body && absl::IsDeadlineExceeded(text.status())) return out;
        return text.status();
      }
      absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(*text);
      if (!m.ok()) continue;  // messages we do not model (e.g. player_type) are skipped
      if (std::holds_alternative<protocol::Think>(*m)) return out;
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
  absl::Status SendText(const std::string& text) {
    if (::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&server_),
                 sizeof server_) < 0) {
      return absl::UnavailableError(absl::StrCat("send: ", std::strerror(errno)));
    }
    return absl::OkStatus();
  }

  static constexpr int kQuietMs = 20;

  absl::StatusOr<std::string> ReceiveText(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready <= 0) return absl::DeadlineExceededError("no message from the server");
    char buf[16384];
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return absl::UnavailableError(absl::StrCat("recv: ", std::strerror(errno)));
    server_ = from;  // the dedicated port after init
    std::string text(buf, static_cast<size_t>(n));
    if (size_t nul = text.find('\0'); nul != std::string::npos) text.resize(nul);
    return text;
  }

  int fd_;
  sockaddr_in server_;
  int timeout_ms_;
  protocol::InitReply init_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<ServerConnection>> ConnectUdp(const std::string& host, int port,
                                                             const std::string& team, bool goalie,
                                                             int version, int timeout_ms) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    return absl::InvalidArgumentError(absl::StrCat("cannot resolve ", host));
  }
  sockaddr_in server = *reinterpret_cast<sockaddr_in*>(res->ai_addr);
  ::freeaddrinfo(res);
  server.sin_port = htons(static_cast<uint16_t>(port));
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return absl::UnavailableError(absl::StrCat("socket: ", std::strerror(errno)));
  auto conn = std::make_unique<UdpConnection>(fd, server, timeout_ms);
  const std::string init =
      absl::StrCat("(init ", team, " (version ", version, ")", goalie ? " (goalie)" : "", ")");
  if (absl::Status s = conn->Handshake(init); !s.ok()) return s;
  return std::unique_ptr<ServerConnection>(std::move(conn));
}

}  // namespace mural::agent
