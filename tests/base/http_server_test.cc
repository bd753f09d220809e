#include "base/http_server.h"

#include <httplib.h>

#include <atomic>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/status_matchers.h"

namespace mural {
namespace {

using ::mural::testing::IsOk;
using ::mural::testing::StatusIs;
using ::testing::HasSubstr;

HttpServer::Response Hello(const HttpServer::Request& r) {
  return {.status = 200, .content_type = "text/plain; version=0.0.4", .body = "hello " + r.path};
}

TEST(HttpServerTest, ServesItsRoutesOnThePortItPicked) {
  HttpServer s;
  s.Get("/metrics", Hello);
  ASSERT_THAT(s.Start({.address = "127.0.0.1:0"}), IsOk());
  ASSERT_GT(s.port(), 0);
  httplib::Client c("127.0.0.1", s.port());
  httplib::Result r = c.Get("/metrics");
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->body, "hello /metrics");
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/plain; version=0.0.4");
  // Exact paths only: no prefix, no regular expression.
  for (const char* other : {"/", "/metrics/x", "/metricsx", "/metric."}) {
    httplib::Result o = c.Get(other);
    ASSERT_TRUE(o) << other;
    EXPECT_EQ(o->status, 404) << other;
  }
}

TEST(HttpServerTest, HandlersSeeTheRequestsHeaders) {
  HttpServer s;
  std::atomic<bool> seen{false};
  s.Get("/h", [&](const HttpServer::Request& r) {
    for (const auto& [name, value] : r.headers) {
      if (name == "X-Test" && value == "42") seen = true;
    }
    return HttpServer::Response{.body = r.method};
  });
  ASSERT_THAT(s.Start({.address = "127.0.0.1:0"}), IsOk());
  httplib::Client c("127.0.0.1", s.port());
  httplib::Result r = c.Get("/h", {{"X-Test", "42"}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "GET");
  EXPECT_TRUE(seen);
}

TEST(HttpServerTest, PostPrefixRoutesBodiesAndResponseHeaders) {
  HttpServer s;
  s.Get("/api/v1/jobs",
        [](const HttpServer::Request&) { return HttpServer::Response{.body = "list"}; });
  s.Get(
      "/api/v1/jobs/",
      [](const HttpServer::Request& r) { return HttpServer::Response{.body = "one " + r.path}; },
      HttpServer::Match::kPrefix);
  s.Post("/login", [](const HttpServer::Request& r) {
    return HttpServer::Response{.status = 303,
                                .body = r.body + " " + r.Header("x-csrf-token"),
                                .headers = {{"Set-Cookie", "a=b; HttpOnly"}, {"Location", "/"}}};
  });
  ASSERT_THAT(s.Start({.address = "127.0.0.1:0"}), IsOk());
  httplib::Client c("127.0.0.1", s.port());
  httplib::Result list = c.Get("/api/v1/jobs");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->body, "list");
  httplib::Result one = c.Get("/api/v1/jobs/7/report");
  ASSERT_TRUE(one);
  EXPECT_EQ(one->body, "one /api/v1/jobs/7/report");
  // The prefix is literal: no other path starts with it.
  httplib::Result other = c.Get("/api/v1/jobsx");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 404);
  // Header names are matched whatever their case; the response's headers are sent.
  httplib::Result post =
      c.Post("/login", {{"X-CSRF-Token", "t0k"}}, "token=abc", "application/x-www-form-urlencoded");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 303);
  EXPECT_EQ(post->body, "token=abc t0k");
  EXPECT_EQ(post->get_header_value("Set-Cookie"), "a=b; HttpOnly");
  EXPECT_EQ(post->get_header_value("Location"), "/");
  // A GET route takes no POST, and the reverse.
  httplib::Result wrong = c.Post("/api/v1/jobs", "", "text/plain");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 404);
  httplib::Result get_login = c.Get("/login");
  ASSERT_TRUE(get_login);
  EXPECT_EQ(get_login->status, 404);
}

TEST(HttpServerTest, ATakenPortIsUnavailableAndABadAddressInvalid) {
  HttpServer first;
  ASSERT_THAT(first.Start({.address = "127.0.0.1:0"}), IsOk());
  HttpServer second;
  EXPECT_THAT(second.Start({.address = absl::StrCat("127.0.0.1:", first.port())}),
              StatusIs(absl::StatusCode::kUnavailable, HasSubstr("cannot listen on")));
  for (const char* bad : {"127.0.0.1", "127.0.0.1:x", "127.0.0.1:70000", ":80", ""}) {
    HttpServer s;
    EXPECT_THAT(s.Start({.address = bad}), StatusIs(absl::StatusCode::kInvalidArgument)) << bad;
  }
  HttpServer half;
  EXPECT_THAT(half.Start({.address = "127.0.0.1:0", .tls_cert = "cert.pem"}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("both")));
  HttpServer missing;
  EXPECT_THAT(missing.Start({.address = "127.0.0.1:0",
                             .tls_cert = "/nonexistent/cert.pem",
                             .tls_key = "/nonexistent/key.pem"}),
              StatusIs(absl::StatusCode::kInvalidArgument, HasSubstr("HTTPS")));
}

TEST(HttpServerTest, IPv6LoopbackInBrackets) {
  HttpServer s;
  s.Get("/metrics", Hello);
  absl::Status started = s.Start({.address = "[::1]:0"});
  if (!started.ok()) GTEST_SKIP() << "no IPv6 loopback here: " << started.message();
  httplib::Client c("::1", s.port());
  httplib::Result r = c.Get("/metrics");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "hello /metrics");
}

TEST(HttpServerTest, StopEndsServingAndCanBeRepeated) {
  HttpServer s;
  s.Get("/metrics", Hello);
  ASSERT_THAT(s.Start({.address = "127.0.0.1:0"}), IsOk());
  const int port = s.port();
  s.Stop();
  s.Stop();
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(1);
  EXPECT_FALSE(c.Get("/metrics"));
}

}  // namespace
}  // namespace mural
