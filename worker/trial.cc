#include "worker/trial.h"

#include <algorithm>
#include <limits>
#include <map>
#include <memory>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "agent/learning/matching.h"
#include "agent/skills/agenda.h"
#include "agent/skills/opponent_behaviour.h"
#include "agent/world/angles.h"
#include "arena/soccer_server.h"
#include "base/random.h"
#include "base/status_macros.h"
#include "sim/game_log.h"

namespace mural::worker {

using experiment::FailureReason;

std::optional<agent::Mode> ModeFor(experiment::Phase phase) {
  using experiment::Phase;
  switch (phase) {
    case Phase::PHASE_TRAIN:
      return agent::Mode::kTraining;
    case Phase::PHASE_RETRIEVAL:
      return agent::Mode::kRetrieval;
    case Phase::PHASE_SEARCH:
      return agent::Mode::kSearch;
    case Phase::PHASE_RL:
      return agent::Mode::kRL;
    default:
      return std::nullopt;
  }
}

absl::StatusOr<TrialResult> RunTrial(const mural::v1::ExperimentSpec& spec, const plans::Plan& plan,
                                     agent::Mode mode, const experiment::Scenario& scenario,
                                     const std::string& log_path) {
  std::unique_ptr<arena::Field> field = arena::InProcessField(scenario.seed);
  return RunTrialOn(*field, spec, plan, mode, scenario, log_path);
}

absl::StatusOr<TrialResult> RunTrial(const mural::v1::ExperimentSpec& spec,
                                     const std::vector<const plans::Plan*>& plans, agent::Mode mode,
                                     const experiment::Scenario& scenario) {
  std::unique_ptr<arena::Field> field = arena::InProcessField(scenario.seed);
  return RunTrialOn(*field, spec, plans, mode, scenario);
}

absl::StatusOr<TrialResult> RunTrialOn(arena::Field& field, const mural::v1::ExperimentSpec& spec,
                                       const plans::Plan& plan, agent::Mode mode,
                                       const experiment::Scenario& scenario,
                                       const std::string& log_path) {
  const std::vector<const plans::Plan*> plans(scenario.team.size(), &plan);
  return RunTrialOn(field, spec, plans, mode, scenario, log_path);
}

namespace {

// The players of one trial on a field, from their placement to the result: the steps of
// RunTrialOn. Not copyable: its members' world models are updated in place.
class Trial {
 public:
  explicit Trial(arena::Field& field) : field_(field) {}
  Trial(const Trial&) = delete;
  Trial& operator=(const Trial&) = delete;

  // Parks the field's pooled players, then takes and places the team (each with its plan,
  // in the spec's team order), the opponents and the ball.
  absl::Status Place(const mural::v1::ExperimentSpec& spec,
                     const std::vector<const plans::Plan*>& plans, agent::Mode mode,
                     const experiment::Scenario& scenario) {
    members_.reserve(scenario.team.size() + scenario.opponents.size());
    // Every player joins before any is placed: a synch server asks its players to think
    // 50 ms after the last join, and one that joins after that misses a cycle and sees on
    // a schedule of its own. Joining in one burst keeps the trainer's moves out of the gaps.
    for (const auto& [team, count] :
         {std::pair<std::string, size_t>{"MuRAL", scenario.team.size()},
          std::pair<std::string, size_t>{"Opp", scenario.opponents.size()}}) {
      if (count > 0) MURAL_RETURN_IF_ERROR(field_.GetPlayer(team, count - 1).status());
    }
    MURAL_RETURN_IF_ERROR(field_.ParkAll());
    agent::PlanAgent::Options options;
    options.mode = mode;
    options.gridunit = spec.gridunit();
    options.search_depth = spec.search_depth();
    options.dribble_end_speed = spec.dribble_end_speed();
    for (size_t i = 0; i < scenario.team.size(); ++i) {
      options.seed = scenario.seed + 17 * (i + 1);
      MURAL_ASSIGN_OR_RETURN(Member* const m, Add("MuRAL", scenario.team[i]));
      m->plan_agent = std::make_unique<agent::PlanAgent>(*plans[i], options);
    }
    for (const experiment::Scenario::Placed& o : scenario.opponents) {
      MURAL_ASSIGN_OR_RETURN(Member* const m, Add("Opp", o));
      m->agenda =
          std::make_unique<agent::Agenda>(agent::OpponentBehaviour(mode != agent::Mode::kTraining));
    }
    if (spec.player_types() == mural::v1::PLAYER_TYPES_HETEROGENEOUS) {
      MURAL_RETURN_IF_ERROR(AssignPlayerTypes(scenario.seed));
    }
    MURAL_RETURN_IF_ERROR(
        field_.MoveBall(arena::Vec2(scenario.ball_x, scenario.ball_y), arena::Vec2(0, 0)));
    for (const Member& m : members_) {
      active_.push_back(m.connection);
      missed_before_ += m.connection->missed_cycles();
    }
    return absl::OkStatus();
  }

  // The cycles the server stepped without a member's commands since Place, and one for a
  // kick-off the members heard a cycle late.
  int MissedCycles() const {
    int64_t missed = -missed_before_ + (late_kick_off_ ? 1 : 0);
    for (const Member& m : members_) missed += m.connection->missed_cycles();
    return static_cast<int>(missed);
  }

  // Heterogeneous player types: within each team, every player gets a different one of the
  // server's random types (ids 1..; the server's pt_max is 1), in an order drawn from the
  // scenario's seed. The players hear of it in their first cycle.
  absl::Status AssignPlayerTypes(uint64_t seed) {
    const int types = field_.player_types();
    for (const char* team : {"MuRAL", "Opp"}) {
      std::vector<int> ids;
      for (int id = 1; id < types; ++id) ids.push_back(id);
      // Fisher-Yates with splitmix64 keys: the same on every platform.
      const uint64_t key = SplitMix64(seed ^ (team[0] == 'M' ? 0x7479706573ULL : 0x6f7070ULL));
      for (size_t i = ids.size(); i > 1; --i) {
        const size_t j = static_cast<size_t>(UnitInterval(SplitMix64(key + i)) * i);
        std::swap(ids[i - 1], ids[j]);
      }
      size_t next = 0;
      for (Member& m : members_) {
        if (m.team != team) continue;
        if (next == ids.size()) {
          return absl::FailedPreconditionError(
              absl::StrCat("heterogeneous player types: the server has ", types,
                           " player types, too few for a different one per player of team ", team));
        }
        m.type = ids[next++];
        MURAL_RETURN_IF_ERROR(field_.ChangePlayerType(team, m.unum, m.type));
      }
    }
    return absl::OkStatus();
  }

  // Starts a game log of every cycle at `path` (none for an empty path).
  absl::Status OpenLog(const std::string& path) {
    if (path.empty()) return absl::OkStatus();
    if (!field_.world()) return absl::InvalidArgumentError("a game log needs the in-process world");
    const sim::World& world = *field_.world();
    MURAL_ASSIGN_OR_RETURN(
        log_, sim::GameLogWriter::Open(path, world.params(),
                                       {.random_seed = 0, .player_types = world.player_types()}));
    return absl::OkStatus();
  }

  // One cycle for everyone; true when every team agent has finished its plan. The first
  // cycle after PlayOn is the `kick_off` one: every member must have heard the play mode
  // change by then, or it played that cycle as before kick-off (a synch server that asked
  // for the cycle before the trainer's change came), which counts as a missed cycle.
  absl::StatusOr<bool> Cycle(bool kick_off = false) {
    bool all_done = true;
    for (Member& m : members_) {
      MURAL_ASSIGN_OR_RETURN(const std::vector<protocol::PlayerCommand> commands, Decide(m));
      if (kick_off && m.wm.play_mode() != "play_on") late_kick_off_ = true;
      if (m.plan_agent && !m.plan_agent->finished()) all_done = false;
      if (!m.plan_agent && ball_lost_at_ < 0 && Kicks(commands)) {
        MURAL_RETURN_IF_ERROR(NoteOpponentKick(m));
      }
      MURAL_RETURN_IF_ERROR(Deliver(m, commands));
    }
    MURAL_RETURN_IF_ERROR(field_.FinishCycle(active_));
    if (log_) MURAL_RETURN_IF_ERROR(log_->Append(*field_.world()));
    return all_done;
  }

  absl::Status CloseLog() { return log_ ? log_->Close() : absl::OkStatus(); }

  // The whole trial on a real-time server, whose clock does not wait: every member reads
  // and answers its cycles on a thread of its own, and this thread only watches. The
  // members look around for look_cycles cycles (each counts its own), then play starts and
  // runs until every team agent has finished or cycle_limit cycles of the server's clock
  // have passed. A member's error (a lost server) ends the trial with that error.
  absl::Status PlayRealTime(const mural::v1::ExperimentSpec& spec, TrialResult* result) {
    struct Shared {
      std::vector<int> cycles;     // each member's cycles read
      std::vector<bool> finished;  // team members whose plan has finished (opponents: true)
      int latest_time = 0;         // the newest server time any member read
      int look_cycles = 0;
      int end_time = std::numeric_limits<int>::max();  // kick-off time + cycle_limit
      bool stop = false;
      absl::Status error;
      bool LookedAround() const {
        return stop || *std::min_element(cycles.begin(), cycles.end()) >= look_cycles;
      }
      bool Over() const {
        return stop || latest_time >= end_time ||
               std::all_of(finished.begin(), finished.end(), [](bool f) { return f; });
      }
    };
    absl::Mutex mu;
    Shared shared;
    shared.cycles.assign(members_.size(), 0);
    shared.finished.assign(members_.size(), false);
    shared.look_cycles = spec.look_cycles();
    for (Member& m : members_) {
      m.connection->DropPending();  // what came while the player was idle
    }
    auto loop = [&](size_t i) {
      Member& m = members_[i];
      while (true) {
        {
          absl::MutexLock lock(&mu);
          if (shared.stop) return;
        }
        absl::StatusOr<std::vector<protocol::PlayerCommand>> commands = Decide(m);
        absl::Status s = commands.status();
        if (s.ok()) {
          absl::MutexLock lock(&mu);  // the trainer and ball_lost_at_ are shared
          if (!m.plan_agent && ball_lost_at_ < 0 && Kicks(*commands)) s = NoteOpponentKick(m);
          ++shared.cycles[i];
          shared.finished[i] = !m.plan_agent || m.plan_agent->finished();
          shared.latest_time = std::max(shared.latest_time, m.wm.self().time);
        }
        if (s.ok()) s = Deliver(m, *commands);
        if (!s.ok()) {
          absl::MutexLock lock(&mu);
          if (shared.error.ok()) shared.error = s;
          shared.stop = true;
          return;
        }
      }
    };
    std::vector<std::thread> threads;
    threads.reserve(members_.size());
    for (size_t i = 0; i < members_.size(); ++i) threads.emplace_back(loop, i);

    int kick_off = 0;
    {
      absl::MutexLock lock(&mu);
      mu.Await(absl::Condition(&shared, &Shared::LookedAround));
      if (!shared.stop) {
        absl::Status s = field_.PlayOn();
        absl::StatusOr<arena::Truth> truth = s.ok() ? field_.Look() : s;
        if (truth.ok()) {
          kick_off = truth->time;
          shared.end_time = kick_off + spec.cycle_limit();
        } else {
          shared.error = truth.status();
          shared.stop = true;
        }
      }
      while (
          !mu.AwaitWithTimeout(absl::Condition(&shared, &Shared::Over), absl::Milliseconds(50))) {
        // Idle pooled players drop what comes for them, so that no backlog builds up.
        mu.Unlock();
        absl::Status s = field_.FinishCycle(active_);
        mu.Lock();
        if (!s.ok() && shared.error.ok()) shared.error = s;
      }
      shared.stop = true;
    }
    for (std::thread& t : threads) t.join();
    MURAL_RETURN_IF_ERROR(shared.error);
    result->cycles = std::min(shared.latest_time - kick_off, spec.cycle_limit());
    result->missed_cycles = MissedCycles();
    return absl::OkStatus();
  }

  // The team members' world models, in the spec's team order.
  std::vector<const agent::WorldModel*> TeamModels() const {
    std::vector<const agent::WorldModel*> out;
    for (const Member& m : members_) {
      if (m.plan_agent) out.push_back(&m.wm);
    }
    return out;
  }

  // The team agents' results, in the spec's team order; the trial succeeds when all do.
  // A failed agent says why: its own reason, unless an opponent kicked the ball before it
  // failed (or the trial's cycle limit came first).
  void CollectAgents(TrialResult* result) const {
    result->success = true;
    for (const Member& m : members_) {
      if (!m.plan_agent) continue;
      AgentResult a;
      a.role = m.plan_agent->role();
      a.success = m.plan_agent->succeeded();
      if (!a.success) {
        a.failed_step = m.plan_agent->step_number();
        const int failed_at = m.plan_agent->finished_time();
        if (ball_lost_at_ >= 0 && (failed_at < 0 || ball_lost_at_ <= failed_at)) {
          a.failure = mural::v1::FAILURE_REASON_BALL_LOST;
        } else if (!m.plan_agent->finished()) {
          a.failure = mural::v1::FAILURE_REASON_CYCLE_LIMIT;
        } else {
          a.failure = ReasonFor(m.plan_agent->failure());
        }
      }
      for (const agent::StepOutcome& o : m.plan_agent->outcomes()) {
        a.steps.push_back({o.step, o.success, o.used_case});
      }
      a.cases = m.plan_agent->retained();
      result->success = result->success && a.success;
      result->agents.push_back(std::move(a));
    }
  }

 private:
  struct Member {
    agent::ServerConnection* connection;
    std::string team;
    int unum;
    int type = 0;  // the player type the trial gave it
    agent::WorldModel wm;
    std::unique_ptr<agent::PlanAgent> plan_agent;  // team
    std::unique_ptr<agent::Agenda> agenda;         // opponents
  };

  // One cycle of one member, in two parts. Decide reads its messages into its world model
  // and returns its agent's commands; Deliver notes them in the model and sends them. Any
  // look at the ground truth for this cycle goes between the two: in synch mode the last
  // member's (done) lets the server step, and a (look) after it would see the next cycle.
  static absl::StatusOr<std::vector<protocol::PlayerCommand>> Decide(Member& m) {
    MURAL_ASSIGN_OR_RETURN(const std::vector<protocol::ServerMessage> messages,
                           m.connection->Receive());
    for (const protocol::ServerMessage& msg : messages) m.wm.Update(msg);
    return m.plan_agent ? m.plan_agent->Step(m.wm) : m.agenda->Step(m.wm);
  }
  static absl::Status Deliver(Member& m, const std::vector<protocol::PlayerCommand>& commands) {
    m.wm.NoteSent(commands);
    return m.connection->Send(commands);
  }

  static bool Kicks(const std::vector<protocol::PlayerCommand>& commands) {
    for (const protocol::PlayerCommand& c : commands) {
      if (c.kind == protocol::PlayerCommand::Kind::kKick) return true;
    }
    return false;
  }

  static FailureReason ReasonFor(agent::Failure f) {
    switch (f) {
      case agent::Failure::kRoleNeverBound:
        return mural::v1::FAILURE_REASON_ROLE_NEVER_BOUND;
      case agent::Failure::kPreconditionTimeout:
        return mural::v1::FAILURE_REASON_PRECONDITION_TIMEOUT;
      case agent::Failure::kNoSearchSolution:
        return mural::v1::FAILURE_REASON_NO_SEARCH_SOLUTION;
      case agent::Failure::kPostconditionTimeout:
        return mural::v1::FAILURE_REASON_POSTCONDITION_TIMEOUT;
      case agent::Failure::kNone:
        break;
    }
    return mural::v1::FAILURE_REASON_UNSPECIFIED;
  }

  // An opponent sent a kick: by the simulator's ground truth, was the ball within its
  // kickable area (so the kick takes effect at this cycle's step)? Then the ball is lost.
  absl::Status NoteOpponentKick(const Member& m) {
    MURAL_ASSIGN_OR_RETURN(const arena::Truth truth, field_.Look());
    auto it = truth.players.find({"Opp", m.unum});
    if (it == truth.players.end()) return absl::OkStatus();
    if ((it->second.pos - truth.ball_pos).norm() <= field_.KickableArea(m.type)) {
      ball_lost_at_ = std::max(0, m.wm.self().time);
    }
    return absl::OkStatus();
  }

  // Takes the next pooled player of `team` and places it; its agent is the caller's to set.
  absl::StatusOr<Member*> Add(const std::string& team, const experiment::Scenario::Placed& at) {
    MURAL_ASSIGN_OR_RETURN(const arena::Field::Player p, field_.GetPlayer(team, used_[team]++));
    MURAL_RETURN_IF_ERROR(field_.MovePlayer(team, p.unum, arena::Vec2(at.x, at.y), at.body));
    agent::WorldModel::Options o;
    o.team = team;
    members_.push_back(
        Member{p.connection, team, p.unum, 0, agent::WorldModel(o), nullptr, nullptr});
    members_.back().wm.Update(p.connection->init());
    for (const protocol::ServerMessage& m : p.connection->server_params()) {
      members_.back().wm.Update(m);
    }
    return &members_.back();
  }

  arena::Field& field_;
  std::vector<Member> members_;      // reserved in Place: Add hands out pointers into it
  std::map<std::string, int> used_;  // pooled players taken per team
  std::vector<agent::ServerConnection*> active_;
  std::unique_ptr<sim::GameLogWriter> log_;
  int ball_lost_at_ = -1;       // the cycle an opponent first kicked the ball
  int64_t missed_before_ = 0;   // the members' missed cycles as Place left them
  bool late_kick_off_ = false;  // a member had not heard of the kick-off in its first cycle
};

}  // namespace

bool StartCheck::can_start() const {
  for (const Role& r : roles) {
    if (!r.truth.all() || r.binds != r.role) return false;
  }
  return !roles.empty();
}

absl::StatusOr<StartCheck> CheckStart(const mural::v1::ExperimentSpec& spec,
                                      const plans::Plan& plan) {
  if (plan.steps.empty() || plan.steps.front().is_goto()) {
    return absl::InvalidArgumentError("the plan has no first step to start with");
  }
  const plans::ConditionSet& first = plan.steps.front().precondition;
  const experiment::Scenario scenario =
      experiment::MakeScenario(spec, experiment::ScenarioSet::kTraining, 0, 0);
  const arena::Vec2 ball(scenario.ball_x, scenario.ball_y);
  const double kickable = agent::BodyParams().kickable_area();
  // The ground truth at kick-off, each role seen from its own player; role i is key i + 1.
  std::map<std::string, int> assignment;
  for (size_t i = 0; i < scenario.team.size(); ++i) {
    assignment[scenario.team[i].role] = static_cast<int>(i) + 1;
  }
  StartCheck check;
  for (size_t i = 0; i < scenario.team.size(); ++i) {
    const experiment::Scenario::Placed& me = scenario.team[i];
    agent::Situation s;
    s.pos = arena::Vec2(me.x, me.y);
    s.gaze = agent::Rad(me.body);
    s.unum = static_cast<int>(i) + 1;
    s.has_ball = (ball - s.pos).norm() <= kickable;
    for (size_t j = 0; j < scenario.team.size(); ++j) {
      if (j == i) continue;
      const arena::Vec2 at(scenario.team[j].x, scenario.team[j].y);
      s.teammates.push_back({static_cast<int>(j) + 1, at, (ball - at).norm() <= kickable});
    }
    StartCheck::Role& r = check.roles.emplace_back();
    r.role = me.role;
    r.truth = agent::CheckPerspective(plan, first, s, me.role, assignment);
  }
  // What each player perceived after looking around, as a trial's players do.
  std::unique_ptr<arena::Field> field = arena::InProcessField(scenario.seed);
  Trial trial(*field);
  const std::vector<const plans::Plan*> plans(scenario.team.size(), &plan);
  MURAL_RETURN_IF_ERROR(trial.Place(spec, plans, agent::Mode::kTraining, scenario));
  for (int c = 0; c < spec.look_cycles(); ++c) MURAL_RETURN_IF_ERROR(trial.Cycle().status());
  const std::vector<const agent::WorldModel*> models = trial.TeamModels();
  for (size_t i = 0; i < models.size() && i < check.roles.size(); ++i) {
    agent::Situation s = agent::SituationFrom(*models[i]);
    s.play_mode = "play_on";  // as at kick-off
    std::vector<bool> seen(scenario.team.size(), false);
    for (const agent::Situation::Mate& m : s.teammates) {
      // The role whose player stands nearest the estimate (within 5 m).
      size_t best = scenario.team.size();
      double best_d = 5;
      for (size_t j = 0; j < scenario.team.size(); ++j) {
        const double d = (m.pos - arena::Vec2(scenario.team[j].x, scenario.team[j].y)).norm();
        if (j != i && d < best_d) best = j, best_d = d;
      }
      if (best < seen.size()) seen[best] = true;
    }
    StartCheck::Role& r = check.roles[i];
    for (size_t j = 0; j < scenario.team.size(); ++j) {
      if (j != i) (seen[j] ? r.sees : r.unseen).push_back(scenario.team[j].role);
    }
    if (std::optional<agent::Match> m = agent::MatchStep(plan, first, s)) {
      r.binds = m->role;
      r.binds_rotation = m->rotation;
    }
  }
  return check;
}

absl::StatusOr<TrialResult> RunTrialOn(arena::Field& field, const mural::v1::ExperimentSpec& spec,
                                       const std::vector<const plans::Plan*>& plans,
                                       agent::Mode mode, const experiment::Scenario& scenario,
                                       const std::string& log_path) {
  if (plans.size() != scenario.team.size()) {
    return absl::InvalidArgumentError("one plan per team member is needed");
  }
  Trial trial(field);
  MURAL_RETURN_IF_ERROR(trial.Place(spec, plans, mode, scenario));
  MURAL_RETURN_IF_ERROR(trial.OpenLog(log_path));
  TrialResult result;
  if (field.real_time()) {
    MURAL_RETURN_IF_ERROR(trial.PlayRealTime(spec, &result));
    trial.CollectAgents(&result);
    return result;
  }
  // Before kick-off the clock stands and the players look around.
  for (int i = 0; i < spec.look_cycles(); ++i) MURAL_RETURN_IF_ERROR(trial.Cycle().status());
  MURAL_RETURN_IF_ERROR(field.PlayOn());
  for (int c = 0; c < spec.cycle_limit(); ++c) {
    MURAL_ASSIGN_OR_RETURN(const bool all_done, trial.Cycle(/*kick_off=*/c == 0));
    result.cycles = c + 1;
    if (all_done) break;
  }
  MURAL_RETURN_IF_ERROR(trial.CloseLog());
  result.missed_cycles = trial.MissedCycles();
  trial.CollectAgents(&result);
  return result;
}

absl::StatusOr<TrialResult> RunTrialOnSoccerServer(const std::string& command,
                                                   const mural::v1::ExperimentSpec& spec,
                                                   const std::vector<const plans::Plan*>& plans,
                                                   agent::Mode mode,
                                                   const experiment::Scenario& scenario) {
  // A server that does not answer is started again. So is one on which a player missed a
  // cycle: in synch mode that happens only when the players' joins were spread over more
  // than the server's 50 ms pause before its first (think) (a loaded machine), and such a
  // trial would see on another schedule than the same trial in-process. The last attempt's
  // result stands, with its missed cycles.
  absl::StatusOr<TrialResult> last = absl::UnavailableError("no attempt");
  for (int attempt = 0; attempt < 3; ++attempt) {
    MURAL_ASSIGN_OR_RETURN(std::unique_ptr<arena::SoccerServerProcess> server,
                           arena::SoccerServerProcess::Start(command, scenario.seed));
    absl::StatusOr<std::unique_ptr<arena::Field>> field = server->Connect(absl::Seconds(10));
    if (!field.ok()) {
      last = field.status();
      continue;
    }
    last = RunTrialOn(**field, spec, plans, mode, scenario);
    if (!last.ok() || last->missed_cycles == 0) return last;
  }
  return last;
}

}  // namespace mural::worker
