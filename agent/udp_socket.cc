#include "agent/udp_socket.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace mural::agent {

absl::StatusOr<std::unique_ptr<UdpSocket>> UdpSocket::Open(const std::string& host, int port) {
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
  return std::unique_ptr<UdpSocket>(new UdpSocket(fd, server));
}

UdpSocket::~UdpSocket() { ::close(fd_); }

absl::Status UdpSocket::Send(const std::string& text) {
  // NUL-terminated, as every Soccer Server client sends: the server answers a datagram whose
  // last byte is not NUL with (warning message_not_null_terminated) (clients of version 8 and
  // later), which a client would take for its command's reply.
  std::string datagram = text;
  datagram.push_back('\0');
  if (::sendto(fd_, datagram.data(), datagram.size(), 0,
               reinterpret_cast<const sockaddr*>(&server_), sizeof server_) < 0) {
    return absl::UnavailableError(absl::StrCat("send: ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> UdpSocket::Receive(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0)
    return absl::DeadlineExceededError("no message from the server");
  char buf[16384];
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) return absl::UnavailableError(absl::StrCat("recv: ", std::strerror(errno)));
  server_ = from;
  std::string text(buf, static_cast<size_t>(n));
  if (size_t nul = text.find('\0'); nul != std::string::npos) text.resize(nul);
  return text;
}

}  // namespace mural::agent
