// A UDP client socket for the Soccer Server protocol: sends to the server and follows it to
// the dedicated port it answers from after an init (players and the trainer alike).
#ifndef MURAL_AGENT_UDP_SOCKET_H_
#define MURAL_AGENT_UDP_SOCKET_H_

#include <netinet/in.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace mural::agent {

class UdpSocket {
 public:
  // A socket toward host:port (IPv4; names are resolved).
  static absl::StatusOr<std::unique_ptr<UdpSocket>> Open(const std::string& host, int port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Sends `text` and a NUL byte, one datagram.
  absl::Status Send(const std::string& text);
  // The next datagram (without its NUL terminator); kDeadlineExceeded after `timeout_ms`.
  // Later sends go to wherever it came from.
  absl::StatusOr<std::string> Receive(int timeout_ms);

 private:
  UdpSocket(int fd, sockaddr_in server) : fd_(fd), server_(server) {}
  int fd_;
  sockaddr_in server_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_UDP_SOCKET_H_
