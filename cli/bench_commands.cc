#include "cli/bench_commands.h"

#include <iostream>
#include <memory>
#include <optional>

#include "absl/strings/str_format.h"
#include "arena/skill_arena.h"
#include "base/json.h"

namespace mural::cli {
namespace {

struct SkillsFlags {
  bool json = false;
  int trials = 100;
  uint64_t seed = 1;
  std::optional<ServerAddress> server;
};

int Skills(const SkillsFlags& options) {
  const int trials = options.trials;
  const uint64_t seed = options.seed;
  std::unique_ptr<arena::Field> remote;
  std::string where = "in-process";
  if (options.server) {
    absl::StatusOr<std::unique_ptr<arena::Field>> field =
        arena::UdpField(options.server->host, options.server->port);
    if (!field.ok()) {
      std::cerr << "mural bench skills: " << field.status().message() << "\n";
      return kExitFailure;
    }
    remote = *std::move(field);
    where = "over UDP against " + options.server->text;
  }
  absl::StatusOr<arena::SkillFigures> figures = arena::RunSkillBench(trials, seed, remote.get());
  if (!figures.ok()) {
    std::cerr << "mural bench skills: " << figures.status().message() << "\n";
    return kExitFailure;
  }
  const arena::SkillFigures& f = *figures;
  const std::pair<const char*, double> rows[] = {
      {"localization_error_mean_m", f.localization_error_mean_m},
      {"localization_error_p95_m", f.localization_error_p95_m},
      {"ball_velocity_error_mean", f.ball_velocity_error_mean},
      {"pass_completion_10m", f.pass_completion_10m},
      {"pass_completion_20m", f.pass_completion_20m},
      {"pass_completion_30m", f.pass_completion_30m},
      {"pass_completion_20m_one_opponent", f.pass_completion_20m_one_opponent},
      {"interception_success", f.interception_success},
      {"dribble_success", f.dribble_success},
      {"dribble_mean_cycles", f.dribble_mean_cycles},
  };
  if (options.json) {
    Json root = Json::Object();
    for (const auto& [key, value] : rows) root.Add(key, Json::Number(value));
    std::cout << root.Dump() << "\n";
    return kExitOk;
  }
  std::cout << absl::StrFormat("skill bench: %d trials per figure, seed %d, %s\n", trials, seed,
                               where);
  for (const auto& [key, value] : rows) std::cout << absl::StrFormat("  %-34s %8.3f\n", key, value);
  return kExitOk;
}

}  // namespace

void AddBenchCommand(CLI::App& root) {
  CLI::App& bench = *root.add_subcommand("bench", "End-to-end measurements.");
  auto f = std::make_shared<SkillsFlags>();
  CLI::App& skills = *bench.add_subcommand(
      "skills", "Randomized skill trials judged by the simulator's ground truth.");
  skills.add_flag("--json", f->json, "print one JSON object");
  flags::AddInteger(skills, "--trials", f->trials, "trials per figure", true)
      ->check(flags::InRange(1, 100000));
  flags::AddInteger(skills, "--seed", f->seed, "first seed", true);
  AddServerFlag(skills, f->server,
                "a Soccer Server in synch mode (players on PORT, trainer on PORT+1) instead of "
                "the in-process simulator");
  flags::OnRun(skills, [f] { return Skills(*f); });
  flags::Group(bench);
}

}  // namespace mural::cli
