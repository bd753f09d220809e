#include "cli/run_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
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

int Run(const Args& args) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(args.positional[0]);
  if (!e.ok()) {
    std::cerr << e.status().message() << "\n";
    return ExitCodeFor(e.status());
  }
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (args.Has("--threads")) {
    char* end = nullptr;
    const long n = std::strtol(args.Get("--threads").c_str(), &end, 10);
    if (!end || *end != '\0' || n < 1 || n > 256) {
      std::cerr << "mural run: --threads is 1..256\n";
      return kExitUsage;
    }
    threads = static_cast<int>(n);
  }
  double scale = 1.0;
  if (args.Has("--scale")) {
    absl::StatusOr<double> parsed = experiment::ParseScale(args.Get("--scale"));
    if (!parsed.ok()) {
      std::cerr << "mural run: " << parsed.status().message() << "\n";
      return kExitUsage;
    }
    scale = *parsed;
  }
  // The coordinator's default limits: a spec asking for billions of trials is refused here
  // as there, instead of growing without bound.
  if (absl::Status s = experiment::CheckLimits(e->spec, scale, experiment::Limits()); !s.ok()) {
    std::cerr << "mural run: " << args.positional[0] << ": " << s.message() << "\n";
    return kExitFailure;
  }
  const std::string out = args.Has("--out") ? args.Get("--out") : "mural-run-" + e->spec.name();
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
      *e, scale, pool,
      [&](experiment::Phase p, int done, int total) { progress.Update(p, done, total); });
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

Command RunCommand() {
  return Command{
      .name = "run",
      .summary = "Run a whole experiment (training, merge, retrieval, search, RL) and report it.",
      .usage = "SPEC",
      .flags = {{.name = "--threads",
                 .takes_value = true,
                 .help = "trial threads (default: the machine's cores); never changes results"},
                {.name = "--scale",
                 .takes_value = true,
                 .help = "multiply the spec's trial counts (e.g. 0.1 for a quick run)"},
                {.name = "--out",
                 .takes_value = true,
                 .help = "output directory (default mural-run-NAME)"}},
      .min_positional = 1,
      .max_positional = 1,
      .run = Run};
}

}  // namespace mural::cli
