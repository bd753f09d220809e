// Coordinator throughput over real gRPC on loopback: W simulated workers (threads with their
// own channels) lease tasks 8 at a time and report a synthetic result for each, so the
// figure is the coordinator's — leasing, fencing, the SQLite commit of every accepted
// result — and not the trials'. MODE "batch" (what mural-worker does) reports a lease's
// results in one ReportResults call; "single" makes a ReportResult call for each. Prints
// accepted reports/s and the p50/p99 latency of LeaseTasks and of the report calls.
//   build/release/bench/coordinator/coordinator_bench [WORKERS [SCALE [MODE]]]
//   (from the repo root)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "base/log.h"
#include "coordinator/service.h"
#include "experiment/spec.h"
#include "grpcpp/grpcpp.h"

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  const int workers = argc > 1 ? std::atoi(argv[1]) : 16;
  const double scale = argc > 2 ? std::atof(argv[2]) : 1.0;
  const bool batch = argc > 3 ? std::string(argv[3]) != "single" : true;
  // stdout is the figures: the coordinator's log (a line per worker and job state) on stderr,
  // warnings only.
  mural::log::Init("coordinator_bench", spdlog::level::warn);
  const std::string db = std::filesystem::temp_directory_path() / "mural_coordinator_bench.db";
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db + suffix);
  auto store = mural::coordinator::Store::Open(db);
  if (!store.ok()) return 1;
  mural::coordinator::Coordinator::Options options;
  options.task_trials = 1;
  options.rl_task_trials = 1;
  mural::coordinator::Coordinator c(store->get(), options);
  const mural::coordinator::Tokens tokens{"bench-user-token-0123456789", "bench-worker-token-0123"};
  mural::coordinator::UserServiceImpl users(&c, tokens);
  mural::coordinator::WorkerServiceImpl worker_service(&c, tokens);
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(&users);
  builder.RegisterService(&worker_service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  const std::string address = "127.0.0.1:" + std::to_string(port);

  // Singlepass with RL in one round, so no phase waits on another's stragglers; the chains
  // in pieces of one trial, so every trial is a report.
  // The texts as `mural job submit` sends them: read (base/read_file.h) and checked first.
  absl::StatusOr<mural::experiment::Experiment> e =
      mural::experiment::LoadExperiment("plans/experiments/singlepass.textpb");
  if (!e.ok()) {
    std::fprintf(stderr, "%s\n", std::string(e.status().message()).c_str());
    return 1;
  }
  std::string spec = e->spec_text;
  spec.replace(spec.find("rl_round_size: 1"), 16, "rl_round_size: 100000");
  absl::StatusOr<mural::v1::Job> job = c.Submit(spec, e->plan_text, scale);
  if (!job.ok()) {
    std::fprintf(stderr, "%s\n", std::string(job.status().message()).c_str());
    return 1;
  }
  std::atomic<int64_t> accepted{0};
  std::atomic<bool> done{false};
  absl::Mutex mu;
  std::vector<double> lease_ms, report_ms;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) {
    pool.emplace_back([&, w] {
      grpc::ChannelArguments args;
      args.SetInt("mural.bench.worker", w);  // a channel (and connection) per worker
      auto stub = mural::v1::WorkerService::NewStub(
          grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
      auto call = [&](grpc::ClientContext& ctx) {
        ctx.AddMetadata("authorization", "Bearer " + tokens.worker);
        ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
      };
      std::string id;
      {
        grpc::ClientContext ctx;
        call(ctx);
        mural::v1::RegisterWorkerRequest req;
        req.set_name("bench");
        mural::v1::RegisterWorkerResponse resp;
        if (!stub->RegisterWorker(&ctx, req, &resp).ok()) return;
        id = resp.worker_id();
      }
      std::vector<double> my_lease, my_report;
      // One RPC, its latency (ms) appended to `into`.
      auto timed = [](std::vector<double>& into, const auto& rpc) {
        const auto t0 = std::chrono::steady_clock::now();
        const grpc::Status s = rpc();
        into.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        return s;
      };
      while (!done) {
        grpc::ClientContext ctx;
        call(ctx);
        mural::v1::LeaseTasksRequest req;
        req.set_worker_id(id);
        req.set_max_tasks(8);
        mural::v1::LeaseTasksResponse resp;
        if (!timed(my_lease, [&] { return stub->LeaseTasks(&ctx, req, &resp); }).ok()) break;
        if (resp.tasks_size() == 0) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        auto synthetic = [](mural::v1::TrialResult* r) {
          for (int m = 0; m < 2; ++m) r->add_agents()->set_role(m ? "B" : "A");
        };
        if (batch) {
          mural::v1::ReportResultsRequest r;
          r.set_worker_id(id);
          for (const mural::v1::Task& t : resp.tasks()) {
            mural::v1::ReportResultsRequest::Report* one = r.add_reports();
            one->set_task(t.task());
            one->set_token(t.token());
            one->set_attempt(t.attempt());
            if (t.count() > 1) {  // a piece of an RL chain: a result per trial
              for (int j = 0; j < t.count(); ++j) synthetic(one->add_results());
            } else {
              synthetic(one->mutable_result());
            }
          }
          grpc::ClientContext rctx;
          call(rctx);
          mural::v1::ReportResultsResponse rr;
          const grpc::Status s =
              timed(my_report, [&] { return stub->ReportResults(&rctx, r, &rr); });
          for (int o = 0; o < rr.outcomes_size(); ++o) {
            if (s.ok() && rr.outcomes(o).code() == 0 && rr.outcomes(o).accepted()) {
              accepted += std::max(1, resp.tasks(o).count());
            }
          }
          continue;
        }
        for (const mural::v1::Task& t : resp.tasks()) {
          mural::v1::ReportResultRequest r;
          r.set_worker_id(id);
          r.set_task(t.task());
          r.set_token(t.token());
          r.set_attempt(t.attempt());
          synthetic(r.mutable_result());
          grpc::ClientContext rctx;
          call(rctx);
          mural::v1::ReportResultResponse rr;
          const grpc::Status s =
              timed(my_report, [&] { return stub->ReportResult(&rctx, r, &rr); });
          if (s.ok() && rr.accepted()) ++accepted;
        }
      }
      absl::MutexLock lock(&mu);
      lease_ms.insert(lease_ms.end(), my_lease.begin(), my_lease.end());
      report_ms.insert(report_ms.end(), my_report.begin(), my_report.end());
    });
  }
  while (true) {
    absl::StatusOr<mural::v1::Job> now = c.GetJob(job->id());
    if (!now.ok() || mural::experiment::IsTerminal(now->state())) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  done = true;
  for (std::thread& t : pool) t.join();
  server->Shutdown();
  std::printf(
      "coordinator_bench: %d workers (%s), %lld reports accepted in %.2f s: %.0f reports/s\n",
      workers, batch ? "ReportResults per lease" : "ReportResult each",
      static_cast<long long>(accepted.load()), secs, accepted / secs);
  std::printf("  LeaseTasks   p50 %.2f ms  p99 %.2f ms  (%zu calls)\n", Percentile(lease_ms, 0.5),
              Percentile(lease_ms, 0.99), lease_ms.size());
  std::printf("  %s p50 %.2f ms  p99 %.2f ms  (%zu calls)\n",
              batch ? "ReportResults" : "ReportResult", Percentile(report_ms, 0.5),
              Percentile(report_ms, 0.99), report_ms.size());
  return 0;
}
