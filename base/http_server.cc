#include "base/http_server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "base/quote.h"

namespace mural {
namespace {

// "HOST:PORT" or "[V6]:PORT" -> host (brackets off) and port.
absl::Status SplitAddress(const std::string& address, std::string* host, int* port) {
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos || colon == 0 ||
      !absl::SimpleAtoi(address.substr(colon + 1), port) || *port < 0 || *port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat(QuoteInput(address), " is not HOST:PORT (a port in 0..65535)"));
  }
  *host = address.substr(0, colon);
  if (host->size() >= 2 && host->front() == '[' && host->back() == ']') {
    *host = host->substr(1, host->size() - 2);
  }
  return absl::OkStatus();
}

// A literal path as cpp-httplib's route pattern (a std::regex).
std::string PathPattern(const std::string& path) {
  std::string out;
  for (const char c : path) {
    if (std::string_view(".^$|()[]{}*+?\\").find(c) != std::string_view::npos) out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string HttpServer::Request::Header(absl::string_view name) const {
  for (const auto& [n, value] : headers) {
    if (absl::EqualsIgnoreCase(n, name)) return value;
  }
  return "";
}

struct HttpServer::Impl {
  struct Route {
    bool post = false;
    std::string pattern;  // cpp-httplib's: a regular expression matched against the whole path
    Handler handler;
  };
  std::vector<Route> routes;
  std::unique_ptr<httplib::Server> server;
  std::thread thread;
  std::atomic<bool> ended{false};  // listen_after_bind returned
  int port = 0;
};

HttpServer::HttpServer() : impl_(std::make_unique<Impl>()) {}

HttpServer::~HttpServer() { Stop(); }

void HttpServer::Get(const std::string& path, Handler handler, Match match) {
  impl_->routes.push_back(
      {false, PathPattern(path) + (match == Match::kPrefix ? ".*" : ""), std::move(handler)});
}

void HttpServer::Post(const std::string& path, Handler handler, Match match) {
  impl_->routes.push_back(
      {true, PathPattern(path) + (match == Match::kPrefix ? ".*" : ""), std::move(handler)});
}

absl::Status HttpServer::Start(const Options& options) {
  std::string host;
  int port = 0;
  if (absl::Status s = SplitAddress(options.address, &host, &port); !s.ok()) return s;
  if (options.tls_cert.empty() != options.tls_key.empty()) {
    return absl::InvalidArgumentError("HTTPS needs both a certificate and its key");
  }
  std::unique_ptr<httplib::Server> server;
  if (!options.tls_cert.empty()) {
    server =
        std::make_unique<httplib::SSLServer>(options.tls_cert.c_str(), options.tls_key.c_str());
  } else {
    server = std::make_unique<httplib::Server>();
  }
  if (!server->is_valid()) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot serve HTTPS with ", options.tls_cert, " and ", options.tls_key));
  }
  const size_t threads = static_cast<size_t>(std::max(1, options.threads));
  server->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // A kept-alive connection holds a thread until it idles this long, and so does Stop.
  server->set_keep_alive_timeout(2);
  server->set_read_timeout(5);
  server->set_write_timeout(5);
  server->set_payload_max_length(1 << 20);
  // cpp-httplib's default also sets SO_REUSEPORT, with which a second process binds a port
  // that is taken and the two share its connections: only SO_REUSEADDR (a restart finds
  // its port in TIME_WAIT).
  server->set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  for (const Impl::Route& route : impl_->routes) {
    auto serve = [handler = route.handler](const httplib::Request& in, httplib::Response& out) {
      Request r{in.method, in.path, in.remote_addr, {}, in.body};
      for (const auto& [name, value] : in.headers) r.headers.emplace_back(name, value);
      Response resp = handler(r);
      out.status = resp.status;
      for (const auto& [name, value] : resp.headers) out.set_header(name, value);
      out.set_content(std::move(resp.body), resp.content_type.c_str());
    };
    if (route.post) {
      server->Post(route.pattern, serve);
    } else {
      server->Get(route.pattern, serve);
    }
  }
  if (port == 0) {
    port = server->bind_to_any_port(host);
    if (port < 0) port = 0;
  } else if (!server->bind_to_port(host, port)) {
    port = 0;
  }
  if (port == 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", QuoteInput(options.address),
                     " (the port is taken, or the address is not this machine's)"));
  }
  httplib::Server* raw = server.get();
  impl_->server = std::move(server);
  impl_->port = port;
  std::atomic<bool>* ended = &impl_->ended;
  impl_->thread = std::thread([raw, ended] {
    raw->listen_after_bind();
    ended->store(true);
  });
  // stop() before the loop runs would be lost (cpp-httplib checks is_running), so Start
  // returns only once it runs.
  while (!raw->is_running() && !ended->load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (ended->load()) {
    Stop();
    return absl::UnavailableError(absl::StrCat("cannot serve on ", QuoteInput(options.address)));
  }
  return absl::OkStatus();
}

int HttpServer::port() const { return impl_->port; }

void HttpServer::Stop() {
  if (!impl_->server) return;
  impl_->server->stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->server.reset();
}

}  // namespace mural
