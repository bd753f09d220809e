// A small HTTP (or HTTPS) server for the daemons' side doors: the coordinator's /metrics,
// dashboard and JSON API (coordinator/dashboard.h), and the worker's /metrics. On cpp-httplib
// (Debian's libcpp-httplib-dev), kept behind this header so that only http_server.cc
// compiles it.
//
//   HttpServer http;
//   http.Get("/metrics", [&](const HttpServer::Request&) {
//     return HttpServer::Response{.content_type = std::string(metrics::kContentType),
//                                 .body = registry.Expose()};
//   });
//   absl::Status s = http.Start({.address = "127.0.0.1:0"});  // then http.port()
//
// Routes are paths served for GET (and HEAD) or POST, added before Start: exact paths, or
// with Match::kPrefix every path that starts with the given one (the handler reads the rest
// from Request::path); the first route added that matches wins. Any other path is 404, as
// cpp-httplib answers it. Request bodies are bounded at 1 MiB (413 beyond). Handlers run on the
// server's threads (Options::threads), several at once: they must be thread-safe. Who may listen
// where (loopback, TLS) is the caller's rule, not this class's. The destructor stops the
// server and waits for its threads.
#ifndef MURAL_BASE_HTTP_SERVER_H_
#define MURAL_BASE_HTTP_SERVER_H_

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace mural {

class HttpServer {
 public:
  struct Request {
    std::string method, path;
    std::string remote_addr;
    std::vector<std::pair<std::string, std::string>> headers;  // as sent
    std::string body;
    // The value of the first header named `name` (case-insensitive), "" when there is none.
    std::string Header(absl::string_view name) const;
  };
  struct Response {
    int status = 200;
    std::string content_type = "text/plain; charset=utf-8";
    std::string body;
    std::vector<std::pair<std::string, std::string>> headers{};  // added to the response
  };
  using Handler = std::function<Response(const Request&)>;
  enum class Match { kExact, kPrefix };

  struct Options {
    // HOST:PORT or [IPv6]:PORT; port 0: a free one the system picks (see port()).
    std::string address{};
    // Both given: HTTPS with this PEM chain and key; both empty: plaintext.
    std::string tls_cert{}, tls_key{};
    // Requests served at once. Scrapes are few; a dashboard's viewers are few.
    int threads = 4;
  };

  HttpServer();
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Before Start.
  void Get(const std::string& path, Handler handler, Match match = Match::kExact);
  void Post(const std::string& path, Handler handler, Match match = Match::kExact);

  // Listening and serving on threads of its own when it returns OK. INVALID_ARGUMENT for an
  // address that is not HOST:PORT or TLS files that cannot be used; UNAVAILABLE when the
  // address cannot be bound (taken, or not this machine's). Once only.
  absl::Status Start(const Options& options);
  // The port it listens on (the one chosen for port 0); 0 before Start.
  int port() const;
  // Stops serving and joins its threads (the destructor does too). Idempotent.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mural

#endif  // MURAL_BASE_HTTP_SERVER_H_
