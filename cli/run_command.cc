#include "cli/run_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "arena/soccer_server.h"
#include "base/clock.h"
#include "cli/local_job.h"
#include "cli/progress.h"
#include "cli/spec_commands.h"
#include "experiment/driver.h"
#include "experiment/limits.h"
#include "experiment/report.h"
#include "experiment/spec.h"
#include "plans/printer.h"
#include "worker/pool_executor.h"

namespace mural::cli {
namespace {

struct RunFlags {
  std::string spec;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double scale = 1.0;
  std::optional<std::string> out;
  bool skip_start_check = false;
  std::string soccer_server;  // "": in-process
};

int Run(const RunFlags& f) {
  absl::StatusOr<experiment::Experiment> loaded = experiment::LoadExperiment(f.spec);
  if (!loaded.ok()) {
    std::cerr << loaded.status().message() << "\n";
    return ExitCodeFor(loaded.status());
  }
  // The flag took only scales Scaled takes (AddScaleFlag): this cannot fail.
  absl::StatusOr<experiment::Experiment> e = experiment::Scaled(*std::move(loaded), f.scale);
  if (!e.ok()) {
    std::cerr << "mural run: " << e.status().message() << "\n";
    return kExitFailure;
  }
  const int threads = f.threads;
  // The coordinator's default limits: a spec asking for billions of trials is refused here
  // as there, instead of growing without bound.
  if (absl::Status s = experiment::CheckLimits(e->spec, experiment::Limits()); !s.ok()) {
    std::cerr << "mural run: " << f.spec << ": " << s.message() << "\n";
    return kExitFailure;
  }
  if (!f.skip_start_check) {
    if (const int code = RefuseUnstartable(*e, f.spec, "mural run"); code != kExitOk) return code;
  }
  if (!f.soccer_server.empty()) {
    if (absl::StatusOr<std::string> c = arena::FillServerCommand(f.soccer_server, 0, 1); !c.ok()) {
      std::cerr << "mural run: --soccer-server: " << c.status().message() << "\n";
      return kExitUsage;
    }
  }
  const std::string out = f.out.value_or("mural-run-" + e->spec.name());
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "mural run: cannot create " << out << ": " << ec.message() << "\n";
    return kExitFailure;
  }

  // Progress on stderr (bars on a terminal, lines otherwise), drawn from the Job of the run:
  // the pool reports each result as it lands, for the live success rates.
  ProgressRenderer progress(OptionsForStream(STDERR_FILENO, /*json=*/false));
  const auto start = std::chrono::steady_clock::now();
  LocalJob job(*e, Clock::Real(),
               [&](const mural::v1::Job& j) { std::cerr << progress.Update(j) << std::flush; });
  worker::PoolExecutor pool(
      *e, threads,
      [&](const experiment::TrialRequest& request, const experiment::TrialResult& result) {
        job.TrialDone(request, result);
      },
      f.soccer_server);
  absl::StatusOr<experiment::ExperimentRun> run = experiment::RunExperiment(
      *e, pool, nullptr, [&](const plans::Plan&) { job.Merged(); },
      [&](int round, const std::map<int, int>& retrained) { job.RoundStarted(round, retrained); });
  job.End(run.status());
  std::cerr << progress.Finish() << std::flush;
  if (!run.ok()) {
    std::cerr << "mural run: " << run.status().message() << "\n";
    return kExitFailure;
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::vector<std::pair<std::string, std::string>> files = experiment::RunFiles(*e, *run);
  for (const auto& [name, text] : files) {
    if (absl::Status s = WriteFileAtomically(out + "/" + name, text); !s.ok()) {
      std::cerr << "mural run: " << s.message() << "\n";
      return kExitFailure;
    }
  }
  int trials = 0;
  int64_t missed = 0;  // over UDP: cycles a server stepped without a player's commands
  auto count = [&](const auto& results_by_phase) {
    for (const auto& [phase, by_count] : results_by_phase) {
      for (const auto& [k, results] : by_count) {
        trials += static_cast<int>(results.size());
        for (const experiment::TrialResult& r : results) missed += r.missed_cycles;
      }
    }
  };
  count(run->results);
  for (const experiment::ExperimentRun::Refinement& round : run->refinements) count(round.results);
  std::cerr << absl::StrFormat(
      "mural run: %d trials in %.1f s (%.0f trials/s, %d threads, %s%s); "
      "wrote %s/{merged.mpl,rl-*.mpl,%sreport.json,report.md,curves.svg}\n",
      trials, secs, trials / std::max(secs, 1e-9), threads, worker::BackendName(f.soccer_server),
      f.soccer_server.empty() ? "" : absl::StrCat(", ", missed, " missed cycles"), out,
      run->refinements.empty() ? "" : "refined-*.mpl,");
  return kExitOk;
}

}  // namespace

void AddRunCommand(CLI::App& root) {
  auto f = std::make_shared<RunFlags>();
  CLI::App& run = *root.add_subcommand(
      "run", "Run a whole experiment (training, merge, retrieval, search, RL) and report it.");
  run.add_option("SPEC", f->spec, "the experiment spec")->required();
  flags::AddInteger(run, "--threads", f->threads,
                    "trial threads (default: the machine's cores); never changes results")
      ->check(flags::InRange(1, 256));
  AddScaleFlag(run, f->scale, "multiply the spec's trial counts (e.g. 0.1 for a quick run)");
  run.add_option("--out", f->out, "output directory (default mural-run-NAME)")->type_name("DIR");
  run.add_flag("--skip-start-check", f->skip_start_check,
               "run even when the spec's start cannot satisfy the plan's first step (see "
               "mural spec check)");
  run.add_option("--soccer-server", f->soccer_server,
                 "run each trial over UDP on a Soccer Server started for it from this command "
                 "line, as mural trial --soccer-server does (default: in-process)")
      ->type_name("CMD");
  flags::OnRun(run, [f] { return Run(*f); });
}

}  // namespace mural::cli
