// The coordinator's web dashboard and its JSON API, on the HTTP listener of --http-listen
// beside /metrics (docs/monitoring.md#the-dashboard). The page (coordinator/web/, built
// into the binary) polls the API once a second; the API's bodies are the UserService's
// messages in protobuf's JSON mapping (field names as in the .proto, every field printed),
// so a JSON client and a gRPC one read the same thing.
//
//   Dashboard dashboard(coordinator, {.tokens = tokens});
//   dashboard.Install(http);  // before http.Start
//
// Routes (every one but /login, /static/* and /metrics needs the user or viewer role):
//   GET  /                              the page; without a valid token or session: the
//                                       login page (401)
//   GET  /login, POST /login            the login form; a good token (form field `token`)
//                                       opens a session: an HttpOnly, SameSite=Strict cookie
//                                       holding a random session id (never the token), 303 to /
//   POST /logout                        ends the session (CSRF-checked as below)
//   GET  /static/dashboard.js|.css      the page's script and style (no data; no token)
//   GET  /api/v1/session                {"role": "user"|"viewer", "csrf": TOKEN (sessions)}
//   GET  /api/v1/jobs                   mural.v1.ListJobsResponse
//   GET  /api/v1/jobs/ID                mural.v1.Job
//   GET  /api/v1/jobs/ID/report         mural.v1.Report (report.json, .md, curves.svg)
//   GET  /api/v1/jobs/ID/files/NAME     a job's output as a download: merged.mpl,
//                                       skeletal.mpl, rl-ROLE-Kopp.mpl, report.json,
//                                       report.md, curves.svg (Coordinator::Output)
//   GET  /api/v1/workers                mural.v1.ListWorkersResponse
//   POST /api/v1/jobs/ID/cancel         mural.v1.Job after Coordinator::Cancel: user only
//
// Who: `Authorization: Bearer TOKEN` (the user or viewer token; the worker's is refused), or
// the session cookie. No credentials or unknown ones: 401; a viewer posting or a worker
// token: 403. A POST with the session cookie must carry the session's CSRF token in
// X-CSRF-Token (the page reads it from /api/v1/session), and an Origin header, when sent,
// must be this server's: 403 otherwise. Errors of the API are JSON:
// {"error": {"code": 404, "status": "NOT_FOUND", "message": "..."}}; 400 for a malformed
// path or id, 404 for an unknown job or file, 409 for cancelling a job that ended. A
// refused request changes nothing.
//
// Thread-safe: the HTTP server's threads call it at once; sessions are under a mutex.
#ifndef MURAL_COORDINATOR_DASHBOARD_H_
#define MURAL_COORDINATOR_DASHBOARD_H_

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "base/clock.h"
#include "base/http_server.h"
#include "coordinator/auth.h"
#include "coordinator/coordinator.h"

namespace mural::coordinator {

class Dashboard {
 public:
  struct Options {
    // The user and viewer tokens are admitted; the worker token is refused (403).
    Tokens tokens;
    // Served over HTTPS: the session cookie gets Secure.
    bool https = false;
    // A session lasts this long from its login (then the login page again). Longer is
    // handier for a page left open, shorter limits what a stolen cookie is worth.
    absl::Duration session_ttl = absl::Hours(12);
    // Sessions kept at once; a login beyond it ends the oldest one.
    size_t max_sessions = 1024;
    // Where session expiry reads the time: a ManualClock in tests.
    Clock* clock = Clock::Real();
    // Random 64-bit values for session ids and CSRF tokens (two each): the kernel's.
    // Called with the dashboard's lock held.
    std::function<uint64_t()> random = nullptr;
  };

  // `coordinator` outlives this.
  Dashboard(Coordinator* coordinator, Options options);

  // Adds the routes above to `http` (before its Start).
  void Install(HttpServer& http);

 private:
  struct Session {
    Role role = Role::kNone;
    std::string csrf;
    absl::Time expires;
  };
  // Who sent a request: the role of its bearer token or of its session.
  struct Caller {
    Role role = Role::kNone;
    std::optional<std::string> csrf;  // set when it came by the session cookie
    std::string session;              // the session id then
    std::string why;                  // when role is kNone
  };
  Caller Identify(const HttpServer::Request& r);

  HttpServer::Response Page(const HttpServer::Request& r);
  HttpServer::Response LoginPage(int status, const std::string& message);
  HttpServer::Response Login(const HttpServer::Request& r);
  HttpServer::Response Logout(const HttpServer::Request& r);
  HttpServer::Response SessionInfo(const HttpServer::Request& r);
  HttpServer::Response Get(const HttpServer::Request& r);
  HttpServer::Response Post(const HttpServer::Request& r);
  HttpServer::Response Files(int64_t job, const std::string& name);
  // OK when `caller` may post: a CSRF token that matches its session's (cookie callers)
  // and an Origin, if sent, of this server.
  absl::Status CheckPost(const HttpServer::Request& r, const Caller& caller);
  // 128 random bits in hex (options_.random, called under mu_: it need not be thread-safe).
  std::string NewSecretLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  Coordinator* const c_;
  const Options options_;

  absl::Mutex mu_;
  std::map<std::string, Session> sessions_ ABSL_GUARDED_BY(mu_);  // session id ->
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_DASHBOARD_H_
