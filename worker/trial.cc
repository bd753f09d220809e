#include "worker/trial.h"

#include <map>
#include <memory>

#include "agent/skills/more_skills.h"
#include "sim/game_log.h"
#include "worker/in_process_connection.h"

namespace mural::worker {

const char* ModeName(agent::Mode m) {
  switch (m) {
    case agent::Mode::kTraining:
      return "train";
    case agent::Mode::kRetrieval:
      return "retrieval";
    case agent::Mode::kRL:
      return "rl";
    case agent::Mode::kSearch:
      return "search";
  }
  return "?";
}

std::optional<agent::Mode> ParseModeName(std::string_view name) {
  for (agent::Mode m :
       {agent::Mode::kTraining, agent::Mode::kRetrieval, agent::Mode::kRL, agent::Mode::kSearch}) {
    if (name == ModeName(m)) return m;
  }
  return std::nullopt;
}

plans::Plan PlanWithCases(const plans::Plan& plan, const std::vector<plans::Case>& cases) {
  plans::Plan out = plan;
  for (const plans::Case& c : cases) {
    for (plans::Step& step : out.steps) {
      if (step.number == c.step && !step.is_goto()) step.cases.push_back(c);
    }
  }
  return out;
}

std::vector<plans::Case> RetainedCases(const TrialResult& r) {
  std::vector<plans::Case> cases;
  for (const AgentResult& a : r.agents) cases.insert(cases.end(), a.cases.begin(), a.cases.end());
  return cases;
}

void ApplyReinforcement(const AgentResult& agent, plans::Plan* plan) {
  for (const agent::StepOutcome& o : agent.steps) {
    if (!o.used_case) continue;
    plans::Step* step = plan->FindStep(o.step);
    if (!step || *o.used_case >= step->cases.size()) continue;
    plans::Case& c = step->cases[*o.used_case];
    ++(o.success ? c.success : c.failure);
  }
  ++(agent.success ? plan->success : plan->failure);
}

TrialResult RunTrial(const experiment::Experiment& e, const plans::Plan& plan, agent::Mode mode,
                     const experiment::Scenario& scenario, const std::string& log_path) {
  std::unique_ptr<Field> field = InProcessField(scenario.seed);
  absl::StatusOr<TrialResult> r = RunTrialOn(*field, e, plan, mode, scenario, log_path);
  return r.ok() ? *std::move(r) : TrialResult{};  // in-process connects cannot fail
}

absl::StatusOr<TrialResult> RunTrialOn(Field& field, const experiment::Experiment& e,
                                       const plans::Plan& plan, agent::Mode mode,
                                       const experiment::Scenario& scenario,
                                       const std::string& log_path) {
  struct Member {
    agent::ServerConnection* connection;
    agent::WorldModel wm;
    std::unique_ptr<agent::PlanAgent> plan_agent;  // team
    std::unique_ptr<agent::Agenda> agenda;         // opponents
  };
  std::vector<Member> members;
  std::map<std::string, int> used;  // pooled players taken per team
  auto add = [&](const std::string& team,
                 const experiment::Scenario::Placed& at) -> absl::StatusOr<Member*> {
    absl::StatusOr<Field::Player> p = field.GetPlayer(team, used[team]++);
    if (!p.ok()) return p.status();
    field.MovePlayer(team, p->unum, Vec2(at.x, at.y), at.body);
    agent::WorldModel::Options o;
    o.team = team;
    members.push_back(Member{p->connection, agent::WorldModel(o), nullptr, nullptr});
    members.back().wm.Update(p->connection->init());
    return &members.back();
  };
  members.reserve(scenario.team.size() + scenario.opponents.size());
  field.ParkAll();
  agent::PlanAgent::Options options;
  options.mode = mode;
  options.gridunit = e.spec.gridunit();
  options.search_depth = e.spec.search_depth();
  for (size_t i = 0; i < scenario.team.size(); ++i) {
    options.seed = scenario.seed + 17 * (i + 1);
    absl::StatusOr<Member*> m = add("MuRAL", scenario.team[i]);
    if (!m.ok()) return m.status();
    (*m)->plan_agent = std::make_unique<agent::PlanAgent>(plan, options);
  }
  for (const experiment::Scenario::Placed& o : scenario.opponents) {
    absl::StatusOr<Member*> m = add("Opp", o);
    if (!m.ok()) return m.status();
    (*m)->agenda =
        std::make_unique<agent::Agenda>(agent::OpponentBehaviour(mode != agent::Mode::kTraining));
  }
  field.MoveBall(Vec2(scenario.ball_x, scenario.ball_y), Vec2(0, 0));
  std::unique_ptr<sim::GameLogWriter> log;
  if (!log_path.empty() && field.world()) {
    absl::StatusOr<std::unique_ptr<sim::GameLogWriter>> w =
        sim::GameLogWriter::Open(log_path, field.world()->params());
    if (w.ok()) log = *std::move(w);
  }
  std::vector<agent::ServerConnection*> active;
  for (const Member& m : members) active.push_back(m.connection);
  // One cycle for everyone; true when every team agent has finished its plan.
  auto cycle = [&]() {
    bool all_done = true;
    for (Member& m : members) {
      absl::StatusOr<std::vector<protocol::ServerMessage>> messages = m.connection->Receive();
      if (messages.ok()) {
        for (const protocol::ServerMessage& msg : *messages) m.wm.Update(msg);
      }
      std::vector<protocol::PlayerCommand> commands =
          m.plan_agent ? m.plan_agent->Step(m.wm) : m.agenda->Step(m.wm);
      m.wm.NoteSent(commands);
      (void)m.connection->Send(commands);
      if (m.plan_agent && !m.plan_agent->finished()) all_done = false;
    }
    field.FinishCycle(active);
    if (log) (void)log->Append(*field.world());
    return all_done;
  };

  // Before kick-off the clock stands and the players look around.
  for (int i = 0; i < e.spec.look_cycles(); ++i) cycle();
  field.PlayOn();
  TrialResult result;
  for (int c = 0; c < e.spec.cycle_limit(); ++c) {
    const bool all_done = cycle();
    result.cycles = c + 1;
    if (all_done) break;
  }
  if (log) (void)log->Close();
  result.success = true;
  for (const Member& m : members) {
    if (!m.plan_agent) continue;
    AgentResult a;
    a.role = m.plan_agent->role();
    a.success = m.plan_agent->succeeded();
    a.steps = m.plan_agent->outcomes();
    a.cases = m.plan_agent->retained();
    result.success = result.success && a.success;
    result.agents.push_back(std::move(a));
  }
  return result;
}

}  // namespace mural::worker
