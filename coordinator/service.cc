#include "coordinator/service.h"

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "base/log.h"
#include "base/quote.h"
#include "experiment/states.h"

namespace mural::coordinator {
namespace {

// The caller's role check, before the method does anything.
grpc::Status Authorize(const grpc::ServerContext* ctx, const Tokens& tokens, Access want) {
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "no authorization metadata");
  }
  const std::optional<absl::string_view> token =
      BearerToken(absl::string_view(it->second.data(), it->second.size()));
  if (!token) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "authorization is not a bearer token");
  }
  return ToGrpc(Permit(RoleOf(tokens, *token), want));
}

// A refusal is logged: a worker or user with the wrong token learns why, but the
// operator would not otherwise.
#define MURAL_AUTHORIZE(access)                                                          \
  if (grpc::Status auth = Authorize(ctx, tokens_, access); !auth.ok()) {                 \
    spdlog::warn("refused {} from {}: {}", __func__, ctx->peer(), auth.error_message()); \
    return auth;                                                                         \
  }

}  // namespace

grpc::Status ToGrpc(const absl::Status& s) {
  if (s.ok()) return grpc::Status::OK;
  // Bounded: a message quoting what a caller sent must not outgrow what it may receive.
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), BoundedMessage(s.message()));
}

grpc::Status UserServiceImpl::SubmitJob(grpc::ServerContext* ctx,
                                        const mural::v1::SubmitJobRequest* req,
                                        mural::v1::SubmitJobResponse* resp) {
  MURAL_AUTHORIZE(Access::kWrite);
  absl::StatusOr<mural::v1::Job> job = c_->Submit(req->spec(), req->plan(), req->scale());
  if (!job.ok()) return ToGrpc(job.status());
  spdlog::info("job {}: submitted from {}: {} (plan {}, scale {})", job->id(), ctx->peer(),
               QuoteInput(job->name()), QuoteInput(job->plan()), job->scale());
  *resp->mutable_job() = *std::move(job);
  return grpc::Status::OK;
}

grpc::Status UserServiceImpl::GetJob(grpc::ServerContext* ctx, const mural::v1::GetJobRequest* req,
                                     mural::v1::Job* resp) {
  MURAL_AUTHORIZE(Access::kRead);
  absl::StatusOr<mural::v1::Job> job = c_->GetJob(req->id());
  if (!job.ok()) return ToGrpc(job.status());
  *resp = *std::move(job);
  return grpc::Status::OK;
}

grpc::Status UserServiceImpl::ListJobs(grpc::ServerContext* ctx, const mural::v1::ListJobsRequest*,
                                       mural::v1::ListJobsResponse* resp) {
  MURAL_AUTHORIZE(Access::kRead);
  absl::StatusOr<std::vector<mural::v1::Job>> jobs = c_->ListJobs();
  if (!jobs.ok()) return ToGrpc(jobs.status());
  for (mural::v1::Job& j : *jobs) *resp->add_jobs() = std::move(j);
  return grpc::Status::OK;
}

grpc::Status UserServiceImpl::DownloadPlan(grpc::ServerContext* ctx,
                                           const mural::v1::DownloadPlanRequest* req,
                                           grpc::ServerWriter<mural::v1::PlanChunk>* writer) {
  MURAL_AUTHORIZE(Access::kRead);
  std::string name;
  if (req->what() == "skeletal" || req->what() == "merged") {
    name = req->what() + ".mpl";
  } else if (req->what() == "rl") {
    if (req->role().empty() || req->role().size() > 64 || req->opponents() < 1 ||
        req->opponents() > 5) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "rl needs a role and an opponent count in 1..5");
    }
    name = absl::StrCat("rl-", req->role(), "-", req->opponents(), "opp.mpl");
  } else if (req->what() == "refined") {
    if (req->round() < 1 || req->round() > 10) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "refined needs a refinement round in 1..10");
    }
    name = absl::StrCat("refined-", req->round(), ".mpl");
  } else {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "what is skeletal, merged, rl or refined");
  }
  absl::StatusOr<std::string> text = c_->Output(req->job(), name);
  if (!text.ok()) return ToGrpc(text.status());
  constexpr size_t kChunk = 1 << 20;  // well under the message size limit
  for (size_t at = 0; at < text->size() || at == 0; at += kChunk) {
    mural::v1::PlanChunk chunk;
    chunk.set_text(text->substr(at, kChunk));
    if (!writer->Write(chunk)) break;
    if (text->empty()) break;
  }
  return grpc::Status::OK;
}

grpc::Status UserServiceImpl::GetReport(grpc::ServerContext* ctx,
                                        const mural::v1::GetReportRequest* req,
                                        mural::v1::Report* resp) {
  MURAL_AUTHORIZE(Access::kRead);
  absl::StatusOr<std::string> json = c_->Output(req->job(), "report.json");
  if (!json.ok()) return ToGrpc(json.status());
  resp->set_json(*json);
  if (absl::StatusOr<std::string> md = c_->Output(req->job(), "report.md"); md.ok()) {
    resp->set_markdown(*md);
  }
  if (absl::StatusOr<std::string> svg = c_->Output(req->job(), "curves.svg"); svg.ok()) {
    resp->set_svg(*svg);
  }
  return grpc::Status::OK;
}

grpc::Status UserServiceImpl::WatchJob(grpc::ServerContext* ctx,
                                       const mural::v1::WatchJobRequest* req,
                                       grpc::ServerWriter<mural::v1::Job>* writer) {
  MURAL_AUTHORIZE(Access::kRead);
  std::string last;
  // Bounded by the job's end or the caller going away.
  while (!ctx->IsCancelled()) {
    absl::StatusOr<mural::v1::Job> job = c_->GetJob(req->id());
    if (!job.ok()) return ToGrpc(job.status());
    const std::string now = job->SerializeAsString();
    if (now != last) {
      if (!writer->Write(*job)) return grpc::Status::OK;
      last = now;
    }
    if (experiment::IsTerminal(job->state())) return grpc::Status::OK;
    absl::SleepFor(absl::Milliseconds(200));
  }
  return grpc::Status(grpc::StatusCode::CANCELLED, "the caller went away");
}

grpc::Status UserServiceImpl::CancelJob(grpc::ServerContext* ctx,
                                        const mural::v1::CancelJobRequest* req,
                                        mural::v1::Job* resp) {
  MURAL_AUTHORIZE(Access::kWrite);
  absl::StatusOr<mural::v1::Job> job = c_->Cancel(req->id());
  if (!job.ok()) return ToGrpc(job.status());
  spdlog::info("job {}: cancelled from {}", job->id(), ctx->peer());
  *resp = *std::move(job);
  return grpc::Status::OK;
}

grpc::Status UserServiceImpl::ListWorkers(grpc::ServerContext* ctx,
                                          const mural::v1::ListWorkersRequest*,
                                          mural::v1::ListWorkersResponse* resp) {
  MURAL_AUTHORIZE(Access::kRead);
  for (mural::v1::WorkerInfo& w : c_->Workers()) *resp->add_workers() = std::move(w);
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::RegisterWorker(grpc::ServerContext* ctx,
                                               const mural::v1::RegisterWorkerRequest* req,
                                               mural::v1::RegisterWorkerResponse* resp) {
  MURAL_AUTHORIZE(Access::kWorker);
  if (req->name().size() > 128) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "a worker name is at most 128 bytes");
  }
  if (req->cores() < 0 || req->cores() > 4096) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "cores must be in 0..4096");
  }
  if (req->backend().size() > 4096) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "a backend is at most 4096 bytes");
  }
  absl::StatusOr<std::string> id = c_->Register(req->name(), req->cores(), req->backend());
  if (!id.ok()) return ToGrpc(id.status());
  spdlog::info("worker {} registered from {} ({} cores, {}, {})", QuoteInput(*id), ctx->peer(),
               req->cores(), QuoteInput(req->version()),
               QuoteInput(req->backend().empty() ? "in-process" : req->backend()));
  resp->set_worker_id(*std::move(id));
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::LeaseTasks(grpc::ServerContext* ctx,
                                           const mural::v1::LeaseTasksRequest* req,
                                           mural::v1::LeaseTasksResponse* resp) {
  MURAL_AUTHORIZE(Access::kWorker);
  if (req->worker_id().empty()) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "register first: no worker_id");
  }
  absl::StatusOr<std::vector<mural::v1::Task>> tasks =
      c_->Lease(req->worker_id(), req->max_tasks());
  if (!tasks.ok()) return ToGrpc(tasks.status());
  for (mural::v1::Task& t : *tasks) *resp->add_tasks() = std::move(t);
  resp->set_lease_ms(absl::ToInt64Milliseconds(c_->lease()));
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::RenewLease(grpc::ServerContext* ctx,
                                           const mural::v1::RenewLeaseRequest* req,
                                           mural::v1::RenewLeaseResponse*) {
  MURAL_AUTHORIZE(Access::kWorker);
  return ToGrpc(c_->Renew({req->task(), req->attempt(), req->token(), req->worker_id()}));
}

grpc::Status WorkerServiceImpl::ReportResult(grpc::ServerContext* ctx,
                                             const mural::v1::ReportResultRequest* req,
                                             mural::v1::ReportResultResponse* resp) {
  MURAL_AUTHORIZE(Access::kWorker);
  const metrics::Stopwatch took;
  absl::StatusOr<bool> accepted =
      c_->Report({req->task(), req->attempt(), req->token(), req->worker_id()}, req->result());
  if (metrics_) metrics_->ReportBatch(1, took.Seconds());
  if (!accepted.ok()) return ToGrpc(accepted.status());
  resp->set_accepted(*accepted);
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::ReportResults(grpc::ServerContext* ctx,
                                              const mural::v1::ReportResultsRequest* req,
                                              mural::v1::ReportResultsResponse* resp) {
  MURAL_AUTHORIZE(Access::kWorker);
  if (req->reports_size() > 256) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "at most 256 reports per call");
  }
  std::vector<Coordinator::ReportIn> in;
  for (const auto& r : req->reports()) {
    Coordinator::ReportIn one{{r.task(), r.attempt(), r.token(), req->worker_id()}, {}};
    if (r.results_size() > 0) {
      for (const mural::v1::TrialResult& t : r.results()) one.results.push_back(&t);
    } else {
      one.results.push_back(&r.result());
    }
    in.push_back(std::move(one));
  }
  const metrics::Stopwatch took;
  const std::vector<absl::StatusOr<bool>> outcomes = c_->Report(in);
  if (metrics_) metrics_->ReportBatch(in.size(), took.Seconds());
  for (size_t i = 0; i < outcomes.size(); ++i) {
    mural::v1::ReportResultsResponse::Outcome* o = resp->add_outcomes();
    o->set_task(in[i].claim.task);
    o->set_code(static_cast<int>(outcomes[i].status().code()));
    if (outcomes[i].ok()) {
      o->set_accepted(*outcomes[i]);
    } else {
      o->set_message(BoundedMessage(outcomes[i].status().message(), 1024));
    }
  }
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::ReleaseTask(grpc::ServerContext* ctx,
                                            const mural::v1::ReleaseTaskRequest* req,
                                            mural::v1::ReleaseTaskResponse*) {
  MURAL_AUTHORIZE(Access::kWorker);
  if (req->failure().size() > 1024) {
    return grpc::Status(
        grpc::StatusCode::INVALID_ARGUMENT,
        absl::StrCat("a release's failure is at most 1024 bytes, not ", req->failure().size()));
  }
  // Quoted: a worker's text never reaches a log or a terminal with its control bytes.
  const std::string failure = req->failure().empty() ? "" : QuoteInput(req->failure(), 1024);
  return ToGrpc(
      c_->Release({req->task(), req->attempt(), req->token(), req->worker_id()}, failure));
}

grpc::Status WorkerServiceImpl::GetPlan(grpc::ServerContext* ctx,
                                        const mural::v1::GetPlanRequest* req,
                                        mural::v1::GetPlanResponse* resp) {
  MURAL_AUTHORIZE(Access::kWorker);
  absl::StatusOr<std::string> text = c_->Plan(req->hash());
  if (!text.ok()) return ToGrpc(text.status());
  resp->set_text(*std::move(text));
  return grpc::Status::OK;
}

grpc::Status WorkerServiceImpl::GetJobSpec(grpc::ServerContext* ctx,
                                           const mural::v1::GetJobSpecRequest* req,
                                           mural::v1::GetJobSpecResponse* resp) {
  MURAL_AUTHORIZE(Access::kWorker);
  absl::StatusOr<mural::v1::ExperimentSpec> spec = c_->JobSpec(req->job());
  if (!spec.ok()) return ToGrpc(spec.status());
  *resp->mutable_spec() = *std::move(spec);
  return grpc::Status::OK;
}

}  // namespace mural::coordinator
