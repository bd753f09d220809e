#include "base/grpc_tls.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "base/read_file.h"
#include "base/status_macros.h"

namespace mural {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& path) {
  MURAL_ASSIGN_OR_RETURN(std::string text, ReadSmallFile(path));
  if (!absl::StrContains(text, "-----BEGIN ")) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a PEM file"));
  }
  return text;
}

// The first certificate of a PEM chain (owned: X509_free).
X509* FirstCertificate(const std::string& pem) {
  BIO* bio = BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size()));
  if (!bio) return nullptr;
  X509* cert = PEM_read_bio_X509(bio, nullptr, nullptr, nullptr);
  BIO_free(bio);
  return cert;
}

// gRPC reports a key that is not the certificate's only as "cannot listen" (server) or
// "empty address list" (client): check here, naming both files.
absl::Status CheckKeyMatches(const TlsFiles& f, const std::string& cert_pem,
                             const std::string& key_pem) {
  X509* cert = FirstCertificate(cert_pem);
  if (!cert) return absl::InvalidArgumentError(absl::StrCat(f.cert, ": no certificate in it"));
  BIO* bio = BIO_new_mem_buf(key_pem.data(), static_cast<int>(key_pem.size()));
  EVP_PKEY* key = bio ? PEM_read_bio_PrivateKey(bio, nullptr, nullptr, nullptr) : nullptr;
  if (bio) BIO_free(bio);
  absl::Status status;
  if (!key) {
    status = absl::InvalidArgumentError(absl::StrCat(f.key, ": no private key in it"));
  } else if (X509_check_private_key(cert, key) != 1) {
    status = absl::InvalidArgumentError(absl::StrCat(
        f.key, " is not the private key of the certificate in ", f.cert, ": they do not match"));
  }
  ERR_clear_error();
  EVP_PKEY_free(key);
  X509_free(cert);
  return status;
}

// This side's certificate chain and private key, checked to belong together.
absl::StatusOr<std::pair<std::string, std::string>> ReadCertAndKey(const TlsFiles& f) {
  MURAL_ASSIGN_OR_RETURN(std::string cert, ReadPem(f.cert));
  MURAL_ASSIGN_OR_RETURN(std::string key, ReadPem(f.key));
  MURAL_RETURN_IF_ERROR(CheckKeyMatches(f, cert, key));
  return std::make_pair(std::move(cert), std::move(key));
}

absl::Status CheckPair(const TlsFiles& f) {
  if (f.cert.empty() != f.key.empty()) {
    return absl::InvalidArgumentError("a TLS certificate needs its key, and a key its certificate");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentialsFor(
    const TlsFiles& files) {
  if (!files.any()) return grpc::InsecureChannelCredentials();
  MURAL_RETURN_IF_ERROR(CheckPair(files));
  grpc::SslCredentialsOptions options;
  if (!files.ca.empty()) {
    MURAL_ASSIGN_OR_RETURN(options.pem_root_certs, ReadPem(files.ca));
  }
  if (!files.cert.empty()) {
    MURAL_ASSIGN_OR_RETURN(auto pair, ReadCertAndKey(files));
    options.pem_cert_chain = std::move(pair.first);
    options.pem_private_key = std::move(pair.second);
  }
  return grpc::SslCredentials(options);
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> ServerCredentialsFor(
    const TlsFiles& files) {
  if (!files.any()) return grpc::InsecureServerCredentials();
  if (files.cert.empty() || files.key.empty()) {
    return absl::InvalidArgumentError("TLS needs both --tls-cert and --tls-key");
  }
  MURAL_ASSIGN_OR_RETURN(auto pair, ReadCertAndKey(files));
  grpc::SslServerCredentialsOptions options(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  options.pem_key_cert_pairs.push_back({std::move(pair.second), std::move(pair.first)});
  if (!files.ca.empty()) {
    MURAL_ASSIGN_OR_RETURN(options.pem_root_certs, ReadPem(files.ca));
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

absl::StatusOr<absl::Time> CertificateNotAfter(const std::string& path) {
  MURAL_ASSIGN_OR_RETURN(const std::string pem, ReadPem(path));
  X509* cert = FirstCertificate(pem);
  if (!cert) return absl::InvalidArgumentError(absl::StrCat(path, ": no certificate in it"));
  struct tm when = {};
  const bool ok = ASN1_TIME_to_tm(X509_get0_notAfter(cert), &when) == 1;
  X509_free(cert);
  if (!ok) return absl::InvalidArgumentError(absl::StrCat(path, ": unreadable expiry date"));
  return absl::FromTM(when, absl::UTCTimeZone());
}

bool IsLoopbackAddress(const std::string& address) {
  return absl::StartsWith(address, "127.") || absl::StartsWith(address, "localhost:") ||
         absl::StartsWith(address, "[::1]:") || absl::StartsWith(address, "unix:") ||
         absl::StartsWith(address, "ipv4:127.") || absl::StartsWith(address, "dns:localhost:");
}

}  // namespace mural
