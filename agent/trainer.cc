#include "agent/trainer.h"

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

TrainerClient::~TrainerClient() { ::close(fd_); }

absl::StatusOr<std::unique_ptr<TrainerClient>> TrainerClient::Connect(const std::string& host,
                                                                      int port, int version,
                                                                      int timeout_ms) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res) {
    return absl::InvalidArgumentError(absl::StrCat("cannot resolve ", host));
  }
  sockaddr_in address = *reinterpret_cast<sockaddr_in*>(res->ai_addr);
  address.sin_port = htons(static_cast<uint16_t>(port));
  ::freeaddrinfo(res);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return absl::UnavailableError(absl::StrCat("socket: ", std::strerror(errno)));
  std::unique_ptr<TrainerClient> t(new TrainerClient(fd, timeout_ms));
  t->server_ = address;
  if (absl::Status s = t->SendText(absl::StrCat("(init (version ", version, "))")); !s.ok()) {
    return s;
  }
  while (true) {
    absl::StatusOr<std::string> text = t->ReceiveText();
    if (!text.ok()) return text.status();
    if (*text == "(init ok)") break;
    if (text->rfind("(error", 0) == 0) return absl::FailedPreconditionError(*text);
  }
  return t;
}

absl::Status TrainerClient::SendText(const std::string& text) {
  if (::sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&server_),
               sizeof server_) < 0) {
    return absl::UnavailableError(absl::StrCat("send: ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> TrainerClient::ReceiveText() {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms_) <= 0)
    return absl::DeadlineExceededError("no reply from the trainer port");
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

absl::StatusOr<protocol::ServerMessage> TrainerClient::Send(const std::string& command) {
  absl::StatusOr<std::vector<protocol::TrainerCommand>> parsed =
      protocol::ParseTrainerCommands(command);
  if (!parsed.ok()) return parsed.status();
  if (absl::Status s = SendText(command); !s.ok()) return s;
  while (true) {
    absl::StatusOr<std::string> text = ReceiveText();
    if (!text.ok()) return text.status();
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(*text);
    if (!m.ok()) continue;
    if (const auto* r = std::get_if<protocol::Reply>(&*m)) {
      if (r->kind == protocol::Reply::Kind::kError) {
        return absl::InvalidArgumentError(absl::StrCat("server: ", r->text));
      }
      return m;
    }
    if (const auto* v = std::get_if<protocol::GlobalView>(&*m); v && v->look) return m;
    // Anything else (see_global with the eye on, parameters) is not the reply.
  }
}

absl::Status TrainerClient::MoveBall(double x, double y, double vx, double vy) {
  return Send(absl::StrCat("(move (ball) ", x, " ", y, " 0 ", vx, " ", vy, ")")).status();
}

absl::Status TrainerClient::MovePlayer(const std::string& team, int unum, double x, double y,
                                       double body_deg, double vx, double vy) {
  return Send(absl::StrCat("(move (player ", team, " ", unum, ") ", x, " ", y, " ", body_deg, " ",
                           vx, " ", vy, ")"))
      .status();
}

absl::Status TrainerClient::ChangeMode(const std::string& mode) {
  return Send(absl::StrCat("(change_mode ", mode, ")")).status();
}

absl::Status TrainerClient::Recover() { return Send("(recover)").status(); }

absl::StatusOr<protocol::GlobalView> TrainerClient::Look() {
  absl::StatusOr<protocol::ServerMessage> m = Send("(look)");
  if (!m.ok()) return m.status();
  const auto* v = std::get_if<protocol::GlobalView>(&*m);
  if (!v) return absl::UnavailableError("look: no (ok look ...) reply");
  return *v;
}

}  // namespace mural::agent
