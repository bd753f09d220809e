#include "cli/bench_commands.h"

#include <iostream>
#include <memory>
#include <optional>

#include "absl/strings/str_format.h"
#include "arena/realtime_bench.h"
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

struct RealTimeFlags {
  bool json = false;
  int players = 12;
  int cycles = 300;
  bool one_thread = false;
  uint64_t seed = 1;
  std::optional<ServerAddress> server;
};

int RealTime(const RealTimeFlags& flags) {
  arena::RealTimeBenchOptions o;
  o.players = flags.players;
  o.cycles = flags.cycles;
  o.one_thread = flags.one_thread;
  o.seed = flags.seed;
  std::string where = absl::StrFormat("our real-time server (seed %d)", flags.seed);
  if (flags.server) {
    o.host = flags.server->host;
    o.port = flags.server->port;
    where = flags.server->text;
  }
  absl::StatusOr<arena::RealTimeFigures> figures = arena::RunRealTimeBench(o);
  if (!figures.ok()) {
    std::cerr << "mural bench realtime: " << figures.status().message() << "\n";
    return kExitFailure;
  }
  const arena::RealTimeFigures& f = *figures;
  int64_t read = 0;
  for (int64_t c : f.cycles) read += c;
  if (flags.json) {
    Json missed = Json::Array();
    for (int64_t m : f.missed) missed.Push(Json::Number(static_cast<double>(m)));
    Json root = Json::Object();
    root.Add("missed_per_player_per_1000", Json::Number(f.missed_per_player_per_1000))
        .Add("missed_max", Json::Number(static_cast<double>(f.missed_max)))
        .Add("missed", std::move(missed))
        .Add("cycles_read", Json::Number(static_cast<double>(read)))
        .Add("seconds", Json::Number(f.seconds));
    std::cout << root.Dump() << "\n";
    return kExitOk;
  }
  std::cout << absl::StrFormat(
      "real-time bench: %d players, %d cycles each, %s, on %s\n", flags.players, flags.cycles,
      flags.one_thread ? "all from one thread" : "a thread per player", where);
  std::cout << absl::StrFormat("  %-38s %10.3f\n", "missed cycles per player per 1000",
                               f.missed_per_player_per_1000);
  std::cout << absl::StrFormat("  %-38s %10d\n", "missed cycles, most by one player", f.missed_max);
  std::cout << absl::StrFormat("  %-38s %10d\n", "cycles read, all players", read);
  std::cout << absl::StrFormat("  %-38s %10.1f\n", "seconds of play", f.seconds);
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

  auto r = std::make_shared<RealTimeFlags>();
  CLI::App& realtime = *bench.add_subcommand(
      "realtime",
      "Cycles missed by players on a real-time server (each synchronized with its visual "
      "clock, following the ball).");
  realtime.add_flag("--json", r->json, "print one JSON object");
  flags::AddInteger(realtime, "--players", r->players, "players, alternately on two teams", true)
      ->check(flags::InRange(1, 22));
  flags::AddInteger(realtime, "--cycles", r->cycles, "cycles each player reads", true)
      ->check(flags::InRange(1, 100000));
  realtime.add_flag("--one-thread", r->one_thread,
                    "serve the players one after another from one thread (for comparison)");
  flags::AddInteger(realtime, "--seed", r->seed, "our server's seed", true);
  AddServerFlag(realtime, r->server,
                "a running real-time Soccer Server (players on PORT, trainer on PORT+1) instead "
                "of ours started in this process")
      ->excludes("--seed");
  flags::OnRun(realtime, [r] { return RealTime(*r); });
  flags::Group(bench);
}

}  // namespace mural::cli
