#include "cli/sim_commands.h"

#include <cstdlib>
#include <iostream>

#include "base/stop_signal.h"
#include "cli/json.h"
#include "sim/trace.h"
#include "sim/udp_server.h"

namespace mural::cli {
namespace {

int Trace(const Args& args) {
  absl::StatusOr<sim::TraceReport> report = sim::ReplayTraceFile(args.positional[0]);
  if (!report.ok()) {
    std::cerr << report.status().message() << "\n";
    return ExitCodeFor(report.status());
  }
  if (args.Has("--json")) {
    Json scenarios = Json::Array();
    for (const sim::ScenarioResult& s : report->scenarios) {
      Json one = Json::Object();
      one.Add("name", Json::String(s.name))
          .Add("ok", Json::Bool(s.ok))
          .Add("cycles", Json::Number(s.cycles))
          .Add("looks", Json::Number(s.looks))
          .Add("sense_bodies", Json::Number(s.sense_bodies))
          .Add("sees", Json::Number(s.sees));
      if (!s.ok) one.Add("first_difference", Json::String(s.first_difference));
      scenarios.Push(std::move(one));
    }
    Json root = Json::Object();
    root.Add("ok", Json::Bool(report->ok()))
        .Add("visual_phase", Json::String(report->visual_phase))
        .Add("scenarios", std::move(scenarios));
    std::cout << root.Dump() << "\n";
  } else {
    int passed = 0;
    for (const sim::ScenarioResult& s : report->scenarios) {
      std::cout << s.name << ": " << (s.ok ? "match" : "DIFFERS") << " (" << s.cycles << " cycles; "
                << s.looks << " looks, " << s.sense_bodies << " sense_body, " << s.sees
                << " see compared)\n";
      if (!s.ok) std::cout << "  first difference: " << s.first_difference << "\n";
      passed += s.ok ? 1 : 0;
    }
    std::cout << "visual phase: " << report->visual_phase << "\n"
              << passed << " of " << report->scenarios.size() << " scenarios match\n";
  }
  return report->ok() ? kExitOk : kExitFailure;
}

bool ParseInt(const std::string& text, int64_t* out) {
  char* end = nullptr;
  *out = std::strtoll(text.c_str(), &end, 10);
  return !text.empty() && end && *end == '\0';
}

int Serve(const Args& args) {
  sim::ServerOptions options;
  if (args.Has("--bind")) options.bind = args.Get("--bind");
  int64_t n = 0;
  if (args.Has("--port")) {
    if (!ParseInt(args.Get("--port"), &n) || n < 0 || n > 65533) {
      std::cerr << "mural sim serve: --port must be 0..65533\n";
      return kExitUsage;
    }
    options.port = static_cast<int>(n);
  }
  if (args.Has("--seed")) {
    if (!ParseInt(args.Get("--seed"), &n) || n < 0) {
      std::cerr << "mural sim serve: --seed must be a non-negative integer\n";
      return kExitUsage;
    }
    options.seed = static_cast<uint64_t>(n);
  }
  options.synch = args.Has("--synch");
  options.log_path = args.Get("--log");
  if (args.Has("--config")) {
    if (absl::Status s = options.params.LoadConfig(args.Get("--config")); !s.ok()) {
      std::cerr << s.message() << "\n";
      return kExitUsage;
    }
  }
  absl::StatusOr<std::unique_ptr<sim::UdpServer>> server = sim::UdpServer::Start(options);
  if (!server.ok()) {
    std::cerr << "mural sim serve: " << server.status().message() << "\n";
    return kExitFailure;
  }
  InstallStopSignals();
  std::cout << "mural sim serve: players " << options.bind << ":" << (*server)->player_port()
            << " trainer " << (*server)->trainer_port() << " coach " << (*server)->coach_port()
            << (options.synch ? " (synch mode)" : " (real time)") << std::endl;
  absl::Status s = (*server)->Run(&StopFlag());
  std::cout << "mural sim serve: stopped after " << (*server)->cycles() << " cycles" << std::endl;
  if (!s.ok()) {
    std::cerr << "mural sim serve: " << s.message() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

Command SimCommand() {
  Command sim{.name = "sim", .summary = "The soccer simulator: trace replay and UDP server."};
  sim.subcommands.push_back(
      Command{.name = "trace",
              .summary = "Replay a trace recorded from the real Soccer Server and compare every "
                         "look, sense_body and see; exit 0 only when all match.",
              .usage = "FILE",
              .flags = {{.name = "--json", .help = "print the report as JSON"}},
              .min_positional = 1,
              .max_positional = 1,
              .run = Trace});
  sim.subcommands.push_back(Command{
      .name = "serve",
      .summary = "Run the simulator as a UDP server speaking the Soccer Server protocol "
                 "(players on PORT, trainer PORT+1, online coach PORT+2).",
      .flags = {{.name = "--bind",
                 .takes_value = true,
                 .help = "IPv4 address to listen on (default 127.0.0.1)"},
                {.name = "--port",
                 .takes_value = true,
                 .help = "player port (default 6000); 0 picks three consecutive free ports"},
                {.name = "--synch", .help = "synch mode: step when every client said (done)"},
                {.name = "--log", .takes_value = true, .help = "write an rcg game log here"},
                {.name = "--seed", .takes_value = true, .help = "random seed (default 1)"},
                {.name = "--config",
                 .takes_value = true,
                 .help = "server.conf-style parameter overrides"}},
      .max_positional = 0,
      .run = Serve});
  return sim;
}

}  // namespace mural::cli
