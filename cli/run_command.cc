#include "cli/run_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "experiment/driver.h"
#include "experiment/limits.h"
#include "experiment/report.h"
#include "experiment/spec.h"
#include "plans/printer.h"
#include "worker/pool_executor.h"

namespace mural::cli {
namespace {

// Progress on stderr: a redrawn bar per phase on a terminal, a plain line every 10% (and at
// the end) otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter() : tty_(isatty(STDERR_FILENO) == 1) {}

  void Update(experiment::Phase phase, int done, int total) {
    const auto now = std::chrono::steady_clock::now();
    auto [it, fresh] = phases_.try_emplace(phase);
    State& st = it->second;
    if (fresh) st.start = now;
    const double secs = std::chrono::duration<double>(now - st.start).count();
    const double rate = secs > 0 ? done / secs : 0;
    const double eta = rate > 0 ? (total - done) / rate : 0;
    const int decile = total > 0 ? 10 * done / total : 10;
    if (decile == st.decile && done != total) return;  // a line per tenth, and the end
    st.decile = decile;
    if (tty_) {
      constexpr int kWidth = 30;
      const int filled = total > 0 ? kWidth * done / total : kWidth;
      std::cerr << absl::StrFormat("\r\033[K%-9s [%s%s] %d/%d  %.0f trials/s  ETA %.0fs",
                                   experiment::PhaseName(phase), std::string(filled, '#'),
                                   std::string(kWidth - filled, '.'), done, total, rate, eta);
      if (done == total) std::cerr << "\n";
    } else {
      std::cerr << absl::StrFormat("%s: %d/%d trials, %.0f trials/s, ETA %.0fs\n",
                                   experiment::PhaseName(phase), done, total, rate, eta);
    }
  }

 private:
  struct State {
    std::chrono::steady_clock::time_point start;
    int decile = -1;
  };
  bool tty_;
  std::map<experiment::Phase, State> phases_;
};

struct RunFlags {
  std::string spec;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double scale = 1.0;
  std::optional<std::string> out;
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
  const std::string out = f.out.value_or("mural-run-" + e->spec.name());
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::cerr << "mural run: cannot create " << out << ": " << ec.message() << "\n";
    return kExitFailure;
  }

  worker::PoolExecutor pool(*e, threads);
  ProgressPrinter progress;
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<experiment::ExperimentRun> run = experiment::RunExperiment(
      *e, pool, [&](experiment::Phase p, int done, int total) { progress.Update(p, done, total); });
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
  for (const auto& [phase, by_count] : run->results) {
    for (const auto& [k, results] : by_count) trials += static_cast<int>(results.size());
  }
  std::cerr << absl::StrFormat(
      "mural run: %d trials in %.1f s (%.0f trials/s, %d threads); "
      "wrote %s/{merged.mpl,rl-*.mpl,report.json,report.md,curves.svg}\n",
      trials, secs, trials / std::max(secs, 1e-9), threads, out);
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
  flags::OnRun(run, [f] { return Run(*f); });
}

}  // namespace mural::cli
