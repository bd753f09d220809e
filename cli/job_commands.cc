#include "cli/job_commands.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/grpc_tls.h"
#include "base/read_file.h"
#include "base/status_macros.h"
#include "cli/cluster_command.h"
#include "cli/progress.h"
#include "cli/spec_commands.h"
#include "experiment/spec.h"
#include "experiment/states.h"
#include "grpcpp/grpcpp.h"
#include "mural/v1/cluster.grpc.pb.h"

namespace mural::cli {
namespace {

// Where the coordinator is and how to reach it: every `mural job` command and `mural
// workers` take these flags.
struct Connection {
  std::string coordinator;
  std::string token_file;
  std::string state_dir;
  std::string tls_ca;
  std::string tls_cert;
  std::string tls_key;
};

void AddConnectionFlags(CLI::App& command, Connection& c) {
  const struct {
    const char* name;
    std::string Connection::*value;
    const char* type;
    const char* help;
  } kFlags[] = {
      {"--coordinator", &Connection::coordinator, "HOST:PORT",
       "the coordinator (default $MURAL_COORDINATOR, else 127.0.0.1:7400)"},
      {"--token-file", &Connection::token_file, "FILE",
       "the user token's file (default $MURAL_TOKEN_FILE)"},
      {"--state-dir", &Connection::state_dir, "DIR",
       "where `mural cluster up` keeps its address and tokens"},
      {"--tls-ca", &Connection::tls_ca, "FILE",
       "PEM CA of the coordinator's certificate: connect with TLS (default $MURAL_TLS_CA)"},
      {"--tls-cert", &Connection::tls_cert, "FILE",
       "PEM client certificate, for a coordinator that asks (default $MURAL_TLS_CERT)"},
      {"--tls-key", &Connection::tls_key, "FILE",
       "PEM private key of --tls-cert (default $MURAL_TLS_KEY)"},
  };
  for (const auto& f : kFlags) command.add_option(f.name, c.*f.value, f.help)->type_name(f.type);
}

// A flag's value, else the environment variable's.
std::string FlagOrEnv(const std::string& flag, const char* env) {
  std::string v = flag;
  if (v.empty() && std::getenv(env)) v = std::getenv(env);
  return v;
}

class Client {
 public:
  static absl::StatusOr<Client> Connect(const Connection& c) {
    // Flags, then the environment, then the cluster `mural cluster up` recorded.
    const std::string state = StateDir(c.state_dir);
    std::string address = FlagOrEnv(c.coordinator, "MURAL_COORDINATOR");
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
    std::string token_file = FlagOrEnv(c.token_file, "MURAL_TOKEN_FILE");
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
    MURAL_ASSIGN_OR_RETURN(const std::shared_ptr<grpc::ChannelCredentials> credentials,
                           ChannelCredentialsFor({.ca = FlagOrEnv(c.tls_ca, "MURAL_TLS_CA"),
                                                  .cert = FlagOrEnv(c.tls_cert, "MURAL_TLS_CERT"),
                                                  .key = FlagOrEnv(c.tls_key, "MURAL_TLS_KEY")}));
    grpc::ChannelArguments ch;
    ch.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 30000);
    ch.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
    ch.SetMaxReceiveMessageSize(128 << 20);
    return Client(
        mural::v1::UserService::NewStub(grpc::CreateCustomChannel(address, credentials, ch)),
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

// A job's end as the command's exit status: 0 only for done.
int ExitFor(experiment::JobState state) {
  return state == experiment::JobState::JOB_STATE_DONE ? kExitOk : kExitFailure;
}

// The flags of the job commands; each command reads the ones it declares.
struct JobFlags {
  Connection connection;
  int64_t job = 0;  // JOB, for the commands on one job
  std::string spec;
  double scale = 1;
  bool wait = false;
  bool skip_start_check = false;  // job submit
  bool json = false;              // job watch --json
  std::string what = "merged";
  std::optional<std::string> out;  // -o DIR
};

// The command's body with a connected client: a client that cannot be made (no token, bad
// TLS files) is a usage error, said once here.
using Body = int (*)(const JobFlags&, Client*);
int WithClient(const std::string& what, const JobFlags& f, Body body) {
  absl::StatusOr<Client> c = Client::Connect(f.connection);
  if (!c.ok()) {
    std::cerr << "mural job " << what << ": " << c.status().message() << "\n";
    return kExitUsage;
  }
  return body(f, &*c);
}

int Submit(const JobFlags& f, Client* c) {
  const std::string& path = f.spec;
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(path);
  if (!e.ok()) {
    std::cerr << e.status().message() << "\n";
    return ExitCodeFor(e.status());
  }
  if (!f.skip_start_check) {
    if (const int code = RefuseUnstartable(*e, path, "mural job submit"); code != kExitOk) {
      return code;
    }
  }
  const double scale = f.scale;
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
  if (!f.wait) return kExitOk;
  std::string last;
  while (true) {
    grpc::ClientContext poll;
    c->Prepare(poll);
    mural::v1::GetJobRequest get;
    get.set_id(resp.job().id());
    mural::v1::Job job;
    if (grpc::Status s = c->stub().GetJob(&poll, get, &job); !s.ok()) return Fail("submit", s);
    const std::string line = JobLine(job);
    if (line != last) std::cerr << line << "\n";
    last = line;
    if (experiment::IsTerminal(job.state())) return ExitFor(job.state());
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

int List(const JobFlags&, Client* c) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::ListJobsResponse resp;
  if (grpc::Status s = c->stub().ListJobs(&ctx, {}, &resp); !s.ok()) return Fail("list", s);
  for (const mural::v1::Job& j : resp.jobs()) std::cout << JobLine(j) << "\n";
  return kExitOk;
}

int Status(const JobFlags& f, Client* c) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::GetJobRequest req;
  req.set_id(f.job);
  mural::v1::Job job;
  if (grpc::Status s = c->stub().GetJob(&ctx, req, &job); !s.ok()) return Fail("status", s);
  std::cout << JobLine(job) << "\n";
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

int Download(const JobFlags& f, Client* c) {
  const int64_t id = f.job;
  const std::string& what = f.what;
  const std::string dir = f.out.value_or(absl::StrCat("job-", id));
  std::vector<mural::v1::DownloadPlanRequest> wanted;
  if (what == "rl" || what == "refined") {
    // Every role and opponent count of the job, or every refinement round's plan.
    grpc::ClientContext ctx;
    c->Prepare(ctx);
    mural::v1::GetJobRequest get;
    get.set_id(id);
    mural::v1::Job job;
    if (grpc::Status s = c->stub().GetJob(&ctx, get, &job); !s.ok()) return Fail("download", s);
    for (int round = 1; what == "refined" && round <= job.refine_rounds(); ++round) {
      mural::v1::DownloadPlanRequest r;
      r.set_job(id);
      r.set_what("refined");
      r.set_round(round);
      wanted.push_back(r);
    }
    for (const std::string& role : job.roles()) {
      if (what != "rl") break;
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
    const std::string name = what == "rl"
                                 ? absl::StrCat("rl-", r.role(), "-", r.opponents(), "opp.mpl")
                             : what == "refined" ? absl::StrCat("refined-", r.round(), ".mpl")
                                                 : what + ".mpl";
    if (int rc = Save(dir, name, text); rc != kExitOk) return rc;
    ++saved;
  }
  if (saved == 0) {
    std::cerr << "mural job download: job " << id << " has no " << what << " plans yet\n";
    return kExitFailure;
  }
  return kExitOk;
}

int Report(const JobFlags& f, Client* c) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::GetReportRequest req;
  req.set_job(f.job);
  mural::v1::Report report;
  if (grpc::Status s = c->stub().GetReport(&ctx, req, &report); !s.ok()) return Fail("report", s);
  if (!f.out) {
    std::cout << report.markdown();
    return kExitOk;
  }
  const std::string& dir = *f.out;
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"report.json", report.json()},
                                                        {"report.md", report.markdown()},
                                                        {"curves.svg", report.svg()}}) {
    if (int rc = Save(dir, name, text); rc != kExitOk) return rc;
  }
  return kExitOk;
}

int Cancel(const JobFlags& f, Client* c) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::CancelJobRequest req;
  req.set_id(f.job);
  mural::v1::Job job;
  if (grpc::Status s = c->stub().CancelJob(&ctx, req, &job); !s.ok()) return Fail("cancel", s);
  std::cout << JobLine(job) << "\n";
  return kExitOk;
}

// Progress as the coordinator streams it: redrawn bars on a terminal, lines otherwise, the
// Job as JSON lines with --json (and then nothing else on stdout).
int Watch(const JobFlags& f, Client* c) {
  grpc::ClientContext ctx;
  c->Prepare(ctx, 24 * 3600);
  mural::v1::WatchJobRequest req;
  req.set_id(f.job);
  std::unique_ptr<grpc::ClientReader<mural::v1::Job>> reader = c->stub().WatchJob(&ctx, req);
  ProgressRenderer progress(OptionsForStream(STDOUT_FILENO, f.json));
  mural::v1::Job job;
  while (reader->Read(&job)) std::cout << progress.Update(job) << std::flush;
  std::cout << progress.Finish() << std::flush;
  if (grpc::Status s = reader->Finish(); !s.ok()) return Fail("watch", s);
  return ExitFor(job.state());
}

int Workers(const JobFlags&, Client* c) {
  grpc::ClientContext ctx;
  c->Prepare(ctx);
  mural::v1::ListWorkersResponse resp;
  if (grpc::Status s = c->stub().ListWorkers(&ctx, {}, &resp); !s.ok()) return Fail("workers", s);
  for (const mural::v1::WorkerInfo& w : resp.workers()) {
    std::cout << absl::StrFormat(
        "%s  %s  %d cores  %s (seen %.1f s ago)  %d leased, %d accepted%s\n", w.id(), w.name(),
        w.cores(), w.active() ? "active" : "gone", w.last_seen_ms() / 1000.0, w.tasks_leased(),
        w.results_accepted(),
        w.backend().empty() || w.backend() == "in-process"
            ? ""
            : absl::StrCat("  trials on ", w.backend()));
  }
  return kExitOk;
}

// A command that runs `body` with a client, on the flags it reads into a JobFlags of its
// own (kept by the action); `job`: it takes the JOB argument.
std::pair<CLI::App*, JobFlags*> Add(CLI::App& parent, const std::string& name,
                                    const std::string& summary, bool job, Body body) {
  auto f = std::make_shared<JobFlags>();
  CLI::App* c = parent.add_subcommand(name, summary);
  if (job) {
    flags::AddInteger(*c, "JOB", f->job, "the job id")
        ->required()
        ->check(flags::AtLeast<int64_t>(1));
  }
  AddConnectionFlags(*c, f->connection);
  flags::OnRun(*c, [f, name, body] { return WithClient(name, *f, body); });
  return {c, f.get()};
}

}  // namespace

void AddWorkersCommand(CLI::App& root) {
  Add(root, "workers", "List the coordinator's workers.", false, Workers);
}

void AddJobCommand(CLI::App& root) {
  CLI::App& job =
      *root.add_subcommand("job", "Submit experiments to a coordinator and fetch results.");
  auto [submit, s] =
      Add(job, "submit", "Submit an experiment spec; prints the job id.", false, Submit);
  submit->add_option("SPEC", s->spec, "the experiment spec")->required();
  AddScaleFlag(*submit, s->scale, "multiply trial counts");
  submit->add_flag("--wait", s->wait, "wait for the job to end, printing progress");
  submit->add_flag("--skip-start-check", s->skip_start_check,
                   "submit even when the spec's start cannot satisfy the plan's first step "
                   "(see mural spec check)");
  Add(job, "list", "List the coordinator's jobs.", false, List);
  Add(job, "status", "One job's state and progress.", true, Status);
  auto [watch, w] = Add(job, "watch", "Follow a job's progress until it ends.", true, Watch);
  watch->add_flag("--json", w->json,
                  "one JSON line per update (the mural.v1.Job, protobuf's JSON mapping)");
  Add(job, "cancel", "Stop a job that has not ended.", true, Cancel);
  auto [download, d] = Add(job, "download", "Download a job's plans as MuRAL-PL.", true, Download);
  download->add_option("--what", d->what, "which plans")
      ->check(CLI::IsMember({"merged", "rl", "skeletal", "refined"}))
      ->capture_default_str();
  download->add_option("-o", d->out, "directory (default job-ID)")->type_name("DIR");
  auto [report, r] = Add(
      job, "report", "A finished job's report (report.md on stdout, or the three files to -o DIR).",
      true, Report);
  report->add_option("-o", r->out, "write report.json/md, curves.svg here")->type_name("DIR");
  flags::Group(job);
}

}  // namespace mural::cli
