// The dashboard's HTTP API on a real listener (127.0.0.1, port 0) over a real Coordinator and
// store: who may read and cancel (no token, viewer, user, worker; bearer and session cookie;
// CSRF and Origin), sessions ending, the JSON bodies (protobuf's JSON mapping of the
// coordinator's own messages) and the downloads. Time is a ManualClock: no wall-clock waits.
#include "coordinator/dashboard.h"

#include <google/protobuf/util/json_util.h>
#include <httplib.h>

#include <filesystem>
#include <memory>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "coordinator/store.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::IsOk;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kUser[] = "user-token-for-tests-0123456789";
constexpr char kWorker[] = "worker-token-for-tests-0123456789";
constexpr char kViewer[] = "viewer-token-for-tests-0123456789";

httplib::Headers Bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

std::string ProtoJson(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  o.always_print_primitive_fields = true;
  std::string out;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(m, &out, o).ok());
  return out + "\n";
}

template <typename M>
M FromJson(const std::string& json) {
  M m;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &m).ok()) << json;
  return m;
}

// The error body's fields, checked whole: {"error": {"code": C, "status": S, "message": ...}}.
void ExpectError(const httplib::Result& r, int code, const std::string& status,
                 const std::string& message_part = "") {
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, code) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  EXPECT_THAT(r->body, HasSubstr(absl::StrCat("{\"error\": {\"code\": ", code, ", \"status\": \"",
                                              status, "\", \"message\": \"")));
  EXPECT_THAT(r->body, HasSubstr(message_part));
}

class DashboardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A file per test: ctest runs each test in a process of its own, several at once.
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string db = ::testing::TempDir() + "/dashboard_test_" + test->test_suite_name() +
                           "_" + test->name() + ".db";
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
    absl::StatusOr<std::unique_ptr<Store>> store = Store::Open(db);
    ASSERT_THAT(store, IsOk());
    store_ = *std::move(store);
    Coordinator::Options options;
    options.clock = &clock_;
    coordinator_ = std::make_unique<Coordinator>(store_.get(), options);
    uint64_t n = 0;
    dashboard_ = std::make_unique<Dashboard>(
        coordinator_.get(),
        Dashboard::Options{.tokens = {kUser, kWorker, kViewer},
                           .session_ttl = absl::Hours(1),
                           .clock = &clock_,
                           .random = [n]() mutable { return 0x1234567800000000u + ++n; }});
    dashboard_->Install(http_);
    ASSERT_THAT(http_.Start({.address = "127.0.0.1:0"}), IsOk());
    client_ = std::make_unique<httplib::Client>("127.0.0.1", http_.port());
    host_ = absl::StrCat("127.0.0.1:", http_.port());
  }
  void TearDown() override {
    http_.Stop();
    coordinator_.reset();  // its job threads end
  }

  // A job that runs (no worker: it waits in training), submitted through the coordinator.
  int64_t RunningJob() {
    absl::StatusOr<mural::v1::Job> job =
        coordinator_->Submit(testing::SinglepassSpec(), testing::SinglepassPlan(), 0.01);
    EXPECT_THAT(job, IsOk());
    return job.ok() ? job->id() : 0;
  }

  // A job that ended done with its outputs, as the store holds one from an earlier run.
  int64_t DoneJob() {
    JobRecord r;
    r.spec = testing::SinglepassSpec();
    r.plan = testing::SinglepassPlan();
    absl::StatusOr<int64_t> id = store_->CreateJob(r);
    EXPECT_THAT(id, IsOk());
    for (const auto& [name, text] : outputs_)
      EXPECT_THAT(store_->PutOutput(*id, name, text), IsOk());
    EXPECT_THAT(store_->SetJobState(*id, experiment::JobState::JOB_STATE_DONE), IsOk());
    return *id;
  }

  // Logs in with `token`: the session cookie ("mural_session=ID"), "" when refused.
  std::string Login(const std::string& token) {
    httplib::Result r = client_->Post("/login", {{"Origin", "http://" + host_}}, "token=" + token,
                                      "application/x-www-form-urlencoded");
    if (!r || r->status != 303) return "";
    const std::string set = r->get_header_value("Set-Cookie");
    return set.substr(0, set.find(';'));
  }

  // The CSRF token of a session, from /api/v1/session.
  std::string Csrf(const std::string& cookie) {
    httplib::Result r = client_->Get("/api/v1/session", {{"Cookie", cookie}});
    if (!r || r->status != 200) return "";
    const std::string key = "\"csrf\": \"";
    const size_t at = r->body.find(key);
    if (at == std::string::npos) return "";
    return r->body.substr(at + key.size(), 32);
  }

  mural::v1::JobState StateOf(int64_t id) { return coordinator_->GetJob(id)->state(); }

  const std::map<std::string, std::string> outputs_ = {
      {"merged.mpl", "(plan Singlepass ...merged...)\n"},
      {"rl-A-1opp.mpl", "(plan Singlepass ...rl A 1...)\n"},
      {"report.json", "{\"plan\": \"Singlepass\"}\n"},
      {"report.md", "# Singlepass\n"},
      {"curves.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"/>\n"}};
  ManualClock clock_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<Coordinator> coordinator_;
  std::unique_ptr<Dashboard> dashboard_;
  HttpServer http_;
  std::unique_ptr<httplib::Client> client_;
  std::string host_;
};

TEST_F(DashboardTest, WithoutAGoodTokenTheApiIs401AndThePageTheLoginForm) {
  ExpectError(client_->Get("/api/v1/jobs"), 401, "UNAUTHENTICATED", "no token");
  ExpectError(client_->Get("/api/v1/jobs", Bearer("not-a-token-anyone-knows")), 401,
              "UNAUTHENTICATED", "unknown token");
  ExpectError(client_->Get("/api/v1/jobs", {{"Authorization", "Basic dXNlcjpwYXNz"}}), 401,
              "UNAUTHENTICATED", "not a bearer token");
  ExpectError(client_->Get("/api/v1/workers", {{"Cookie", "mural_session=forged"}}), 401,
              "UNAUTHENTICATED", "session has ended");
  // The worker's token is known but not for this API.
  ExpectError(client_->Get("/api/v1/jobs", Bearer(kWorker)), 403, "PERMISSION_DENIED",
              "a worker token cannot call the user API");
  for (const httplib::Headers& h :
       {httplib::Headers{}, Bearer("not-a-token-anyone-knows"), Bearer(kWorker)}) {
    httplib::Result page = client_->Get("/", h);
    ASSERT_TRUE(page);
    EXPECT_EQ(page->status, 401);
    EXPECT_THAT(page->body, HasSubstr("<form id=\"login\""));
    EXPECT_THAT(page->body, Not(HasSubstr("dashboard.js")));
  }
  httplib::Result wrong = client_->Get("/", Bearer("not-a-token-anyone-knows"));
  EXPECT_THAT(wrong->body, HasSubstr("unknown token"));
  // The script and style hold no data: no token needed.
  httplib::Result js = client_->Get("/static/dashboard.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  // Nothing was made: no session, no job.
  EXPECT_TRUE(coordinator_->ListJobs()->empty());
}

TEST_F(DashboardTest, JsonBodiesAreTheProtosJson) {
  const int64_t running = RunningJob();
  const int64_t done = DoneJob();
  for (const char* token : {kUser, kViewer}) {
    httplib::Result list = client_->Get("/api/v1/jobs", Bearer(token));
    ASSERT_TRUE(list);
    ASSERT_EQ(list->status, 200) << list->body;
    EXPECT_EQ(list->get_header_value("Content-Type"), "application/json");
    EXPECT_EQ(list->get_header_value("Cache-Control"), "no-store");
    mural::v1::ListJobsResponse want;
    const absl::StatusOr<std::vector<mural::v1::Job>> jobs = coordinator_->ListJobs();
    ASSERT_THAT(jobs, IsOk());
    for (const mural::v1::Job& j : *jobs) *want.add_jobs() = j;
    EXPECT_EQ(list->body, ProtoJson(want));
    const auto parsed = FromJson<mural::v1::ListJobsResponse>(list->body);
    ASSERT_EQ(parsed.jobs_size(), 2);
    EXPECT_EQ(parsed.SerializeAsString(), want.SerializeAsString());

    for (const int64_t id : {running, done}) {
      httplib::Result job = client_->Get(absl::StrCat("/api/v1/jobs/", id), Bearer(token));
      ASSERT_TRUE(job);
      ASSERT_EQ(job->status, 200);
      EXPECT_EQ(job->body, ProtoJson(*coordinator_->GetJob(id)));
      EXPECT_EQ(FromJson<mural::v1::Job>(job->body).id(), id);
    }
    // Every field is printed, with the .proto's names: the page reads zeros too.
    httplib::Result job = client_->Get(absl::StrCat("/api/v1/jobs/", running), Bearer(token));
    EXPECT_THAT(job->body, HasSubstr("\"state\":\"JOB_STATE_"));
    EXPECT_THAT(job->body, HasSubstr("\"opponent_counts\":[1,2,3,4,5]"));
    EXPECT_THAT(job->body, HasSubstr("\"eta_seconds\":0"));

    httplib::Result workers = client_->Get("/api/v1/workers", Bearer(token));
    ASSERT_TRUE(workers);
    EXPECT_EQ(workers->status, 200);
    EXPECT_EQ(workers->body, "{\"workers\":[]}\n");

    httplib::Result report =
        client_->Get(absl::StrCat("/api/v1/jobs/", done, "/report"), Bearer(token));
    ASSERT_TRUE(report);
    ASSERT_EQ(report->status, 200);
    const auto r = FromJson<mural::v1::Report>(report->body);
    EXPECT_EQ(r.json(), outputs_.at("report.json"));
    EXPECT_EQ(r.markdown(), outputs_.at("report.md"));
    EXPECT_EQ(r.svg(), outputs_.at("curves.svg"));
  }
  // A running job has no report yet; unknown jobs and paths are 404, a bad id 400.
  ExpectError(client_->Get(absl::StrCat("/api/v1/jobs/", running, "/report"), Bearer(kUser)), 404,
              "NOT_FOUND");
  ExpectError(client_->Get("/api/v1/jobs/99", Bearer(kUser)), 404, "NOT_FOUND", "no job 99");
  ExpectError(client_->Get("/api/v1/jobs/1x", Bearer(kUser)), 400, "INVALID_ARGUMENT",
              "not a job id");
  ExpectError(client_->Get("/api/v1/jobs/-1", Bearer(kUser)), 400, "INVALID_ARGUMENT");
  ExpectError(client_->Get("/api/v1/frobnicate", Bearer(kUser)), 404, "NOT_FOUND", "no API at");
}

TEST_F(DashboardTest, FilesAreDownloadsOfTheJobsOutputs) {
  const int64_t done = DoneJob();
  for (const auto& [name, text] : outputs_) {
    httplib::Result r =
        client_->Get(absl::StrCat("/api/v1/jobs/", done, "/files/", name), Bearer(kViewer));
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << name;
    EXPECT_EQ(r->body, text) << name;
    EXPECT_EQ(r->get_header_value("Content-Disposition"),
              absl::StrCat("attachment; filename=\"", name, "\""));
    EXPECT_THAT(r->get_header_value("Content-Security-Policy"), HasSubstr("sandbox"));
  }
  httplib::Result svg =
      client_->Get(absl::StrCat("/api/v1/jobs/", done, "/files/curves.svg"), Bearer(kUser));
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
  // Names that are no output's, and outputs the job does not have.
  for (const char* bad : {"spec.textpb", "rl-A-9opp.mpl", "rl--1opp.mpl", "rl-A;B-1opp.mpl",
                          "..%2Fmerged.mpl", "merged.mpl.bak"}) {
    ExpectError(client_->Get(absl::StrCat("/api/v1/jobs/", done, "/files/", bad), Bearer(kUser)),
                404, "NOT_FOUND", "no file");
  }
  ExpectError(
      client_->Get(absl::StrCat("/api/v1/jobs/", done, "/files/rl-B-2opp.mpl"), Bearer(kUser)), 404,
      "NOT_FOUND");
  ExpectError(client_->Get("/api/v1/jobs/99/files/merged.mpl", Bearer(kUser)), 404, "NOT_FOUND",
              "no job 99");
}

TEST_F(DashboardTest, AViewerReadsButCannotCancelAndAUserCan) {
  const int64_t id = RunningJob();
  const std::string cancel = absl::StrCat("/api/v1/jobs/", id, "/cancel");
  ExpectError(client_->Post(cancel, Bearer(kViewer), "", "text/plain"), 403, "PERMISSION_DENIED",
              "a viewer token is read-only");
  ExpectError(client_->Post(cancel, Bearer(kWorker), "", "text/plain"), 403, "PERMISSION_DENIED");
  ExpectError(client_->Post(cancel, {}, "", "text/plain"), 401, "UNAUTHENTICATED");
  EXPECT_NE(StateOf(id), mural::v1::JOB_STATE_CANCELLED);
  // A bearer token is no cookie a browser sends by itself: no CSRF token needed.
  httplib::Result ok = client_->Post(cancel, Bearer(kUser), "", "text/plain");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(FromJson<mural::v1::Job>(ok->body).state(), mural::v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(StateOf(id), mural::v1::JOB_STATE_CANCELLED);
  // An ended job cannot be cancelled again.
  ExpectError(client_->Post(cancel, Bearer(kUser), "", "text/plain"), 409, "FAILED_PRECONDITION",
              "has already ended");
  ExpectError(client_->Post("/api/v1/jobs/99/cancel", Bearer(kUser), "", "text/plain"), 404,
              "NOT_FOUND");
  ExpectError(client_->Post("/api/v1/jobs/x/cancel", Bearer(kUser), "", "text/plain"), 400,
              "INVALID_ARGUMENT");
}

TEST_F(DashboardTest, LoginSetsASessionCookieThatIsNotTheToken) {
  httplib::Result r =
      client_->Post("/login", {{"Origin", "http://" + host_}}, absl::StrCat("token=", kUser),
                    "application/x-www-form-urlencoded");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 303);
  EXPECT_EQ(r->get_header_value("Location"), "/");
  const std::string set = r->get_header_value("Set-Cookie");
  EXPECT_THAT(set, HasSubstr("; HttpOnly"));
  EXPECT_THAT(set, HasSubstr("; SameSite=Strict"));
  EXPECT_THAT(set, HasSubstr("; Path=/"));
  EXPECT_THAT(set, HasSubstr("; Max-Age=3600"));
  EXPECT_THAT(set, Not(HasSubstr(kUser)));
  ASSERT_TRUE(absl::StartsWith(set, "mural_session="));
  const std::string cookie = set.substr(0, set.find(';'));
  EXPECT_EQ(cookie.size(), std::string("mural_session=").size() + 32);

  httplib::Result page = client_->Get("/", {{"Cookie", cookie}});
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->body, HasSubstr("/static/dashboard.js"));
  EXPECT_THAT(page->get_header_value("Content-Security-Policy"), HasSubstr("script-src 'self'"));
  httplib::Result session = client_->Get("/api/v1/session", {{"Cookie", "a=1; " + cookie}});
  ASSERT_TRUE(session);
  EXPECT_THAT(session->body, HasSubstr("{\"role\": \"user\", \"csrf\": \""));
  httplib::Result list = client_->Get("/api/v1/jobs", {{"Cookie", cookie}});
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);

  // A wrong token gets the login form again, with the reason, and no cookie.
  httplib::Result wrong = client_->Post("/login", "token=not-a-token-anyone-knows",
                                        "application/x-www-form-urlencoded");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_THAT(wrong->body, HasSubstr("<form id=\"login\""));
  EXPECT_THAT(wrong->body, HasSubstr("unknown token"));
  EXPECT_FALSE(wrong->has_header("Set-Cookie"));
  EXPECT_EQ(Login(kWorker), "");
  // Bearer tokens from a browser form: the viewer's works, as viewer.
  const std::string viewer = Login(kViewer);
  ASSERT_FALSE(viewer.empty());
  httplib::Result as_viewer = client_->Get("/api/v1/session", {{"Cookie", viewer}});
  EXPECT_THAT(as_viewer->body, HasSubstr("\"role\": \"viewer\""));
  // A form posted from another site is refused.
  httplib::Result cross =
      client_->Post("/login", {{"Origin", "http://evil.example"}}, absl::StrCat("token=", kUser),
                    "application/x-www-form-urlencoded");
  ASSERT_TRUE(cross);
  EXPECT_EQ(cross->status, 403);
  EXPECT_FALSE(cross->has_header("Set-Cookie"));
}

TEST_F(DashboardTest, ASessionsPostsNeedItsCsrfTokenAndThisOrigin) {
  const int64_t id = RunningJob();
  const std::string cancel = absl::StrCat("/api/v1/jobs/", id, "/cancel");
  const std::string cookie = Login(kUser);
  ASSERT_FALSE(cookie.empty());
  const std::string csrf = Csrf(cookie);
  ASSERT_EQ(csrf.size(), 32u);
  ExpectError(client_->Post(cancel, {{"Cookie", cookie}}, "", "text/plain"), 403,
              "PERMISSION_DENIED", "X-CSRF-Token");
  ExpectError(client_->Post(cancel, {{"Cookie", cookie}, {"X-CSRF-Token", std::string(32, '0')}},
                            "", "text/plain"),
              403, "PERMISSION_DENIED", "X-CSRF-Token");
  ExpectError(
      client_->Post(cancel,
                    {{"Cookie", cookie}, {"X-CSRF-Token", csrf}, {"Origin", "http://evil.example"}},
                    "", "text/plain"),
      403, "PERMISSION_DENIED", "not from this server");
  EXPECT_NE(StateOf(id), mural::v1::JOB_STATE_CANCELLED);
  // A viewer's session with its own CSRF token is still read-only.
  const std::string viewer = Login(kViewer);
  ExpectError(
      client_->Post(cancel, {{"Cookie", viewer}, {"X-CSRF-Token", Csrf(viewer)}}, "", "text/plain"),
      403, "PERMISSION_DENIED", "read-only");
  EXPECT_NE(StateOf(id), mural::v1::JOB_STATE_CANCELLED);
  httplib::Result ok = client_->Post(
      cancel, {{"Cookie", cookie}, {"X-CSRF-Token", csrf}, {"Origin", "http://" + host_}}, "",
      "text/plain");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(StateOf(id), mural::v1::JOB_STATE_CANCELLED);
}

TEST_F(DashboardTest, SessionsEndAtTheirExpiryAndAtLogout) {
  const std::string first = Login(kUser);
  const std::string second = Login(kViewer);
  ASSERT_FALSE(first.empty());
  ASSERT_NE(first, second);
  // Logout needs the session's CSRF token too.
  ExpectError(client_->Post("/logout", {{"Cookie", first}}, "", "text/plain"), 403,
              "PERMISSION_DENIED");
  httplib::Result out = client_->Post("/logout", {{"Cookie", first}, {"X-CSRF-Token", Csrf(first)}},
                                      "", "text/plain");
  ASSERT_TRUE(out);
  EXPECT_EQ(out->status, 200);
  EXPECT_THAT(out->get_header_value("Set-Cookie"), HasSubstr("Max-Age=0"));
  ExpectError(client_->Get("/api/v1/jobs", {{"Cookie", first}}), 401, "UNAUTHENTICATED");
  httplib::Result still = client_->Get("/api/v1/jobs", {{"Cookie", second}});
  EXPECT_EQ(still->status, 200);
  clock_.Advance(absl::Hours(1));
  ExpectError(client_->Get("/api/v1/jobs", {{"Cookie", second}}), 401, "UNAUTHENTICATED",
              "log in again");
  httplib::Result page = client_->Get("/", {{"Cookie", second}});
  EXPECT_EQ(page->status, 401);
  EXPECT_THAT(page->body, HasSubstr("log in again"));
}

}  // namespace
}  // namespace mural::coordinator
