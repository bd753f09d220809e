// One coordinator against many workers: the real `mural-coordinator` process, started here on
// loopback with its own SQLite file, and W simulated workers (threads, each with its own
// channel and connection) that lease tasks and report synthetic results at once, running no
// trials. So every figure is the coordinator's: leasing, fencing, the durable commit of each
// accepted result, the driver's bookkeeping. The job is Singlepass at --scale with all its
// RL trials in one round (rl_round_size raised), so no phase waits on a chain's round trips.
//
// Prints accepted trial results per second, the coordinator's CPU per trial (its utime +
// stime over the job, from /proc/PID/stat), its resident memory (VmRSS at the end, VmHWM),
// the p50/p99/max latency of LeaseTasks and ReportResults as the workers saw them, and the
// simulated workers' own CPU (on a small machine they compete with the coordinator).
//
//   build/release/bench/coordinator/coordinator_bench [--workers 1000] [--task-trials 64]
//       [--scale 4] [--max-tasks 1] [--trial-us 0]
//       [--coordinator build/release/coordinator/mural-coordinator]
// --trial-us paces the workers: each sleeps that long per trial of its lease before it
// reports (a real core runs a trial in about 1,150 us), so the latency of many workers can
// be measured at a load the machine carries, not only flat out.
//   (from the repository root)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "base/flags.h"
#include "experiment/spec.h"
#include "experiment/states.h"
#include "grpcpp/grpcpp.h"
#include "mural/v1/cluster.grpc.pb.h"

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// A process's CPU seconds (user + system), from /proc/PID/stat fields 14 and 15.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The command name (field 2) may hold spaces: count fields after its closing parenthesis.
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  std::vector<std::string> f = absl::StrSplit(stat.substr(close + 2), ' ');
  if (f.size() < 13) return 0;
  return (std::stod(f[11]) + std::stod(f[12])) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// VmRSS and VmHWM of a process, in MB.
std::pair<double, double> MemoryMb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  double rss = 0, hwm = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stod(line.substr(6)) / 1024;
    if (line.rfind("VmHWM:", 0) == 0) hwm = std::stod(line.substr(6)) / 1024;
  }
  return {rss, hwm};
}

struct Coordinator {
  pid_t pid = -1;
  int port = 0;
};

// Starts the coordinator binary and reads the port off its ready line.
Coordinator Start(const std::string& binary, const std::filesystem::path& dir, int task_trials) {
  for (const char* name : {"user.token", "worker.token"}) {
    std::ofstream(dir / name) << "bench-" << name << "-0123456789abcdef\n";
  }
  int out[2];
  if (pipe(out) != 0) return {};
  const std::string trials = std::to_string(task_trials);
  const std::vector<std::string> args = {binary,
                                         "--listen=127.0.0.1:0",
                                         "--db=" + (dir / "coordinator.db").string(),
                                         "--user-token-file=" + (dir / "user.token").string(),
                                         "--worker-token-file=" + (dir / "worker.token").string(),
                                         "--task-trials=" + trials,
                                         "--rl-task-trials=" + trials,
                                         "--max-workers=100000",
                                         "--log-level=warn",
                                         "--http-listen=off"};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out[1], 1);
    close(out[0]);
    close(out[1]);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(out[1]);
  std::string line;
  char c;
  while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
  close(out[0]);  // the coordinator's later lines go nowhere; it writes few
  const size_t colon = line.rfind(':');
  if (line.find("listening on") == std::string::npos || colon == std::string::npos) {
    std::fprintf(stderr, "coordinator_bench: %s did not start (it printed \"%s\")\n",
                 binary.c_str(), line.c_str());
    return {pid, 0};
  }
  return {pid, std::atoi(line.c_str() + colon + 1)};
}

void Stop(const Coordinator& c) {
  if (c.pid <= 0) return;
  kill(c.pid, SIGTERM);
  waitpid(c.pid, nullptr, 0);
}

// What every simulated worker shares: where to send, and what it measured.
struct Shared {
  std::string address;
  std::string token;
  int max_tasks = 1;
  int trial_us = 0;  // how long a simulated trial "runs" before its task is reported
  std::atomic<bool> done{false};
  std::atomic<int64_t> accepted{0};
  absl::Mutex mu;
  std::vector<double> lease_ms ABSL_GUARDED_BY(mu), report_ms ABSL_GUARDED_BY(mu);
};

// A synthetic result of `members` agents; every fourth trial a success.
void Synthetic(mural::v1::TrialResult* r, int members, int index) {
  r->set_success(index % 4 == 0);
  for (int m = 0; m < members; ++m) {
    mural::v1::AgentResult* a = r->add_agents();
    a->set_role(std::string(1, static_cast<char>('A' + m)));
    a->set_success(r->success());
  }
}

void SimulatedWorker(Shared& s, int w, int members) {
  grpc::ChannelArguments args;
  args.SetInt("mural.bench.worker", w);  // a channel (and connection) of its own
  auto stub = mural::v1::WorkerService::NewStub(
      grpc::CreateCustomChannel(s.address, grpc::InsecureChannelCredentials(), args));
  auto call = [&](grpc::ClientContext& ctx) {
    ctx.AddMetadata("authorization", "Bearer " + s.token);
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  };
  std::string id;
  {
    grpc::ClientContext ctx;
    call(ctx);
    mural::v1::RegisterWorkerRequest req;
    req.set_name("bench");
    req.set_cores(s.max_tasks);
    mural::v1::RegisterWorkerResponse resp;
    if (!stub->RegisterWorker(&ctx, req, &resp).ok()) return;
    id = resp.worker_id();
  }
  std::vector<double> my_lease, my_report;
  auto timed = [](std::vector<double>& into, const auto& rpc) {
    const auto t0 = std::chrono::steady_clock::now();
    const grpc::Status status = rpc();
    into.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    return status;
  };
  while (!s.done) {
    grpc::ClientContext ctx;
    call(ctx);
    mural::v1::LeaseTasksRequest req;
    req.set_worker_id(id);
    req.set_max_tasks(s.max_tasks);
    mural::v1::LeaseTasksResponse resp;
    std::vector<double> one;
    if (!timed(one, [&] { return stub->LeaseTasks(&ctx, req, &resp); }).ok()) break;
    // A lease that found nothing long-polled (up to half a second) and says nothing about
    // how fast work is handed out: only leases that got tasks are counted.
    if (resp.tasks_size() == 0) continue;
    my_lease.push_back(one.front());
    if (s.trial_us > 0) {  // the lease's trials, run one after another by a core
      int trials = 0;
      for (const mural::v1::Task& t : resp.tasks()) trials += std::max(1, t.count());
      std::this_thread::sleep_for(std::chrono::microseconds(int64_t{trials} * s.trial_us));
    }
    mural::v1::ReportResultsRequest r;
    r.set_worker_id(id);
    for (const mural::v1::Task& t : resp.tasks()) {
      mural::v1::ReportResultsRequest::Report* one = r.add_reports();
      one->set_task(t.task());
      one->set_token(t.token());
      one->set_attempt(t.attempt());
      if (t.count() > 1) {
        for (int j = 0; j < t.count(); ++j) Synthetic(one->add_results(), members, t.index() + j);
      } else {
        Synthetic(one->mutable_result(), members, t.index());
      }
    }
    grpc::ClientContext rctx;
    call(rctx);
    mural::v1::ReportResultsResponse rr;
    const grpc::Status status =
        timed(my_report, [&] { return stub->ReportResults(&rctx, r, &rr); });
    for (int o = 0; status.ok() && o < rr.outcomes_size(); ++o) {
      if (rr.outcomes(o).code() == 0 && rr.outcomes(o).accepted()) {
        s.accepted += std::max(1, resp.tasks(o).count());
      }
    }
  }
  absl::MutexLock lock(&s.mu);
  s.lease_ms.insert(s.lease_ms.end(), my_lease.begin(), my_lease.end());
  s.report_ms.insert(s.report_ms.end(), my_report.begin(), my_report.end());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The coordinator against many simulated workers.", "coordinator_bench");
  mural::flags::Configure(app);
  int workers = 1000, task_trials = 64, max_tasks = 1, trial_us = 0;
  double scale = 4;
  std::string binary = "build/release/coordinator/mural-coordinator";
  std::string spec_file = "plans/experiments/singlepass.textpb";
  mural::flags::AddInteger(app, "--workers", workers, "simulated workers", true)
      ->check(mural::flags::InRange(1, 20000));
  mural::flags::AddInteger(app, "--task-trials", task_trials, "trials per task", true)
      ->check(mural::flags::InRange(1, 4096));
  mural::flags::AddInteger(app, "--max-tasks", max_tasks, "tasks per lease (a worker's cores)",
                           true)
      ->check(mural::flags::InRange(1, 256));
  mural::flags::AddInteger(app, "--trial-us", trial_us,
                           "microseconds a simulated trial takes (0: none; a real core: ~1150)",
                           true)
      ->check(mural::flags::InRange(0, 1000000));
  app.add_option("--scale", scale, "the spec's scale")->capture_default_str();
  app.add_option("--coordinator", binary, "the mural-coordinator binary")->capture_default_str();
  app.add_option("--spec", spec_file, "the experiment spec")->capture_default_str();
  if (std::optional<int> code = mural::flags::Parse(app, argc, argv)) return *code;

  absl::StatusOr<mural::experiment::Experiment> e = mural::experiment::LoadExperiment(spec_file);
  if (!e.ok()) {
    std::fprintf(stderr, "coordinator_bench: %s\n", std::string(e.status().message()).c_str());
    return 1;
  }
  std::string spec = e->spec_text;
  if (size_t at = spec.find("rl_round_size:"); at != std::string::npos) {
    spec.replace(at, spec.find('\n', at) - at, "rl_round_size: 1000000");
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / absl::StrCat("mural_coordinator_bench.", getpid());
  std::filesystem::create_directories(dir);
  const Coordinator coordinator = Start(binary, dir, task_trials);
  if (coordinator.port == 0) {
    Stop(coordinator);
    return 1;
  }
  Shared s;
  s.address = absl::StrCat("127.0.0.1:", coordinator.port);
  s.token = "bench-worker.token-0123456789abcdef";
  s.max_tasks = max_tasks;
  s.trial_us = trial_us;
  auto user = mural::v1::UserService::NewStub(
      grpc::CreateChannel(s.address, grpc::InsecureChannelCredentials()));
  auto as_user = [](grpc::ClientContext& ctx) {
    ctx.AddMetadata("authorization", "Bearer bench-user.token-0123456789abcdef");
  };
  // The workers first, so the job's first tasks find them all waiting.
  const int members = e->spec.team_size();
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back([&, w] { SimulatedWorker(s, w, members); });
  std::this_thread::sleep_for(std::chrono::seconds(2));

  rusage self0;
  getrusage(RUSAGE_SELF, &self0);
  const double cpu0 = CpuSeconds(coordinator.pid);
  const auto start = std::chrono::steady_clock::now();
  mural::v1::SubmitJobRequest submit;
  submit.set_spec(spec);
  submit.set_plan(e->plan_text);
  submit.set_scale(scale);
  mural::v1::SubmitJobResponse submitted;
  {
    grpc::ClientContext ctx;
    as_user(ctx);
    if (grpc::Status st = user->SubmitJob(&ctx, submit, &submitted); !st.ok()) {
      std::fprintf(stderr, "coordinator_bench: submit: %s\n", st.error_message().c_str());
      s.done = true;
    }
  }
  mural::v1::Job job;
  double peak_rss = 0;
  while (!s.done) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    peak_rss = std::max(peak_rss, MemoryMb(coordinator.pid).first);
    grpc::ClientContext ctx;
    as_user(ctx);
    mural::v1::GetJobRequest get;
    get.set_id(submitted.job().id());
    if (!user->GetJob(&ctx, get, &job).ok() || mural::experiment::IsTerminal(job.state())) break;
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = CpuSeconds(coordinator.pid) - cpu0;
  const auto [rss, hwm] = MemoryMb(coordinator.pid);
  s.done = true;
  for (std::thread& t : pool) t.join();
  rusage self1;
  getrusage(RUSAGE_SELF, &self1);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec / 1e6; };
  const double workers_cpu = seconds(self1.ru_utime) + seconds(self1.ru_stime) -
                             seconds(self0.ru_utime) - seconds(self0.ru_stime);
  Stop(coordinator);
  std::filesystem::remove_all(dir);

  const int64_t accepted = s.accepted;
  std::printf(
      "coordinator_bench: %d workers, tasks of %d trials, %d per lease, trials of %d us: job %s, "
      "%lld trial results accepted in %.2f s: %.0f results/s\n",
      workers, task_trials, max_tasks, trial_us,
      std::string(mural::experiment::JobStateName(job.state())).c_str(),
      static_cast<long long>(accepted), secs, static_cast<double>(accepted) / secs);
  std::printf(
      "  coordinator CPU %.2f s: %.2f us per trial; RSS %.1f MB at the end (peak %.1f MB)\n", cpu,
      1e6 * cpu / std::max<double>(1, static_cast<double>(accepted)), rss, std::max(peak_rss, hwm));
  std::printf("  simulated workers' CPU %.2f s (%.2f us per trial)\n", workers_cpu,
              1e6 * workers_cpu / std::max<double>(1, static_cast<double>(accepted)));
  absl::MutexLock lock(&s.mu);
  std::printf("  LeaseTasks (with tasks) p50 %7.2f ms  p99 %7.2f ms  max %7.2f ms  (%zu calls)\n",
              Percentile(s.lease_ms, 0.5), Percentile(s.lease_ms, 0.99),
              Percentile(s.lease_ms, 1.0), s.lease_ms.size());
  std::printf("  ReportResults           p50 %7.2f ms  p99 %7.2f ms  max %7.2f ms  (%zu calls)\n",
              Percentile(s.report_ms, 0.5), Percentile(s.report_ms, 0.99),
              Percentile(s.report_ms, 1.0), s.report_ms.size());
  return job.state() == mural::experiment::JobState::JOB_STATE_DONE ? 0 : 1;
}
