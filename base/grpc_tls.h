// Channel and server credentials from PEM files (DESIGN §4.6): TLS when certificate files
// are given, plaintext otherwise (loopback only, by the callers' rules).
//
//   absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> c =
//       ChannelCredentialsFor({.ca = "ca.pem"});              // verify the server
//   absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> s =
//       ServerCredentialsFor({.cert = "server.pem", .key = "server.key", .ca = "clients-ca.pem"});
//
// A file that cannot be read, a certificate without its key, or a key that is not the
// certificate's, is an error naming the files.
#ifndef MURAL_BASE_GRPC_TLS_H_
#define MURAL_BASE_GRPC_TLS_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "grpcpp/security/credentials.h"
#include "grpcpp/security/server_credentials.h"

namespace mural {

struct TlsFiles {
  // Client: the CA that signed the server's certificate (empty: the system's roots).
  // Server: the CA client certificates must be signed by (empty: none asked for).
  std::string ca;
  std::string cert, key;  // this side's certificate chain and private key
  bool any() const { return !ca.empty() || !cert.empty() || !key.empty(); }
};

// TLS when any file is named (a client certificate when cert and key are), else insecure.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentialsFor(
    const TlsFiles& files);

// TLS with cert and key (both required); with ca, every client must present a certificate
// signed by it. No files: insecure.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const TlsFiles& files);

// When the first certificate of a PEM file expires (its notAfter).
absl::StatusOr<absl::Time> CertificateNotAfter(const std::string& path);

// Addresses that never leave the machine: 127.x, localhost, [::1], unix sockets.
bool IsLoopbackAddress(const std::string& address);

}  // namespace mural

#endif  // MURAL_BASE_GRPC_TLS_H_
