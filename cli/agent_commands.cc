#include "cli/agent_commands.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "agent/connection.h"
#include "agent/learning/plan_agent.h"
#include "agent/skills/agenda.h"
#include "agent/skills/guard_goal.h"
#include "agent/skills/stand.h"
#include "agent/skills/watch_ball.h"
#include "agent/trainer.h"
#include "agent/world/world_model.h"
#include "plans/parser.h"
#include "plans/printer.h"
#include "sim/protocol/codec.h"
#include "worker/trial.h"

namespace mural::cli {
namespace {

struct AgentFlags {
  std::string host = "127.0.0.1";
  int port = 6000;
  std::string team;
  bool goalie = false;
  std::optional<int64_t> cycles;  // of play; unbounded when not given
  std::string behaviour = "watch";
  std::optional<std::string> plan;
  std::string role;
  experiment::Phase mode = experiment::Phase::PHASE_TRAIN;
  uint64_t seed = 1;
  std::optional<std::string> cases_out;
};

std::unique_ptr<agent::Skill> DefaultAction(const std::string& behaviour) {
  if (behaviour == "stand") return std::make_unique<agent::Stand>();
  if (behaviour == "guard")
    return std::make_unique<agent::GuardGoal>(agent::Vec2(-52.5, 0), 1 << 30);
  return std::make_unique<agent::WatchBall>();
}

// With --plan: the plan and the PlanAgent's options for --role, --mode and --seed.
// kExitOk, or the exit code for a plan that does not parse or has no such role.
int LoadPlan(const AgentFlags& f, std::optional<plans::Plan>& plan,
             agent::PlanAgent::Options& options) {
  absl::StatusOr<plans::Plan> p = plans::ParsePlanFile(*f.plan);
  if (!p.ok()) {
    std::cerr << p.status().message() << "\n";
    return kExitFailure;
  }
  plan = *std::move(p);
  options.role = f.role;
  bool known = false;
  if (!plan->steps.empty()) {
    for (const plans::RolePerspective& r : plan->steps.front().precondition.roles) {
      known |= r.role == options.role;
    }
  }
  if (!known) {
    std::cerr << "mural agent: plan " << plan->name << " has no role " << options.role
              << " in its first step\n";
    return kExitUsage;
  }
  options.mode = *worker::ModeFor(f.mode);
  options.seed = f.seed;
  return kExitOk;
}

int Agent(const AgentFlags& f) {
  const std::string& team = f.team;
  const int64_t cycles = f.cycles.value_or(-1);
  std::unique_ptr<agent::Skill> default_action = DefaultAction(f.behaviour);
  // With a plan the player carries out its role in it (PlanAgent); without one it runs the
  // default action forever.
  std::optional<plans::Plan> plan;
  agent::PlanAgent::Options plan_options;
  if (f.plan) {
    if (const int code = LoadPlan(f, plan, plan_options); code != kExitOk) return code;
  }
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> conn =
      agent::ConnectUdp(f.host, f.port, team, f.goalie, 15);
  if (!conn.ok()) {
    std::cerr << "mural agent: " << conn.status().message() << "\n";
    return kExitFailure;
  }
  const protocol::InitReply& init = (*conn)->init();
  std::cout << "mural agent: connected as " << team << " "
            << (init.side == protocol::Side::kLeft ? "l" : "r") << " " << init.unum << std::endl;
  agent::WorldModel::Options options;
  options.team = team;
  agent::WorldModel wm(options);
  wm.Update(init);
  agent::Agenda agenda(std::move(default_action));
  std::unique_ptr<agent::PlanAgent> plan_agent;
  if (plan) plan_agent = std::make_unique<agent::PlanAgent>(*plan, plan_options);
  int64_t played = 0;  // cycles of play: before kick-off the clock stands
  while ((cycles < 0 || played < cycles) && !(plan_agent && plan_agent->finished())) {
    absl::StatusOr<std::vector<protocol::ServerMessage>> messages = (*conn)->Receive();
    if (!messages.ok()) {
      std::cout << "mural agent: " << messages.status().message() << "; stopping" << std::endl;
      break;
    }
    for (const protocol::ServerMessage& m : *messages) wm.Update(m);
    if (wm.play_mode() != "before_kick_off") ++played;
    std::vector<protocol::PlayerCommand> commands =
        plan_agent ? plan_agent->Step(wm) : agenda.Step(wm);
    wm.NoteSent(commands);
    if (absl::Status s = (*conn)->Send(commands); !s.ok()) {
      std::cerr << "mural agent: " << s.message() << "\n";
      return kExitFailure;
    }
  }
  std::cout << absl::StrFormat("mural agent: %d cycles; believes it is at (%.2f, %.2f)", played,
                               wm.self().pos.x(), wm.self().pos.y())
            << std::endl;
  if (plan_agent) {
    std::string steps;
    for (const agent::StepOutcome& o : plan_agent->outcomes()) {
      steps += absl::StrFormat(" %d:%s", o.step, o.success ? "ok" : "failed");
    }
    std::cout << absl::StrFormat("mural agent: plan %s role %s: %s; steps%s; %d cases retained",
                                 plan->name, plan_options.role,
                                 !plan_agent->finished()   ? "unfinished"
                                 : plan_agent->succeeded() ? "succeeded"
                                                           : "failed",
                                 steps.empty() ? " none" : steps, plan_agent->retained().size())
              << std::endl;
    if (!plan_agent->succeeded()) return kExitFailure;
    // Only a fully successful trial keeps its cases (§3.4.2): the plan with this role's
    // retained cases, ready for `mural plan merge` with the other roles' files.
    if (f.cases_out) {
      const plans::Plan learned = worker::PlanWithCases(*plan, plan_agent->retained());
      if (absl::Status s = WriteFileAtomically(*f.cases_out, plans::PrintPlan(learned)); !s.ok()) {
        std::cerr << "mural agent: " << s.message() << "\n";
        return kExitFailure;
      }
    }
  }
  return kExitOk;
}

struct TrainerFlags {
  std::string host = "127.0.0.1";
  int port = 6001;
  std::vector<std::string> commands;
};

int Trainer(const TrainerFlags& f) {
  const std::string& host = f.host;
  const int port = f.port;
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> t =
      agent::TrainerClient::Connect(host, port);
  if (!t.ok()) {
    std::cerr << "mural trainer: " << t.status().message() << "\n";
    return kExitFailure;
  }
  for (const std::string& command : f.commands) {
    absl::StatusOr<protocol::ServerMessage> reply = (*t)->Send(command);
    if (!reply.ok()) {
      std::cerr << "mural trainer: " << command << ": " << reply.status().message() << "\n";
      return kExitFailure;
    }
    std::cout << protocol::FormatServerMessage(*reply, 15) << "\n";
  }
  return kExitOk;
}

}  // namespace

void AddAgentCommand(CLI::App& root) {
  auto f = std::make_shared<AgentFlags>();
  CLI::App& agent = *root.add_subcommand(
      "agent", "Run one player over UDP against a Soccer Server (ours or the real one).");
  agent.add_option("--host", f->host, "server address")->capture_default_str();
  flags::AddInteger(agent, "--port", f->port, "player port", true)->check(flags::InRange(1, 65535));
  agent.add_option("--team", f->team, "team name")->required();
  agent.add_flag("--goalie", f->goalie, "connect as the goalie");
  flags::AddInteger(agent, "--cycles", f->cycles,
                    "stop after N cycles of play (not counting those before kick-off)")
      ->check(flags::AtLeast<int64_t>(1));
  agent
      .add_option("--behaviour", f->behaviour,
                  "default action: watch (intercept an approaching ball), stand, guard")
      ->check(CLI::IsMember({"watch", "stand", "guard"}))
      ->capture_default_str();
  CLI::Option* plan =
      agent.add_option("--plan", f->plan, "carry out this plan (with --role)")->type_name("FILE");
  CLI::Option* role = agent.add_option("--role", f->role, "the plan role to play (with --plan)");
  plan->needs(role);
  role->needs(plan);
  AddModeFlag(agent, f->mode, "with --plan: how cases are learnt or used");
  flags::AddInteger(agent, "--seed", f->seed, "with --plan: case selection seed", true);
  agent
      .add_option("--cases-out", f->cases_out,
                  "with --plan: on success write the plan with the retained cases here")
      ->type_name("FILE");
  flags::OnRun(agent, [f] { return Agent(*f); });
}

void AddTrainerCommand(CLI::App& root) {
  auto f = std::make_shared<TrainerFlags>();
  CLI::App& trainer = *root.add_subcommand(
      "trainer",
      "Send trainer (offline coach) commands, e.g. \"(move (ball) 0 0)\" \"(look)\", and print "
      "the replies.");
  trainer.add_option("--host", f->host, "server address")->capture_default_str();
  flags::AddInteger(trainer, "--port", f->port, "trainer port", true)
      ->check(flags::InRange(1, 65535));
  trainer.add_option("COMMAND", f->commands, "trainer commands, one per argument")->required();
  flags::OnRun(trainer, [f] { return Trainer(*f); });
}

}  // namespace mural::cli
