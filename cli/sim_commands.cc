#include "cli/sim_commands.h"

#include <iostream>

#include "google/protobuf/util/json_util.h"
#include "google/protobuf/struct.pb.h"
#include "sim/trace.h"

namespace mural::cli {
namespace {

int Trace(const Args& args) {
  absl::StatusOr<sim::TraceReport> report = sim::ReplayTraceFile(args.positional[0]);
  if (!report.ok()) {
    std::cerr << report.status().message() << "\n";
    return report.status().code() == absl::StatusCode::kNotFound ? kExitUsage : kExitFailure;
  }
  if (args.Has("--json")) {
    // A Struct keeps the JSON printing in protobuf's hands.
    google::protobuf::Struct root;
    (*root.mutable_fields())["ok"].set_bool_value(report->ok());
    (*root.mutable_fields())["visual_phase"].set_string_value(report->visual_phase);
    auto* list = (*root.mutable_fields())["scenarios"].mutable_list_value();
    for (const sim::ScenarioResult& s : report->scenarios) {
      auto* fields = list->add_values()->mutable_struct_value()->mutable_fields();
      (*fields)["name"].set_string_value(s.name);
      (*fields)["ok"].set_bool_value(s.ok);
      (*fields)["cycles"].set_number_value(s.cycles);
      (*fields)["looks"].set_number_value(s.looks);
      (*fields)["sense_bodies"].set_number_value(s.sense_bodies);
      (*fields)["sees"].set_number_value(s.sees);
      if (!s.ok) (*fields)["first_difference"].set_string_value(s.first_difference);
    }
    std::string json;
    google::protobuf::util::JsonPrintOptions options;
    options.add_whitespace = true;
    if (!google::protobuf::util::MessageToJsonString(root, &json, options).ok()) return kExitFailure;
    std::cout << json;
  } else {
    int passed = 0;
    for (const sim::ScenarioResult& s : report->scenarios) {
      std::cout << s.name << ": " << (s.ok ? "match" : "DIFFERS") << " (" << s.cycles
                << " cycles; " << s.looks << " looks, " << s.sense_bodies << " sense_body, "
                << s.sees << " see compared)\n";
      if (!s.ok) std::cout << "  first difference: " << s.first_difference << "\n";
      passed += s.ok ? 1 : 0;
    }
    std::cout << "visual phase: " << report->visual_phase << "\n"
              << passed << " of " << report->scenarios.size() << " scenarios match\n";
  }
  return report->ok() ? kExitOk : kExitFailure;
}

}  // namespace

Command SimCommand() {
  Command sim{.name = "sim", .summary = "The soccer simulator: trace replay and UDP server."};
  sim.subcommands.push_back(Command{
      .name = "trace",
      .summary = "Replay a trace recorded from the real Soccer Server and compare every "
                 "look, sense_body and see; exit 0 only when all match.",
      .usage = "FILE",
      .flags = {{.name = "--json", .help = "print the report as JSON"}},
      .min_positional = 1,
      .max_positional = 1,
      .run = Trace});
  return sim;
}

}  // namespace mural::cli
