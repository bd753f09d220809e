#include "cli/sim_commands.h"

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/json.h"
#include "base/log.h"
#include "base/stop_signal.h"
#include "sim/trace.h"
#include "sim/udp_server.h"

namespace mural::cli {
namespace {

struct TraceFlags {
  std::vector<std::string> files;
  bool json = false;
};

int Trace(const TraceFlags& f) {
  absl::StatusOr<sim::TraceReport> report = sim::ReplayTraceFiles(f.files);
  if (!report.ok()) {
    std::cerr << report.status().message() << "\n";
    return ExitCodeFor(report.status());
  }
  if (f.json) {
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

// sim::ServerOptions as the flags fill it; config is loaded once they are read.
struct ServeFlags {
  sim::ServerOptions options;
  std::optional<std::string> config;
  spdlog::level::level_enum log_level = spdlog::level::info;
};

int Serve(ServeFlags& f) {
  log::Init("mural sim serve", f.log_level);
  sim::ServerOptions& options = f.options;
  if (f.config) {
    if (absl::Status s = options.params.LoadConfig(*f.config); !s.ok()) {
      spdlog::error("{}", s.message());
      return kExitUsage;
    }
  }
  absl::StatusOr<std::unique_ptr<sim::UdpServer>> server = sim::UdpServer::Start(options);
  if (!server.ok()) {
    spdlog::error("{}", server.status().message());
    return kExitFailure;
  }
  spdlog::debug("seed {}, {}{}{}", options.seed, options.synch ? "synch mode" : "real time",
                f.config ? ", parameters from " + *f.config : "",
                options.log_path.empty() ? "" : ", game log " + options.log_path);
  InstallStopSignals();
  // The ready line (tests and scripts read the ports from it): stdout, whatever the level.
  std::cout << "mural sim serve: players " << options.bind << ":" << (*server)->player_port()
            << " trainer " << (*server)->trainer_port() << " coach " << (*server)->coach_port()
            << (options.synch ? " (synch mode)" : " (real time)") << std::endl;
  absl::Status s = (*server)->Run(&StopFlag());
  std::cout << "mural sim serve: stopped after " << (*server)->cycles() << " cycles" << std::endl;
  if (!s.ok()) {
    spdlog::error("{}", s.message());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void AddSimCommand(CLI::App& root) {
  CLI::App& sim = *root.add_subcommand("sim", "The soccer simulator: trace replay and UDP server.");
  auto t = std::make_shared<TraceFlags>();
  CLI::App& trace = *sim.add_subcommand(
      "trace",
      "Replay traces recorded from the real Soccer Server and compare every look, sense_body "
      "and see; exit 0 only when all match. Several files are excerpts of one server session, "
      "replayed in the order of their times.");
  trace.add_flag("--json", t->json, "print the report as JSON");
  trace.add_option("FILE", t->files, "the trace files")->required();
  flags::OnRun(trace, [t] { return Trace(*t); });

  auto s = std::make_shared<ServeFlags>();
  sim::ServerOptions& o = s->options;
  CLI::App& serve = *sim.add_subcommand(
      "serve",
      "Run the simulator as a UDP server speaking the Soccer Server protocol (players on PORT, "
      "trainer PORT+1, online coach PORT+2).");
  serve.add_option("--bind", o.bind, "IPv4 address to listen on")
      ->capture_default_str()
      ->type_name("ADDR");
  flags::AddInteger(serve, "--port", o.port, "player port; 0 picks three consecutive free ports",
                    true)
      ->check(flags::InRange(0, 65533));
  serve.add_flag("--synch", o.synch, "synch mode: step when every client said (done)");
  serve.add_option("--log", o.log_path, "write an rcg game log here")->type_name("FILE");
  flags::AddInteger(serve, "--seed", o.seed, "random seed", true);
  serve.add_option("--config", s->config, "server.conf-style parameter overrides")
      ->type_name("FILE");
  log::AddLevelFlag(serve, s->log_level);
  flags::OnRun(serve, [s] { return Serve(*s); });
  flags::Group(sim);
}

}  // namespace mural::cli
