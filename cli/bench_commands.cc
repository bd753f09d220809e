#include "cli/bench_commands.h"

#include <cstdlib>
#include <iostream>

#include "absl/strings/str_format.h"
#include "arena/skill_arena.h"
#include "cli/json.h"

namespace mural::cli {
namespace {

int Skills(const Args& args) {
  int trials = 100;
  if (args.Has("--trials")) {
    char* end = nullptr;
    const long n = std::strtol(args.Get("--trials").c_str(), &end, 10);
    if (!end || *end != '\0' || n < 1 || n > 100000) {
      std::cerr << "mural bench skills: --trials must be 1..100000\n";
      return kExitUsage;
    }
    trials = static_cast<int>(n);
  }
  uint64_t seed = 1;
  if (args.Has("--seed")) seed = std::strtoull(args.Get("--seed").c_str(), nullptr, 10);
  std::unique_ptr<arena::Field> remote;
  std::string where = "in-process";
  if (args.Has("--server")) {
    const std::string server = args.Get("--server");
    std::string host;
    int port = 0;
    if (!ParseServerAddress(server, &host, &port)) {
      std::cerr << "mural bench skills: --server wants HOST:PORT (the player port)\n";
      return kExitUsage;
    }
    absl::StatusOr<std::unique_ptr<arena::Field>> field = arena::UdpField(host, port);
    if (!field.ok()) {
      std::cerr << "mural bench skills: " << field.status().message() << "\n";
      return kExitFailure;
    }
    remote = *std::move(field);
    where = "over UDP against " + server;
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
  if (args.Has("--json")) {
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

Command BenchCommand() {
  Command bench{.name = "bench", .summary = "End-to-end measurements."};
  bench.subcommands.push_back(Command{
      .name = "skills",
      .summary = "Randomized skill trials judged by the simulator's ground truth.",
      .flags = {{.name = "--json", .help = "print one JSON object"},
                {.name = "--trials",
                 .takes_value = true,
                 .help = "trials per figure (default 100)"},
                {.name = "--seed", .takes_value = true, .help = "first seed (default 1)"},
                {.name = "--server",
                 .takes_value = true,
                 .help = "HOST:PORT of a Soccer Server in synch mode (players on PORT, trainer "
                         "on PORT+1) instead of the in-process simulator"}},
      .max_positional = 0,
      .run = Skills});
  return bench;
}

}  // namespace mural::cli
