// The UserService's token roles over real gRPC on loopback: the viewer token reads (GetJob,
// ListJobs, WatchJob, GetReport, DownloadPlan, ListWorkers) and is refused SubmitJob and
// CancelJob with PERMISSION_DENIED, changing nothing; the user token does everything; the
// worker token and unknown tokens read nothing.
#include "coordinator/service.h"

#include <filesystem>
#include <memory>

#include "coordinator/store.h"
#include "gmock/gmock.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/status_matchers.h"

namespace mural::coordinator {
namespace {

using ::mural::testing::IsOk;

constexpr char kUser[] = "user-token-for-tests-0123456789";
constexpr char kWorker[] = "worker-token-for-tests-0123456789";
constexpr char kViewer[] = "viewer-token-for-tests-0123456789";

class ServiceRolesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A file per test: ctest runs each test in a process of its own, several at once.
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string db = ::testing::TempDir() + "/service_roles_test_" + test->test_suite_name() +
                           "_" + test->name() + ".db";
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
    store_ = *Store::Open(db);
    Coordinator::Options options;
    options.clock = &clock_;
    coordinator_ = std::make_unique<Coordinator>(store_.get(), options);
    service_ =
        std::make_unique<UserServiceImpl>(coordinator_.get(), Tokens{kUser, kWorker, kViewer});
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_GT(port, 0);
    stub_ = mural::v1::UserService::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override {
    server_->Shutdown(std::chrono::system_clock::now());
    coordinator_.reset();
  }

  std::unique_ptr<grpc::ClientContext> As(const std::string& token) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    ctx->AddMetadata("authorization", "Bearer " + token);
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    return ctx;
  }

  // Every read-only method's status for `token` on job `id` (a done job with outputs).
  std::map<std::string, grpc::StatusCode> Reads(const std::string& token, int64_t id) {
    std::map<std::string, grpc::StatusCode> out;
    {
      mural::v1::GetJobRequest req;
      req.set_id(id);
      mural::v1::Job resp;
      out["GetJob"] = stub_->GetJob(As(token).get(), req, &resp).error_code();
    }
    {
      mural::v1::ListJobsResponse resp;
      out["ListJobs"] = stub_->ListJobs(As(token).get(), {}, &resp).error_code();
    }
    {
      mural::v1::ListWorkersResponse resp;
      out["ListWorkers"] = stub_->ListWorkers(As(token).get(), {}, &resp).error_code();
    }
    {
      mural::v1::GetReportRequest req;
      req.set_job(id);
      mural::v1::Report resp;
      out["GetReport"] = stub_->GetReport(As(token).get(), req, &resp).error_code();
    }
    {
      mural::v1::DownloadPlanRequest req;
      req.set_job(id);
      req.set_what("merged");
      auto ctx = As(token);
      auto reader = stub_->DownloadPlan(ctx.get(), req);
      mural::v1::PlanChunk chunk;
      while (reader->Read(&chunk)) {
      }
      out["DownloadPlan"] = reader->Finish().error_code();
    }
    {
      mural::v1::WatchJobRequest req;
      req.set_id(id);
      auto ctx = As(token);
      auto reader = stub_->WatchJob(ctx.get(), req);
      mural::v1::Job job;
      while (reader->Read(&job)) {
      }
      out["WatchJob"] = reader->Finish().error_code();
    }
    return out;
  }

  ManualClock clock_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<Coordinator> coordinator_;
  std::unique_ptr<UserServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<mural::v1::UserService::Stub> stub_;
};

TEST_F(ServiceRolesTest, AViewerReadsEverythingAndChangesNothing) {
  JobRecord r;
  r.spec = testing::SinglepassSpec();
  r.plan = testing::SinglepassPlan();
  const int64_t done = *store_->CreateJob(r);
  for (const char* name : {"merged.mpl", "report.json", "report.md", "curves.svg"}) {
    ASSERT_THAT(store_->PutOutput(done, name, "text"), IsOk());
  }
  ASSERT_THAT(store_->SetJobState(done, experiment::JobState::JOB_STATE_DONE), IsOk());
  for (const char* token : {kUser, kViewer}) {
    for (const auto& [method, code] : Reads(token, done)) {
      EXPECT_EQ(code, grpc::StatusCode::OK) << method << " as " << token;
    }
  }
  for (const auto& [method, code] : Reads(kWorker, done)) {
    EXPECT_EQ(code, grpc::StatusCode::PERMISSION_DENIED) << method;
  }
  for (const auto& [method, code] : Reads("not-a-token-anyone-knows", done)) {
    EXPECT_EQ(code, grpc::StatusCode::UNAUTHENTICATED) << method;
  }

  mural::v1::SubmitJobRequest submit;
  submit.set_spec(testing::SinglepassSpec());
  submit.set_plan(testing::SinglepassPlan());
  submit.set_scale(0.01);
  mural::v1::SubmitJobResponse submitted;
  grpc::Status refused = stub_->SubmitJob(As(kViewer).get(), submit, &submitted);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(refused.error_message(), "a viewer token is read-only");
  EXPECT_EQ(coordinator_->ListJobs()->size(), 1u);  // nothing submitted

  ASSERT_TRUE(stub_->SubmitJob(As(kUser).get(), submit, &submitted).ok());
  mural::v1::CancelJobRequest cancel;
  cancel.set_id(submitted.job().id());
  mural::v1::Job job;
  refused = stub_->CancelJob(As(kViewer).get(), cancel, &job);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(coordinator_->GetJob(submitted.job().id())->state(), mural::v1::JOB_STATE_CANCELLED);
  ASSERT_TRUE(stub_->CancelJob(As(kUser).get(), cancel, &job).ok());
  EXPECT_EQ(job.state(), mural::v1::JOB_STATE_CANCELLED);
}

// Without a viewer token configured, no token is a viewer's (an empty one admits nobody).
TEST(ServiceRolesNoViewerTest, AnEmptyViewerTokenAdmitsNobody) {
  const Tokens tokens{kUser, kWorker};
  EXPECT_EQ(RoleOf(tokens, ""), Role::kNone);
  EXPECT_EQ(RoleOf(tokens, kViewer), Role::kNone);
  EXPECT_EQ(RoleOf(tokens, kUser), Role::kUser);
  EXPECT_EQ(RoleOf({kUser, kWorker, kViewer}, kViewer), Role::kViewer);
  EXPECT_EQ(BearerToken("bearer abc"), std::optional<absl::string_view>("abc"));
  EXPECT_EQ(BearerToken("Basic abc"), std::nullopt);
  EXPECT_TRUE(Permit(Role::kViewer, Access::kRead).ok());
  EXPECT_EQ(Permit(Role::kViewer, Access::kWrite).code(), absl::StatusCode::kPermissionDenied);
  EXPECT_EQ(Permit(Role::kNone, Access::kRead).code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(Permit(Role::kUser, Access::kWorker).code(), absl::StatusCode::kPermissionDenied);
}

}  // namespace
}  // namespace mural::coordinator
