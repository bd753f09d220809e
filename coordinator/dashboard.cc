#include "coordinator/dashboard.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/log.h"
#include "base/quote.h"
#include "coordinator/lease_table.h"
#include "coordinator/web_assets.h"

namespace mural::coordinator {
namespace {

using Request = HttpServer::Request;
using Response = HttpServer::Response;

constexpr absl::string_view kCookie = "mural_session";
constexpr char kJson[] = "application/json";
// The page's own script and style only; SVG and images from the page or its origin.
constexpr char kPagePolicy[] =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
    "connect-src 'self'; form-action 'self'; base-uri 'none'; frame-ancestors 'none'";

// Headers every answer carries: nothing cached, sniffed or framed, no referrer to other
// sites. (same-origin, not no-referrer: under no-referrer Chromium sends "Origin: null" with
// the page's own form posts, which CheckPost would refuse.)
void Harden(Response& r) {
  r.headers.emplace_back("Cache-Control", "no-store");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  r.headers.emplace_back("X-Frame-Options", "DENY");
  r.headers.emplace_back("Referrer-Policy", "same-origin");
}

Response Html(int status, std::string body) {
  Response r{.status = status, .content_type = "text/html; charset=utf-8", .body = std::move(body)};
  r.headers.emplace_back("Content-Security-Policy", kPagePolicy);
  Harden(r);
  return r;
}

int HttpStatus(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kOutOfRange:
      return 400;
    case absl::StatusCode::kUnauthenticated:
      return 401;
    case absl::StatusCode::kPermissionDenied:
      return 403;
    case absl::StatusCode::kNotFound:
      return 404;
    case absl::StatusCode::kFailedPrecondition:
    case absl::StatusCode::kAlreadyExists:
    case absl::StatusCode::kAborted:
      return 409;
    case absl::StatusCode::kResourceExhausted:
      return 429;
    case absl::StatusCode::kUnavailable:
      return 503;
    default:
      return 500;
  }
}

// {"error": {"code": 404, "status": "NOT_FOUND", "message": "..."}}
Response Error(const absl::Status& s) {
  const int status = HttpStatus(s.code());
  std::string message;
  for (const char c : BoundedMessage(s.message())) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      message += '\\';
      message += c;
    } else if (u < 0x20) {
      message += absl::StrFormat("\\u%04x", u);
    } else {
      message += c;
    }
  }
  std::string code_name = absl::StatusCodeToString(s.code());
  absl::AsciiStrToUpper(&code_name);
  absl::StrReplaceAll({{" ", "_"}}, &code_name);
  Response r{.status = status,
             .content_type = kJson,
             .body = absl::StrCat("{\"error\": {\"code\": ", status, ", \"status\": \"", code_name,
                                  "\", \"message\": \"", message, "\"}}\n")};
  Harden(r);
  return r;
}

Response Json(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  o.always_print_primitive_fields = true;
  std::string out;
  if (const auto s = google::protobuf::util::MessageToJsonString(m, &out, o); !s.ok()) {
    return Error(absl::InternalError(absl::StrCat("JSON: ", s.ToString())));
  }
  Response r{.status = 200, .content_type = kJson, .body = out + "\n"};
  Harden(r);
  return r;
}

std::string HtmlEscape(absl::string_view s) {
  return absl::StrReplaceAll(
      s, {{"&", "&amp;"}, {"<", "&lt;"}, {">", "&gt;"}, {"\"", "&quot;"}, {"'", "&#39;"}});
}

// application/x-www-form-urlencoded: the value of `name`, decoded; nullopt if absent or
// malformed.
std::optional<std::string> FormField(absl::string_view body, absl::string_view name) {
  for (absl::string_view pair : absl::StrSplit(body, '&')) {
    std::pair<absl::string_view, absl::string_view> kv =
        absl::StrSplit(pair, absl::MaxSplits('=', 1));
    if (kv.first != name) continue;
    std::string out;
    for (size_t i = 0; i < kv.second.size(); ++i) {
      const char c = kv.second[i];
      if (c == '+') {
        out += ' ';
      } else if (c == '%') {
        int v = 0;
        if (i + 2 >= kv.second.size()) return std::nullopt;
        if (!absl::SimpleHexAtoi(kv.second.substr(i + 1, 2), &v)) return std::nullopt;
        out += static_cast<char>(v);
        i += 2;
      } else {
        out += c;
      }
    }
    return out;
  }
  return std::nullopt;
}

// The value of cookie `name` in a Cookie header ("a=1; b=2"), "" when absent.
std::string CookieValue(absl::string_view header, absl::string_view name) {
  for (absl::string_view part : absl::StrSplit(header, ';')) {
    part = absl::StripAsciiWhitespace(part);
    if (absl::ConsumePrefix(&part, name) && absl::ConsumePrefix(&part, "=")) {
      return std::string(part);
    }
  }
  return "";
}

// A job output name the API serves (the names of experiment::RunFiles and skeletal.mpl):
// rl-ROLE-Kopp.mpl with ROLE of letters, digits, '_' or '-' (at most 64) and K in 1..5, and
// refined-N.mpl with N in 1..10 (a refinement round's plan).
bool IsOutputName(absl::string_view name) {
  for (absl::string_view fixed :
       {"skeletal.mpl", "merged.mpl", "report.json", "report.md", "curves.svg"}) {
    if (name == fixed) return true;
  }
  if (absl::string_view n = name;
      absl::ConsumePrefix(&n, "refined-") && absl::ConsumeSuffix(&n, ".mpl")) {
    int round = 0;
    return (n.size() == 1 || n == "10") && absl::SimpleAtoi(n, &round) && round >= 1 && round <= 10;
  }
  if (!absl::ConsumePrefix(&name, "rl-") || !absl::ConsumeSuffix(&name, "opp.mpl")) return false;
  if (name.size() < 3 || name[name.size() - 2] != '-' || name.back() < '1' || name.back() > '5') {
    return false;
  }
  const absl::string_view role = name.substr(0, name.size() - 2);
  if (role.size() > 64) return false;
  for (const char c : role) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  }
  return true;
}

const char* ContentTypeOf(absl::string_view name) {
  if (absl::EndsWith(name, ".json")) return "application/json";
  if (absl::EndsWith(name, ".md")) return "text/markdown; charset=utf-8";
  if (absl::EndsWith(name, ".svg")) return "image/svg+xml";
  return "text/plain; charset=utf-8";
}

// "7" -> 7; INVALID_ARGUMENT for anything but a positive decimal number.
absl::StatusOr<int64_t> JobId(absl::string_view text) {
  int64_t id = 0;
  if (text.empty() || text.size() > 18 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
      !absl::SimpleAtoi(text, &id) || id < 1) {
    return absl::InvalidArgumentError(absl::StrCat(QuoteInput(text), " is not a job id"));
  }
  return id;
}

}  // namespace

Dashboard::Dashboard(Coordinator* coordinator, Options options)
    : c_(coordinator), options_(std::move(options)) {}

std::string Dashboard::NewSecretLocked() {
  // options_.random is called, never copied: a copy would restart a test's sequence.
  const auto next = [this] { return options_.random ? options_.random() : RandomToken(); };
  const uint64_t high = next();
  return absl::StrFormat("%016x%016x", high, next());
}

void Dashboard::Install(HttpServer& http) {
  http.Get("/", [this](const Request& r) { return Page(r); });
  http.Get("/login", [this](const Request&) { return LoginPage(200, ""); });
  http.Post("/login", [this](const Request& r) { return Login(r); });
  http.Post("/logout", [this](const Request& r) { return Logout(r); });
  for (const auto& [path, type, body] :
       {std::tuple{"/static/dashboard.js", "text/javascript; charset=utf-8", web::kDashboardJs},
        std::tuple{"/static/dashboard.css", "text/css; charset=utf-8", web::kDashboardCss}}) {
    http.Get(path, [type = type, body = body](const Request&) {
      Response r{.status = 200, .content_type = type, .body = std::string(body)};
      Harden(r);
      return r;
    });
  }
  http.Get("/api/v1/session", [this](const Request& r) { return SessionInfo(r); });
  http.Get(
      "/api/v1/", [this](const Request& r) { return Get(r); }, HttpServer::Match::kPrefix);
  http.Post(
      "/api/v1/", [this](const Request& r) { return Post(r); }, HttpServer::Match::kPrefix);
}

Dashboard::Caller Dashboard::Identify(const Request& r) {
  Caller caller;
  if (const std::string authorization = r.Header("Authorization"); !authorization.empty()) {
    const std::optional<absl::string_view> token = BearerToken(authorization);
    if (!token) {
      caller.why = "authorization is not a bearer token";
      return caller;
    }
    caller.role = RoleOf(options_.tokens, *token);
    if (caller.role == Role::kNone) caller.why = "unknown token";
    return caller;
  }
  const std::string id = CookieValue(r.Header("Cookie"), kCookie);
  if (id.empty()) {
    caller.why = "no token: log in, or send Authorization: Bearer TOKEN";
    return caller;
  }
  absl::MutexLock lock(&mu_);
  auto it = sessions_.find(id);
  if (it == sessions_.end() || it->second.expires <= options_.clock->Now()) {
    if (it != sessions_.end()) sessions_.erase(it);
    caller.why = "the session has ended: log in again";
    return caller;
  }
  caller.role = it->second.role;
  caller.csrf = it->second.csrf;
  caller.session = id;
  return caller;
}

Response Dashboard::Page(const Request& r) {
  const Caller caller = Identify(r);
  if (caller.role != Role::kUser && caller.role != Role::kViewer) {
    // Someone who sent nothing just sees the form; a refused credential is said why.
    std::string why;
    if (caller.role == Role::kWorker) {
      why = "a worker token cannot open the dashboard";
    } else if (!r.Header("Authorization").empty() ||
               !CookieValue(r.Header("Cookie"), kCookie).empty()) {
      why = caller.why;
    }
    return LoginPage(401, why);
  }
  return Html(200, std::string(web::kIndexHtml));
}

Response Dashboard::LoginPage(int status, const std::string& message) {
  return Html(status,
              absl::StrReplaceAll(web::kLoginHtml, {{"<!--message-->", HtmlEscape(message)}}));
}

Response Dashboard::Login(const Request& r) {
  if (absl::Status s = CheckPost(r, Caller{}); !s.ok())
    return LoginPage(403, std::string(s.message()));
  const std::optional<std::string> token = FormField(r.body, "token");
  const Role role =
      token ? RoleOf(options_.tokens, absl::StripAsciiWhitespace(*token)) : Role::kNone;
  if (role != Role::kUser && role != Role::kViewer) {
    spdlog::warn("dashboard: login refused from {}: {}", r.remote_addr,
                 role == Role::kWorker ? "a worker token" : "unknown token");
    return LoginPage(
        401, role == Role::kWorker ? "a worker token cannot open the dashboard" : "unknown token");
  }
  std::string id;
  {
    absl::MutexLock lock(&mu_);
    id = NewSecretLocked();
    const absl::Time now = options_.clock->Now();
    std::erase_if(sessions_, [&](const auto& s) { return s.second.expires <= now; });
    while (sessions_.size() >= options_.max_sessions) {
      auto oldest = sessions_.begin();
      for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
        if (it->second.expires < oldest->second.expires) oldest = it;
      }
      sessions_.erase(oldest);
    }
    sessions_[id] = Session{role, NewSecretLocked(), now + options_.session_ttl};
  }
  spdlog::info("dashboard: {} logged in from {}", RoleName(role), r.remote_addr);
  Response out{.status = 303, .content_type = "text/plain; charset=utf-8", .body = "logged in\n"};
  out.headers.emplace_back("Location", "/");
  out.headers.emplace_back(
      "Set-Cookie",
      absl::StrCat(kCookie, "=", id, "; Path=/; HttpOnly; SameSite=Strict; Max-Age=",
                   absl::ToInt64Seconds(options_.session_ttl), options_.https ? "; Secure" : ""));
  Harden(out);
  return out;
}

Response Dashboard::Logout(const Request& r) {
  const Caller caller = Identify(r);
  if (caller.role == Role::kNone) return Error(absl::UnauthenticatedError(caller.why));
  if (absl::Status s = CheckPost(r, caller); !s.ok()) return Error(s);
  if (!caller.session.empty()) {
    absl::MutexLock lock(&mu_);
    sessions_.erase(caller.session);
  }
  Response out{.status = 200, .content_type = kJson, .body = "{}\n"};
  out.headers.emplace_back("Set-Cookie", absl::StrCat(kCookie,
                                                      "=; Path=/; HttpOnly; "
                                                      "SameSite=Strict; Max-Age=0"));
  Harden(out);
  return out;
}

absl::Status Dashboard::CheckPost(const Request& r, const Caller& caller) {
  // An Origin (browsers send one with every POST) must be this server's.
  if (const std::string origin = r.Header("Origin"); !origin.empty()) {
    const std::string self =
        absl::StrCat(options_.https ? "https://" : "http://", r.Header("Host"));
    if (origin != self) {
      return absl::PermissionDeniedError(
          absl::StrCat("a request from ", QuoteInput(origin), ", not from this server"));
    }
  }
  if (caller.csrf && !SameToken(r.Header("X-CSRF-Token"), *caller.csrf)) {
    return absl::PermissionDeniedError(
        "no or a wrong X-CSRF-Token: a session's POST carries the token of /api/v1/session");
  }
  return absl::OkStatus();
}

Response Dashboard::SessionInfo(const Request& r) {
  const Caller caller = Identify(r);
  if (absl::Status s = caller.role == Role::kNone ? absl::UnauthenticatedError(caller.why)
                                                  : Permit(caller.role, Access::kRead);
      !s.ok()) {
    return Error(s);
  }
  std::string body = absl::StrCat("{\"role\": \"", RoleName(caller.role), "\"");
  if (caller.csrf) absl::StrAppend(&body, ", \"csrf\": \"", *caller.csrf, "\"");
  Response out{.status = 200, .content_type = kJson, .body = body + "}\n"};
  Harden(out);
  return out;
}

Response Dashboard::Get(const Request& r) {
  const Caller caller = Identify(r);
  if (absl::Status s = caller.role == Role::kNone ? absl::UnauthenticatedError(caller.why)
                                                  : Permit(caller.role, Access::kRead);
      !s.ok()) {
    if (s.code() == absl::StatusCode::kPermissionDenied) {
      spdlog::warn("dashboard: refused GET {} from {}: {}", QuoteInput(r.path), r.remote_addr,
                   s.message());
    }
    return Error(s);
  }
  absl::string_view path = r.path;
  absl::ConsumePrefix(&path, "/api/v1/");
  if (path == "jobs") {
    absl::StatusOr<std::vector<mural::v1::Job>> jobs = c_->ListJobs();
    if (!jobs.ok()) return Error(jobs.status());
    mural::v1::ListJobsResponse out;
    for (mural::v1::Job& j : *jobs) *out.add_jobs() = std::move(j);
    return Json(out);
  }
  if (path == "workers") {
    mural::v1::ListWorkersResponse out;
    for (mural::v1::WorkerInfo& w : c_->Workers()) *out.add_workers() = std::move(w);
    return Json(out);
  }
  if (!absl::ConsumePrefix(&path, "jobs/")) {
    return Error(absl::NotFoundError(absl::StrCat("no API at ", QuoteInput(r.path))));
  }
  const std::vector<absl::string_view> parts = absl::StrSplit(path, absl::MaxSplits('/', 2));
  absl::StatusOr<int64_t> id = JobId(parts[0]);
  if (!id.ok()) return Error(id.status());
  if (parts.size() == 1) {
    absl::StatusOr<mural::v1::Job> job = c_->GetJob(*id);
    if (!job.ok()) return Error(job.status());
    return Json(*job);
  }
  if (parts.size() == 2 && parts[1] == "report") {
    absl::StatusOr<std::string> json = c_->Output(*id, "report.json");
    if (!json.ok()) return Error(json.status());
    mural::v1::Report report;
    report.set_json(*json);
    if (absl::StatusOr<std::string> md = c_->Output(*id, "report.md"); md.ok()) {
      report.set_markdown(*md);
    }
    if (absl::StatusOr<std::string> svg = c_->Output(*id, "curves.svg"); svg.ok()) {
      report.set_svg(*svg);
    }
    return Json(report);
  }
  if (parts.size() == 3 && parts[1] == "files") return Files(*id, std::string(parts[2]));
  return Error(absl::NotFoundError(absl::StrCat("no API at ", QuoteInput(r.path))));
}

Response Dashboard::Files(int64_t job, const std::string& name) {
  if (!IsOutputName(name)) {
    return Error(absl::NotFoundError(
        absl::StrCat("no file ", QuoteInput(name),
                     ": a job's files are skeletal.mpl, merged.mpl, rl-ROLE-Kopp.mpl, "
                     "refined-N.mpl, report.json, report.md and curves.svg")));
  }
  absl::StatusOr<std::string> text = c_->Output(job, name);
  if (!text.ok()) return Error(text.status());
  Response out{.status = 200, .content_type = ContentTypeOf(name), .body = *std::move(text)};
  out.headers.emplace_back("Content-Disposition",
                           absl::StrCat("attachment; filename=\"", name, "\""));
  // Opened on its own (curves.svg), a file runs nothing.
  out.headers.emplace_back("Content-Security-Policy",
                           "default-src 'none'; style-src 'unsafe-inline'; sandbox");
  Harden(out);
  return out;
}

Response Dashboard::Post(const Request& r) {
  const Caller caller = Identify(r);
  absl::Status allowed = caller.role == Role::kNone ? absl::UnauthenticatedError(caller.why)
                                                    : Permit(caller.role, Access::kWrite);
  if (allowed.ok()) allowed = CheckPost(r, caller);
  if (!allowed.ok()) {
    if (allowed.code() == absl::StatusCode::kPermissionDenied) {
      spdlog::warn("dashboard: refused POST {} from {}: {}", QuoteInput(r.path), r.remote_addr,
                   allowed.message());
    }
    return Error(allowed);
  }
  absl::string_view path = r.path;
  if (!absl::ConsumePrefix(&path, "/api/v1/jobs/") || !absl::ConsumeSuffix(&path, "/cancel")) {
    return Error(absl::NotFoundError(absl::StrCat("no API at ", QuoteInput(r.path))));
  }
  absl::StatusOr<int64_t> id = JobId(path);
  if (!id.ok()) return Error(id.status());
  absl::StatusOr<mural::v1::Job> job = c_->Cancel(*id);
  if (!job.ok()) return Error(job.status());
  spdlog::info("job {}: cancelled from {} (dashboard)", job->id(), r.remote_addr);
  return Json(*job);
}

}  // namespace mural::coordinator
