// The coordinator's gRPC face: UserService and WorkerService over a Coordinator, with
// bearer-token authentication in three roles (coordinator/auth.h). Every call must carry
// `authorization: Bearer TOKEN`; no token or an unknown one is UNAUTHENTICATED, a worker
// token on a user method (or the reverse) PERMISSION_DENIED, and so is a viewer token on
// SubmitJob or CancelJob (a viewer may call GetJob, ListJobs, WatchJob, GetReport,
// DownloadPlan and ListWorkers); none of them reaches the Coordinator, so none changes
// anything. The check runs in each method, before anything else: gRPC's auth
// metadata processor only runs with secure credentials, and tokens must hold over
// plaintext loopback too.
#ifndef MURAL_COORDINATOR_SERVICE_H_
#define MURAL_COORDINATOR_SERVICE_H_

#include <string>

#include "coordinator/auth.h"
#include "coordinator/coordinator.h"
#include "coordinator/metrics.h"
#include "mural/v1/cluster.grpc.pb.h"

namespace mural::coordinator {

class UserServiceImpl final : public mural::v1::UserService::Service {
 public:
  UserServiceImpl(Coordinator* c, Tokens tokens) : c_(c), tokens_(std::move(tokens)) {}
  grpc::Status SubmitJob(grpc::ServerContext* ctx, const mural::v1::SubmitJobRequest* req,
                         mural::v1::SubmitJobResponse* resp) override;
  grpc::Status GetJob(grpc::ServerContext* ctx, const mural::v1::GetJobRequest* req,
                      mural::v1::Job* resp) override;
  grpc::Status ListJobs(grpc::ServerContext* ctx, const mural::v1::ListJobsRequest* req,
                        mural::v1::ListJobsResponse* resp) override;
  grpc::Status DownloadPlan(grpc::ServerContext* ctx, const mural::v1::DownloadPlanRequest* req,
                            grpc::ServerWriter<mural::v1::PlanChunk>* writer) override;
  grpc::Status GetReport(grpc::ServerContext* ctx, const mural::v1::GetReportRequest* req,
                         mural::v1::Report* resp) override;
  grpc::Status WatchJob(grpc::ServerContext* ctx, const mural::v1::WatchJobRequest* req,
                        grpc::ServerWriter<mural::v1::Job>* writer) override;
  grpc::Status CancelJob(grpc::ServerContext* ctx, const mural::v1::CancelJobRequest* req,
                         mural::v1::Job* resp) override;
  grpc::Status ListWorkers(grpc::ServerContext* ctx, const mural::v1::ListWorkersRequest* req,
                           mural::v1::ListWorkersResponse* resp) override;

 private:
  Coordinator* c_;
  Tokens tokens_;
};

class WorkerServiceImpl final : public mural::v1::WorkerService::Service {
 public:
  // `metrics` (if any) counts report batches and their latency.
  WorkerServiceImpl(Coordinator* c, Tokens tokens, CoordinatorMetrics* metrics = nullptr)
      : c_(c), tokens_(std::move(tokens)), metrics_(metrics) {}
  grpc::Status RegisterWorker(grpc::ServerContext* ctx, const mural::v1::RegisterWorkerRequest* req,
                              mural::v1::RegisterWorkerResponse* resp) override;
  grpc::Status LeaseTasks(grpc::ServerContext* ctx, const mural::v1::LeaseTasksRequest* req,
                          mural::v1::LeaseTasksResponse* resp) override;
  grpc::Status RenewLease(grpc::ServerContext* ctx, const mural::v1::RenewLeaseRequest* req,
                          mural::v1::RenewLeaseResponse* resp) override;
  grpc::Status ReportResult(grpc::ServerContext* ctx, const mural::v1::ReportResultRequest* req,
                            mural::v1::ReportResultResponse* resp) override;
  grpc::Status ReportResults(grpc::ServerContext* ctx, const mural::v1::ReportResultsRequest* req,
                             mural::v1::ReportResultsResponse* resp) override;
  grpc::Status ReleaseTask(grpc::ServerContext* ctx, const mural::v1::ReleaseTaskRequest* req,
                           mural::v1::ReleaseTaskResponse* resp) override;
  grpc::Status GetPlan(grpc::ServerContext* ctx, const mural::v1::GetPlanRequest* req,
                       mural::v1::GetPlanResponse* resp) override;
  grpc::Status GetJobSpec(grpc::ServerContext* ctx, const mural::v1::GetJobSpecRequest* req,
                          mural::v1::GetJobSpecResponse* resp) override;

 private:
  Coordinator* c_;
  Tokens tokens_;
  CoordinatorMetrics* metrics_;
};

// absl::Status -> grpc::Status, code and message kept.
grpc::Status ToGrpc(const absl::Status& s);

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_SERVICE_H_
