#include "cli/agent_commands.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>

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

bool ParsePort(const std::string& text, int* port) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || !end || *end != '\0' || v < 1 || v > 65535) return false;
  *port = static_cast<int>(v);
  return true;
}

int Agent(const Args& args) {
  int port = 6000;
  if (args.Has("--port") && !ParsePort(args.Get("--port"), &port)) {
    std::cerr << "mural agent: --port must be 1..65535\n";
    return kExitUsage;
  }
  const std::string host = args.Has("--host") ? args.Get("--host") : "127.0.0.1";
  const std::string team = args.Get("--team");
  if (team.empty()) {
    std::cerr << "mural agent: --team is required (see 'mural agent --help')\n";
    return kExitUsage;
  }
  const long cycles =
      args.Has("--cycles") ? std::strtol(args.Get("--cycles").c_str(), nullptr, 10) : -1;
  const std::string behaviour = args.Has("--behaviour") ? args.Get("--behaviour") : "watch";
  std::unique_ptr<agent::Skill> default_action;
  if (behaviour == "watch") {
    default_action = std::make_unique<agent::WatchBall>();
  } else if (behaviour == "stand") {
    default_action = std::make_unique<agent::Stand>();
  } else if (behaviour == "guard") {
    default_action = std::make_unique<agent::GuardGoal>(agent::Vec2(-52.5, 0), 1 << 30);
  } else {
    std::cerr << "mural agent: --behaviour is watch, stand or guard\n";
    return kExitUsage;
  }
  // With a plan the player carries out its role in it (PlanAgent); without one it runs the
  // default action forever.
  std::optional<plans::Plan> plan;
  agent::PlanAgent::Options plan_options;
  if (args.Has("--plan") != args.Has("--role")) {
    std::cerr << "mural agent: --plan and --role go together\n";
    return kExitUsage;
  }
  if (args.Has("--plan")) {
    absl::StatusOr<plans::Plan> p = plans::ParsePlanFile(args.Get("--plan"));
    if (!p.ok()) {
      std::cerr << p.status().message() << "\n";
      return kExitFailure;
    }
    plan = *std::move(p);
    plan_options.role = args.Get("--role");
    bool known = false;
    if (!plan->steps.empty()) {
      for (const plans::RolePerspective& r : plan->steps.front().precondition.roles) {
        known |= r.role == plan_options.role;
      }
    }
    if (!known) {
      std::cerr << "mural agent: plan " << plan->name << " has no role " << plan_options.role
                << " in its first step\n";
      return kExitUsage;
    }
    const std::optional<experiment::Phase> phase =
        experiment::ParsePhaseName(args.Has("--mode") ? args.Get("--mode") : "train");
    const std::optional<agent::Mode> mode = phase ? worker::ModeFor(*phase) : std::nullopt;
    if (!mode) {
      std::cerr << "mural agent: --mode is train, retrieval, rl or search\n";
      return kExitUsage;
    }
    plan_options.mode = *mode;
    if (args.Has("--seed")) {
      char* end = nullptr;
      plan_options.seed = std::strtoull(args.Get("--seed").c_str(), &end, 10);
      if (!end || *end != '\0') {
        std::cerr << "mural agent: --seed must be a non-negative integer\n";
        return kExitUsage;
      }
    }
  }
  absl::StatusOr<std::unique_ptr<agent::ServerConnection>> conn =
      agent::ConnectUdp(host, port, team, args.Has("--goalie"), 15);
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
  long played = 0;  // cycles of play: before kick-off the clock stands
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
    if (args.Has("--cases-out")) {
      const plans::Plan learned = worker::PlanWithCases(*plan, plan_agent->retained());
      if (absl::Status s = WriteFileAtomically(args.Get("--cases-out"), plans::PrintPlan(learned));
          !s.ok()) {
        std::cerr << "mural agent: " << s.message() << "\n";
        return kExitFailure;
      }
    }
  }
  return kExitOk;
}

int Trainer(const Args& args) {
  int port = 6001;
  if (args.Has("--port") && !ParsePort(args.Get("--port"), &port)) {
    std::cerr << "mural trainer: --port must be 1..65535\n";
    return kExitUsage;
  }
  const std::string host = args.Has("--host") ? args.Get("--host") : "127.0.0.1";
  absl::StatusOr<std::unique_ptr<agent::TrainerClient>> t =
      agent::TrainerClient::Connect(host, port);
  if (!t.ok()) {
    std::cerr << "mural trainer: " << t.status().message() << "\n";
    return kExitFailure;
  }
  for (const std::string& command : args.positional) {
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

Command AgentCommand() {
  return Command{
      .name = "agent",
      .summary = "Run one player over UDP against a Soccer Server (ours or the real one).",
      .flags = {{.name = "--host", .takes_value = true, .help = "server address (127.0.0.1)"},
                {.name = "--port", .takes_value = true, .help = "player port (6000)"},
                {.name = "--team", .takes_value = true, .help = "team name (required)"},
                {.name = "--goalie", .help = "connect as the goalie"},
                {.name = "--cycles",
                 .takes_value = true,
                 .help = "stop after N cycles of play (not counting those before kick-off)"},
                {.name = "--behaviour",
                 .takes_value = true,
                 .help = "default action: watch (intercept an approaching ball), stand, guard"},
                {.name = "--plan",
                 .takes_value = true,
                 .help = "carry out this plan (with --role)"},
                {.name = "--role", .takes_value = true, .help = "the plan role to play"},
                {.name = "--mode",
                 .takes_value = true,
                 .help = "with --plan: train (default) | retrieval | rl | search"},
                {.name = "--seed", .takes_value = true, .help = "with --plan: case selection seed"},
                {.name = "--cases-out",
                 .takes_value = true,
                 .help = "with --plan: on success write the plan with the retained cases here"}},
      .max_positional = 0,
      .run = Agent};
}

Command TrainerCommand() {
  return Command{
      .name = "trainer",
      .summary =
          "Send trainer (offline coach) commands, e.g. \"(move (ball) 0 0)\" \"(look)\", "
          "and print the replies.",
      .usage = "COMMAND...",
      .flags = {{.name = "--host", .takes_value = true, .help = "server address (127.0.0.1)"},
                {.name = "--port", .takes_value = true, .help = "trainer port (6001)"}},
      .min_positional = 1,
      .run = Trainer};
}

}  // namespace mural::cli
