#include "cli/job_commands.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/grpc_tls.h"
#include "base/read_file.h"
#include "cli/cluster_command.h"
#include "experiment/spec.h"
#include "experiment/states.h"
#include "grpcpp/grpcpp.h"
#include "mural/v1/cluster.grpc.pb.h"

namespace mural::cli {
namespace {

const std::vector<Flag> kConnection = {
    {.name = "--coordinator",
     .takes_value = true,
     .help = "HOST:PORT (default $MURAL_COORDINATOR, else 127.0.0.1:7400)"},
    {.name = "--token-file",
     .takes_value = true,
     .help = "the user token's file (default $MURAL_TOKEN_FILE)"},
    {.name = "--state-dir",
     .takes_value = true,
     .help = "where `mural cluster up` keeps its address and tokens"},
    {.name = "--tls-ca",
     .takes_value = true,
     .help = "PEM CA of the coordinator's certificate: connect with TLS (default $MURAL_TLS_CA)"},
    {.name = "--tls-cert",
     .takes_value = true,
     .help = "PEM client certificate, for a coordinator that asks (default $MURAL_TLS_CERT)"},
    {.name = "--tls-key",
     .takes_value = true,
     .help = "PEM private key of --tls-cert (default $MURAL_TLS_KEY)"}};

// A flag's value, else the environment variable's.
std::string FlagOrEnv(const Args& args, const char* flag, const char* env) {
  std::string v = args.Get(flag);
  if (v.empty() && std::getenv(env)) v = std::getenv(env);
  return v;
}

std::vector<Flag> With(std::vector<Flag> flags) {
  flags.insert(flags.end(), kConnection.begin(), kConnection.end());
  return flags;
}

class Client {
 public:
  static absl::StatusOr<Client> Connect(const Args& args) {
    // Flags, then the environment, then the cluster `mural cluster up` recorded.
    const std::string state = StateDir(args.Get("--state-dir"));
    std::string address = FlagOrEnv(args, "--coordinator", "MURAL_COORDINATOR");
    if (address.empty()) {
      // No recorded cluster is no error (the default address follows); an unreadable one is.
      absl::StatusOr<std::string> recorded = ReadFirstLine(state + "/cluster");
      if (recorded.ok()) {
        address = *std::move(recorded);
      } else if (recorded.status().code() != absl::StatusCode::kNotFound) {
        return recorded.status();
      }
    }
    if (address.empty()) address = "127.0.0.1:7400";
    std::string token_file = FlagOrEnv(args, "--token-file", "MURAL_TOKEN_FILE");
    if (token_file.empty() && std::filesystem::exists(state + "/user.token")) {
      token_file = state + "/user.token";
    }
    if (token_file.empty()) {
      return absl::InvalidArgumentError(
          "--token-file (or MURAL_TOKEN_FILE, or a cluster started by `mural cluster up`) is "
          "required");
    }
    absl::StatusOr<std::string> token = ReadFirstLine(token_file);
    if (!token.ok()) {
      return absl::Status(token.status().code(),
                          absl::StrCat(token.status().message(), " (cannot read the token)"));
    }
    if (token->empty()) return absl::NotFoundError(absl::StrCat(token_file, ": no token in it"));
    absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
        ChannelCredentialsFor({.ca = FlagOrEnv(args, "--tls-ca", "MURAL_TLS_CA"),
                               .cert = FlagOrEnv(args, "--tls-cert", "MURAL_TLS_CERT"),
                               .key = FlagOrEnv(args, "--tls-key", "MURAL_TLS_KEY")});
    if (!credentials.ok()) return credentials.status();
    grpc::ChannelArguments ch;
    ch.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 30000);
    ch.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
    ch.SetMaxReceiveMessageSize(128 << 20);
    return Client(
        mural::v1::UserService::NewStub(grpc::CreateCustomChannel(address, *credentials, ch)),
        *std::move(token));
  }

  void Prepare(grpc::ClientContext& ctx, int seconds = 30) const {
    ctx.AddMetadata("authorization", "Bearer " + token_);
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
  }
  mural::v1::UserService::Stub& stub() { return *stub_; }

 private:
  Client(std::unique_ptr<mural::v1::UserService::Stub> stub, std::string token)
      : stub_(std::move(stub)), token_(std::move(token)) {}
  std::unique_ptr<mural::v1::UserService::Stub> stub_;
  std::string token_;
};

int Fail(const std::string& what, const grpc::Status& s) {
  std::cerr << "mural job " << what << ": " << s.error_message() << " ("
            << static_cast<int>(s.error_code()) << ")\n";
  return s.error_code() == grpc::StatusCode::INVALID_ARGUMENT ? kExitUsage : kExitFailure;
}

std::string Line(const mural::v1::Job& j) {
  std::string out = absl::StrCat("job ", j.id(), " ", j.name(), " (", j.plan(), ", scale ",
                                 j.scale(), "): ", experiment::JobStateName(j.state()));
  if (!j.reason().empty()) absl::StrAppend(&out, " — ", j.reason());
  for (const auto& p : j.progress()) {
    absl::StrAppend(&out, "; ", experiment::PhaseName(p.phase()), " ", p.done(), "/", p.total());
  }
  return out;
}

// Live success rates: "rl 1:0.61 2:0.43 ..." per application phase with trials done.
std::string Rates(const mural::v1::Job& j) {
  std::string out;
  using experiment::Phase;
  for (const Phase phase : {Phase::PHASE_RETRIEVAL, Phase::PHASE_SEARCH, Phase::PHASE_RL}) {
    std::string line;
    for (const auto& c : j.counts()) {
      if (c.phase() != phase || c.done() == 0) continue;
      absl::StrAppend(&line, " ", c.opponents(), ":",
                      absl::StrFormat("%.2f", static_cast<double>(c.successes()) / c.done()));
    }
    if (!line.empty()) {
      absl::StrAppend(&out, out.empty() ? "" : "; ", experiment::PhaseName(phase), line);
    }
  }
  return out;
}

// A job's end as the command's exit status: 0 only for done.
int ExitFor(experiment::JobState state) {
  return state == experiment::JobState::JOB_STATE_DONE ? kExitOk : kExitFailure;
}

// Workers, trials/s and ETA.
std::string Pace(const mural::v1::Job& j) {
  std::string out = absl::StrCat(j.active_workers(), " workers");
  if (j.trials_per_second() > 0) {
    absl::StrAppend(&out, absl::StrFormat(", %.0f trials/s", j.trials_per_second()));
  }
  if (j.eta_seconds() > 0) absl::StrAppend(&out, absl::StrFormat(", ETA %.0fs", j.eta_seconds()));
  return out;
}

// The command's body with a connected client and, for commands on a job, its id: usage
// errors (no token, a JOB that is not an id) are said once here.
using Body = int (*)(const Args&, Client*, int64_t);
std::function<int(const Args&)> WithClient(std::string what, bool takes_job, Body body) {
  return [what, takes_job, body](const Args& args) {
    int64_t id = 0;
    if (takes_job && (!absl::SimpleAtoi(args.positional[0], &id) || id <= 0)) {
      std::cerr << "mural job " << what << ": JOB is a job id\n";
      return kExitUsage;
    }
    absl::StatusOr<Client> c = Client::Connect(args);
    if (!c.ok()) {
      std::cerr << "mural job " << what << ": " << c.status().message() << "\n";
      return kExitUsage;
    }
    return body(args, &*c, id);
  };
}

int Submit(const Args& args, Client* c, int64_t) {
  const std::string path = args.positional[0];
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(path);
  if (!e.ok()) {
    std::cerr << e.status().message() << "\n";
    return ExitCodeFor(e.status());
  }
  double scale = 1;
  if (args.Has("--scale")) {
    absl::StatusOr<double> parsed = experiment::ParseScale(args.Get("--scale"));
    if (!parsed.ok()) {
      std::cerr << "mural job submit: " << parsed.status().message() << "\n";
      return kExitUsage;
    }
    scale = *parsed;
  }
  // The very texts LoadExperiment checked (its plan_file resolved against the spec's
  // directory): the coordinator never opens a path of ours.
  mural::v1::SubmitJobRequest req;
  req.set_spec(e->spec_text);
  req.set_plan(e->plan_text);
  req.set_scale(scale);
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::SubmitJobResponse resp;
  if (grpc::Status s = c->stub().SubmitJob(&ctx, req, &resp); !s.ok()) return Fail("submit", s);
  std::cout << resp.job().id() << std::endl;
  if (!args.Has("--wait")) return kExitOk;
  std::string last;
  while (true) {
    grpc::ClientContext poll;
    c->Prepare(poll);
    mural::v1::GetJobRequest get;
    get.set_id(resp.job().id());
    mural::v1::Job job;
    if (grpc::Status s = c->stub().GetJob(&poll, get, &job); !s.ok()) return Fail("submit", s);
    const std::string line = Line(job);
    if (line != last) std::cerr << line << "\n";
    last = line;
    if (experiment::IsTerminal(job.state())) return ExitFor(job.state());
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

int List(const Args&, Client* c, int64_t) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::ListJobsResponse resp;
  if (grpc::Status s = c->stub().ListJobs(&ctx, {}, &resp); !s.ok()) return Fail("list", s);
  for (const mural::v1::Job& j : resp.jobs()) std::cout << Line(j) << "\n";
  return kExitOk;
}

int Status(const Args&, Client* c, int64_t id) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::GetJobRequest req;
  req.set_id(id);
  mural::v1::Job job;
  if (grpc::Status s = c->stub().GetJob(&ctx, req, &job); !s.ok()) return Fail("status", s);
  std::cout << Line(job) << "\n";
  return kExitOk;
}

// Writes `name` under `dir` (created).
int Save(const std::string& dir, const std::string& name, const std::string& text) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (absl::Status s = WriteFileAtomically(dir + "/" + name, text); !s.ok()) {
    std::cerr << "mural job: " << s.message() << "\n";
    return kExitFailure;
  }
  std::cout << dir << "/" << name << "\n";
  return kExitOk;
}

int Download(const Args& args, Client* c, int64_t id) {
  const std::string what = args.Has("--what") ? args.Get("--what") : "merged";
  if (what != "merged" && what != "skeletal" && what != "rl") {
    std::cerr << "mural job download: --what is merged, rl or skeletal\n";
    return kExitUsage;
  }
  const std::string dir = args.Has("-o") ? args.Get("-o") : absl::StrCat("job-", id);
  std::vector<mural::v1::DownloadPlanRequest> wanted;
  if (what == "rl") {
    // Every role and opponent count of the job.
    grpc::ClientContext ctx;
    c->Prepare(ctx);
    mural::v1::GetJobRequest get;
    get.set_id(id);
    mural::v1::Job job;
    if (grpc::Status s = c->stub().GetJob(&ctx, get, &job); !s.ok()) return Fail("download", s);
    for (const std::string& role : job.roles()) {
      for (int k : job.opponent_counts()) {
        mural::v1::DownloadPlanRequest r;
        r.set_job(id);
        r.set_what("rl");
        r.set_role(role);
        r.set_opponents(k);
        wanted.push_back(r);
      }
    }
  } else {
    mural::v1::DownloadPlanRequest r;
    r.set_job(id);
    r.set_what(what);
    wanted.push_back(r);
  }
  int saved = 0;
  for (const mural::v1::DownloadPlanRequest& r : wanted) {
    grpc::ClientContext ctx;
    c->Prepare(ctx, 120);
    std::unique_ptr<grpc::ClientReader<mural::v1::PlanChunk>> reader =
        c->stub().DownloadPlan(&ctx, r);
    std::string text;
    mural::v1::PlanChunk chunk;
    while (reader->Read(&chunk)) text += chunk.text();
    const grpc::Status s = reader->Finish();
    if (!s.ok()) return Fail("download", s);
    const std::string name =
        what == "rl" ? absl::StrCat("rl-", r.role(), "-", r.opponents(), "opp.mpl") : what + ".mpl";
    if (int rc = Save(dir, name, text); rc != kExitOk) return rc;
    ++saved;
  }
  if (saved == 0) {
    std::cerr << "mural job download: job " << id << " has no " << what << " plans yet\n";
    return kExitFailure;
  }
  return kExitOk;
}

int Report(const Args& args, Client* c, int64_t id) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::GetReportRequest req;
  req.set_job(id);
  mural::v1::Report report;
  if (grpc::Status s = c->stub().GetReport(&ctx, req, &report); !s.ok()) return Fail("report", s);
  if (!args.Has("-o")) {
    std::cout << report.markdown();
    return kExitOk;
  }
  const std::string dir = args.Get("-o");
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"report.json", report.json()},
                                                        {"report.md", report.markdown()},
                                                        {"curves.svg", report.svg()}}) {
    if (int rc = Save(dir, name, text); rc != kExitOk) return rc;
  }
  return kExitOk;
}

int Cancel(const Args&, Client* c, int64_t id) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::CancelJobRequest req;
  req.set_id(id);
  mural::v1::Job job;
  if (grpc::Status s = c->stub().CancelJob(&ctx, req, &job); !s.ok()) return Fail("cancel", s);
  std::cout << Line(job) << "\n";
  return kExitOk;
}

// Progress as the coordinator streams it: redrawn bars on a terminal, lines otherwise.
int Watch(const Args&, Client* c, int64_t id) {
  grpc::ClientContext ctx;
  c->Prepare(ctx, 24 * 3600);
  mural::v1::WatchJobRequest req;
  req.set_id(id);
  std::unique_ptr<grpc::ClientReader<mural::v1::Job>> reader = c->stub().WatchJob(&ctx, req);
  const bool tty = isatty(STDOUT_FILENO) == 1;
  mural::v1::Job job;
  int drawn = 0;
  while (reader->Read(&job)) {
    if (!tty) {
      std::cout << Line(job) << "; " << Pace(job);
      if (const std::string rates = Rates(job); !rates.empty()) std::cout << "; " << rates;
      std::cout << std::endl;
      continue;
    }
    std::string out;
    for (int i = 0; i < drawn; ++i) out += "\033[A\033[K";  // back over the last drawing
    out += absl::StrCat("job ", job.id(), " ", job.name(), ": ",
                        experiment::JobStateName(job.state()), "\n");
    for (const auto& p : job.progress()) {
      constexpr int kWidth = 30;
      const int filled = p.total() > 0 ? kWidth * p.done() / p.total() : kWidth;
      out += absl::StrFormat("  %-9s [%s%s] %d/%d\n", experiment::PhaseName(p.phase()),
                             std::string(filled, '#'), std::string(kWidth - filled, '.'), p.done(),
                             p.total());
    }
    out += absl::StrCat("  ", Pace(job), "\n");
    const std::string rates = Rates(job);
    if (!rates.empty()) out += absl::StrCat("  success ", rates, "\n");
    drawn = 2 + job.progress_size() + (rates.empty() ? 0 : 1);
    std::cout << out << std::flush;
  }
  if (grpc::Status s = reader->Finish(); !s.ok()) return Fail("watch", s);
  if (!job.reason().empty()) std::cout << job.reason() << "\n";
  return ExitFor(job.state());
}

int Workers(const Args&, Client* c, int64_t) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::ListWorkersResponse resp;
  if (grpc::Status s = c->stub().ListWorkers(&ctx, {}, &resp); !s.ok()) return Fail("workers", s);
  for (const mural::v1::WorkerInfo& w : resp.workers()) {
    std::cout << absl::StrFormat("%s  %s  %d cores  %s (seen %.1f s ago)  %d leased, %d accepted\n",
                                 w.id(), w.name(), w.cores(), w.active() ? "active" : "gone",
                                 w.last_seen_ms() / 1000.0, w.tasks_leased(), w.results_accepted());
  }
  return kExitOk;
}

}  // namespace

Command WorkersCommand() {
  return Command{.name = "workers",
                 .summary = "List the coordinator's workers.",
                 .flags = With({}),
                 .max_positional = 0,
                 .run = WithClient("workers", false, Workers)};
}

Command JobCommand() {
  Command job{.name = "job", .summary = "Submit experiments to a coordinator and fetch results."};
  job.subcommands.push_back(Command{
      .name = "submit",
      .summary = "Submit an experiment spec; prints the job id.",
      .usage = "SPEC",
      .flags = With({{.name = "--scale", .takes_value = true, .help = "multiply trial counts"},
                     {.name = "--wait", .help = "wait for the job to end, printing progress"}}),
      .min_positional = 1,
      .max_positional = 1,
      .run = WithClient("submit", false, Submit)});
  job.subcommands.push_back(Command{.name = "list",
                                    .summary = "List the coordinator's jobs.",
                                    .flags = With({}),
                                    .max_positional = 0,
                                    .run = WithClient("list", false, List)});
  job.subcommands.push_back(Command{.name = "status",
                                    .summary = "One job's state and progress.",
                                    .usage = "JOB",
                                    .flags = With({}),
                                    .min_positional = 1,
                                    .max_positional = 1,
                                    .run = WithClient("status", true, Status)});
  job.subcommands.push_back(Command{.name = "watch",
                                    .summary = "Follow a job's progress until it ends.",
                                    .usage = "JOB",
                                    .flags = With({}),
                                    .min_positional = 1,
                                    .max_positional = 1,
                                    .run = WithClient("watch", true, Watch)});
  job.subcommands.push_back(Command{.name = "cancel",
                                    .summary = "Stop a job that has not ended.",
                                    .usage = "JOB",
                                    .flags = With({}),
                                    .min_positional = 1,
                                    .max_positional = 1,
                                    .run = WithClient("cancel", true, Cancel)});
  job.subcommands.push_back(Command{
      .name = "download",
      .summary = "Download a job's plans as MuRAL-PL.",
      .usage = "JOB",
      .flags =
          With({{.name = "--what", .takes_value = true, .help = "merged (default) | rl | skeletal"},
                {.name = "-o", .takes_value = true, .help = "directory (default job-ID)"}}),
      .min_positional = 1,
      .max_positional = 1,
      .run = WithClient("download", true, Download)});
  job.subcommands.push_back(Command{
      .name = "report",
      .summary = "A finished job's report (report.md on stdout, or the three files to -o DIR).",
      .usage = "JOB",
      .flags = With(
          {{.name = "-o", .takes_value = true, .help = "write report.json/md, curves.svg here"}}),
      .min_positional = 1,
      .max_positional = 1,
      .run = WithClient("report", true, Report)});
  return job;
}

}  // namespace mural::cli
