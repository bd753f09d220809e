#include "cli/trial_command.h"

#include <charconv>
#include <cstdlib>
#include <iostream>

#include "arena/field.h"
#include "cli/json.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "worker/trial.h"

namespace mural::cli {
namespace {

int Trial(const Args& args) {
  if (!args.Has("--spec")) {
    std::cerr << "mural trial: --spec FILE is required (see 'mural trial --help')\n";
    return kExitUsage;
  }
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(args.Get("--spec"));
  if (!e.ok()) {
    std::cerr << e.status().message() << "\n";
    return ExitCodeFor(e.status());
  }
  const std::string mode_name = args.Has("--mode") ? args.Get("--mode") : "train";
  const std::optional<experiment::Phase> phase = experiment::ParsePhaseName(mode_name);
  if (!phase) {
    std::cerr << "mural trial: --mode is train, retrieval, rl or search\n";
    return kExitUsage;
  }
  const agent::Mode mode = *worker::ModeFor(*phase);
  auto number = [&](const char* flag, long lo, long hi, long fallback, long* out) {
    if (!args.Has(flag)) {
      *out = fallback;
      return true;
    }
    // from_chars: the whole value, digits only ("" and "3x" are refused, as strtol did not).
    const std::string text = args.Get(flag);
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
    return ec == std::errc() && end == text.data() + text.size() && *out >= lo && *out <= hi;
  };
  long opponents = 0, index = 0;
  if (!number("--opponents", 0, 5, 1, &opponents) || !number("--index", 0, 1 << 30, 0, &index)) {
    std::cerr << "mural trial: --opponents is 0..5 and --index a non-negative integer\n";
    return kExitUsage;
  }
  plans::Plan plan = e->plan;
  if (args.Has("--plan")) {
    absl::StatusOr<plans::Plan> p = plans::ParsePlanFile(args.Get("--plan"));
    if (!p.ok()) {
      std::cerr << p.status().message() << "\n";
      return kExitFailure;
    }
    plan = *std::move(p);
  }
  const experiment::ScenarioSet set = mode == agent::Mode::kTraining
                                          ? experiment::ScenarioSet::kTraining
                                          : experiment::ScenarioSet::kTest;
  const experiment::Scenario scenario =
      experiment::MakeScenario(e->spec, set, static_cast<int>(opponents), static_cast<int>(index));
  worker::TrialResult r;
  if (args.Has("--server")) {
    std::string host;
    int port = 0;
    if (!ParseServerAddress(args.Get("--server"), &host, &port)) {
      std::cerr << "mural trial: --server wants HOST:PORT (the player port)\n";
      return kExitUsage;
    }
    if (args.Has("--log")) {
      std::cerr << "mural trial: --log needs the in-process simulator (the server keeps its own)\n";
      return kExitUsage;
    }
    absl::StatusOr<std::unique_ptr<arena::Field>> field = arena::UdpField(host, port);
    absl::StatusOr<worker::TrialResult> remote =
        field.ok() ? worker::RunTrialOn(**field, *e, plan, mode, scenario) : field.status();
    if (!remote.ok()) {
      std::cerr << "mural trial: " << remote.status().message() << "\n";
      return kExitFailure;
    }
    r = *std::move(remote);
  } else {
    absl::StatusOr<worker::TrialResult> local =
        worker::RunTrial(*e, plan, mode, scenario, args.Get("--log"));
    if (!local.ok()) {
      std::cerr << "mural trial: " << local.status().message() << "\n";
      return kExitFailure;
    }
    r = *std::move(local);
  }
  // Only a fully successful training trial contributes its cases (§3.4.2); otherwise no
  // file is written, so a shell loop can merge whatever files exist.
  if (args.Has("--cases-out") && mode == agent::Mode::kTraining && r.success) {
    const plans::Plan learned = worker::PlanWithCases(plan, worker::RetainedCases(r));
    if (absl::Status s = WriteFileAtomically(args.Get("--cases-out"), plans::PrintPlan(learned));
        !s.ok()) {
      std::cerr << "mural trial: " << s.message() << "\n";
      return kExitFailure;
    }
  }
  if (args.Has("--json")) {
    Json agents = Json::Array();
    for (const worker::AgentResult& a : r.agents) {
      Json steps = Json::Array();
      for (const experiment::StepOutcome& o : a.steps) {
        Json step = Json::Object();
        step.Add("step", Json::Number(o.step)).Add("success", Json::Bool(o.success));
        if (o.used_case) step.Add("used_case", Json::Number(static_cast<double>(*o.used_case)));
        steps.Push(std::move(step));
      }
      Json cases = Json::Array();
      for (const plans::Case& c : a.cases) {
        std::string text;
        for (const plans::Action& action : c.action_sequence) {
          text += "(" + action.name;
          for (const plans::Arg& arg : action.args) {
            text += " " + (arg.is_number() ? plans::FormatNumber(arg.number) : arg.symbol);
          }
          text += ")";
        }
        Json one = Json::Object();
        one.Add("step", Json::Number(c.step))
            .Add("rotation", Json::Number(c.rotation))
            .Add("opponents", Json::Number(static_cast<double>(c.opponent_constellation.size())))
            .Add("actions", Json::String(text));
        cases.Push(std::move(one));
      }
      Json agent = Json::Object();
      agent.Add("role", Json::String(a.role))
          .Add("success", Json::Bool(a.success))
          .Add("steps", std::move(steps))
          .Add("cases", std::move(cases));
      agents.Push(std::move(agent));
    }
    Json root = Json::Object();
    root.Add("success", Json::Bool(r.success))
        .Add("mode", Json::String(experiment::PhaseName(*phase)))
        .Add("cycles", Json::Number(r.cycles))
        .Add("agents", std::move(agents));
    std::cout << root.Dump() << "\n";
  } else {
    std::cout << "trial " << e->spec.name() << " " << experiment::PhaseName(*phase) << ", "
              << opponents << " opponents, index " << index << ": "
              << (r.success ? "success" : "failure") << " in " << r.cycles << " cycles\n";
    for (const worker::AgentResult& a : r.agents) {
      std::cout << "  role " << (a.role.empty() ? "-" : a.role) << ": "
                << (a.success ? "succeeded" : "failed") << ", " << a.cases.size()
                << " cases retained\n";
    }
  }
  return kExitOk;
}

}  // namespace

Command TrialCommand() {
  return Command{
      .name = "trial",
      .summary = "Run one plan trial (train, retrieval, rl or search), in-process or on a server.",
      .flags = {{.name = "--spec", .takes_value = true, .help = "experiment spec (required)"},
                {.name = "--mode", .takes_value = true, .help = "train | retrieval | rl | search"},
                {.name = "--opponents", .takes_value = true, .help = "0..5 (default 1)"},
                {.name = "--index", .takes_value = true, .help = "scenario index (default 0)"},
                {.name = "--plan",
                 .takes_value = true,
                 .help = "plan with cases for retrieval/rl (default: the spec's plan)"},
                {.name = "--log", .takes_value = true, .help = "write an rcg game log"},
                {.name = "--server",
                 .takes_value = true,
                 .help = "HOST:PORT: play over UDP on a Soccer Server in synch mode"},
                {.name = "--cases-out",
                 .takes_value = true,
                 .help = "train: if the trial succeeds, write the plan with its cases here"},
                {.name = "--json", .help = "print the result as JSON"}},
      .max_positional = 0,
      .run = Trial};
}

}  // namespace mural::cli
