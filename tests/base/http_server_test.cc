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
