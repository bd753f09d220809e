#include "cli/trial_command.h"

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arena/field.h"
#include "base/json.h"
#include "base/status_macros.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "worker/trial.h"

namespace mural::cli {
namespace {

struct TrialFlags {
  std::string spec;
  experiment::Phase mode = experiment::Phase::PHASE_TRAIN;
  int opponents = 1;
  int index = 0;
  std::optional<std::string> plan;
  std::string log;  // none when empty
  std::optional<ServerAddress> server;
  std::optional<std::string> soccer_server;  // a command line started for the trial
  std::optional<std::string> cases_out;
  bool json = false;
};

// The spec's role of the i-th team agent (the results come in the spec's team order).
std::string SpecRole(const mural::v1::ExperimentSpec& spec, size_t i) {
  return i < static_cast<size_t>(spec.team_size()) ? spec.team(static_cast<int>(i)).role() : "";
}

// The result as one JSON object: each spec role's bound role, steps, used and retained
// cases, and for a failure the step and reason.
void PrintJson(const mural::v1::ExperimentSpec& spec, const experiment::Scenario& scenario,
               const worker::TrialResult& r, experiment::Phase phase) {
  Json agents = Json::Array();
  for (size_t i = 0; i < r.agents.size(); ++i) {
    const worker::AgentResult& a = r.agents[i];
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
        plans::AppendArgs(action.args, &text);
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
    agent.Add("spec_role", Json::String(SpecRole(spec, i)))
        .Add("role", Json::String(a.role))
        .Add("success", Json::Bool(a.success));
    if (!a.success) {
      agent.Add("failed_step", Json::Number(a.failed_step))
          .Add("reason", Json::String(experiment::ReasonKey(a.failure)));
    }
    agent.Add("steps", std::move(steps)).Add("cases", std::move(cases));
    agents.Push(std::move(agent));
  }
  Json root = Json::Object();
  root.Add("success", Json::Bool(r.success))
      .Add("mode", Json::String(experiment::PhaseName(phase)))
      .Add("cycles", Json::Number(r.cycles))
      .Add("missed_cycles", Json::Number(r.missed_cycles))
      // The in-process world's seed: `mural sim serve --synch --seed` with it plays the
      // same noise over UDP.
      .Add("scenario_seed", Json::String(std::to_string(scenario.seed)))
      .Add("agents", std::move(agents));
  std::cout << root.Dump() << "\n";
}

int Trial(const TrialFlags& f) {
  absl::StatusOr<experiment::Experiment> e = experiment::LoadExperiment(f.spec);
  if (!e.ok()) {
    std::cerr << e.status().message() << "\n";
    return ExitCodeFor(e.status());
  }
  const experiment::Phase phase = f.mode;
  const agent::Mode mode = *worker::ModeFor(phase);
  const int opponents = f.opponents, index = f.index;
  plans::Plan plan = e->plan;
  if (f.plan) {
    absl::StatusOr<plans::Plan> p = plans::ParsePlanFile(*f.plan);
    if (!p.ok()) {
      std::cerr << p.status().message() << "\n";
      return kExitFailure;
    }
    plan = *std::move(p);
  }
  const experiment::ScenarioSet set = mode == agent::Mode::kTraining
                                          ? experiment::ScenarioSet::kTraining
                                          : experiment::ScenarioSet::kTest;
  const experiment::Scenario scenario = experiment::MakeScenario(e->spec, set, opponents, index);
  worker::TrialResult r;
  if (f.server || f.soccer_server) {
    auto on_server = [&]() -> absl::StatusOr<worker::TrialResult> {
      if (f.soccer_server) {  // a server started for this trial, seeded with its scenario's
        const std::vector<const plans::Plan*> plans(scenario.team.size(), &plan);
        return worker::RunTrialOnSoccerServer(*f.soccer_server, e->spec, plans, mode, scenario);
      }
      MURAL_ASSIGN_OR_RETURN(std::unique_ptr<arena::Field> field,
                             arena::UdpField(f.server->host, f.server->port));
      return worker::RunTrialOn(*field, e->spec, plan, mode, scenario);
    };
    absl::StatusOr<worker::TrialResult> remote = on_server();
    if (!remote.ok()) {
      std::cerr << "mural trial: " << remote.status().message() << "\n";
      return kExitFailure;
    }
    r = *std::move(remote);
  } else {
    absl::StatusOr<worker::TrialResult> local =
        worker::RunTrial(e->spec, plan, mode, scenario, f.log);
    if (!local.ok()) {
      std::cerr << "mural trial: " << local.status().message() << "\n";
      return kExitFailure;
    }
    r = *std::move(local);
  }
  // Only a fully successful training trial contributes its cases (§3.4.2); otherwise no
  // file is written, so a shell loop can merge whatever files exist.
  if (f.cases_out && mode == agent::Mode::kTraining && r.success) {
    const plans::Plan learned = worker::PlanWithCases(plan, worker::RetainedCases(r));
    if (absl::Status s = WriteFileAtomically(*f.cases_out, plans::PrintPlan(learned)); !s.ok()) {
      std::cerr << "mural trial: " << s.message() << "\n";
      return kExitFailure;
    }
  }
  if (f.json) {
    PrintJson(e->spec, scenario, r, phase);
  } else {
    std::cout << "trial " << e->spec.name() << " " << experiment::PhaseName(phase) << ", "
              << opponents << " opponents, index " << index << ": "
              << (r.success ? "success" : "failure") << " in " << r.cycles << " cycles";
    if (f.server || f.soccer_server) std::cout << ", " << r.missed_cycles << " missed";
    std::cout << "\n";
    // Per spec role (the agents come in the spec's team order): what its player bound, how
    // it ended, and for a failure the step and why.
    for (size_t i = 0; i < r.agents.size(); ++i) {
      const worker::AgentResult& a = r.agents[i];
      const std::string spec_role = SpecRole(e->spec, i);
      std::cout << "  role " << spec_role;
      if (a.role != spec_role) std::cout << " (bound " << (a.role.empty() ? "none" : a.role) << ")";
      if (a.success) {
        std::cout << ": succeeded";
      } else {
        std::cout << ": failed at step " << a.failed_step;
        if (const std::string why = experiment::ReasonText(a.failure); !why.empty()) {
          std::cout << ": " << why;
        }
      }
      std::cout << ", " << a.cases.size() << " cases retained\n";
    }
  }
  return kExitOk;
}

}  // namespace

void AddTrialCommand(CLI::App& root) {
  auto f = std::make_shared<TrialFlags>();
  CLI::App& trial = *root.add_subcommand(
      "trial", "Run one plan trial (train, retrieval, rl or search), in-process or on a server.");
  trial.add_option("--spec", f->spec, "experiment spec")->required()->type_name("FILE");
  AddModeFlag(trial, f->mode, "train: training scenarios; the others: test scenarios");
  flags::AddInteger(trial, "--opponents", f->opponents, "opponents on the field", true)
      ->check(flags::InRange(0, 5));
  flags::AddInteger(trial, "--index", f->index, "scenario index", true)
      ->check(flags::InRange(0, 1 << 30));
  trial
      .add_option("--plan", f->plan, "plan with cases for retrieval/rl (default: the spec's plan)")
      ->type_name("FILE");
  CLI::Option* log = trial.add_option("--log", f->log, "write an rcg game log")->type_name("FILE");
  AddServerFlag(trial, f->server,
                "play over UDP on a Soccer Server (players on PORT, trainer on PORT+1), in "
                "synch mode or in real time as its server_param says; not with --log, which "
                "needs the in-process simulator")
      ->excludes(log);
  trial
      .add_option("--soccer-server", f->soccer_server,
                  "play over UDP on a Soccer Server started for the trial from this command line "
                  "(synch mode), e.g. 'mural sim serve --synch --port {port} --seed {seed}': "
                  "{port} (required) is a free player port, {trainer_port} and {coach_port} the "
                  "next two, {seed} the scenario's seed; stopped when the trial ends")
      ->type_name("CMD")
      ->excludes(log)
      ->excludes("--server");
  trial
      .add_option("--cases-out", f->cases_out,
                  "train: if the trial succeeds, write the plan with its cases here")
      ->type_name("FILE");
  trial.add_flag("--json", f->json, "print the result as JSON");
  flags::OnRun(trial, [f] { return Trial(*f); });
}

}  // namespace mural::cli
