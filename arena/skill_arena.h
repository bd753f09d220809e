// Randomized skill trials with ground truth from the simulator: agents (world model +
// agenda) play in an in-process World; the world's true state judges them. Used by the
// skill tests and by `mural bench skills`.
//
//   SkillArena arena(/*seed=*/3);
//   int a = arena.AddAgent("Ref", {-10, 0}, 0);
//   arena.agenda(a).Push(std::make_unique<agent::GotoPosition>(Vec2(0, 0)));
//   arena.Run(50);
//
// Every trial is a pure function of its seed.
#ifndef MURAL_ARENA_SKILL_ARENA_H_
#define MURAL_ARENA_SKILL_ARENA_H_

#include <memory>
#include <string>
#include <vector>

#include "agent/connection.h"
#include "agent/skills/agenda.h"
#include "agent/skills/skill.h"
#include "agent/world/world_model.h"
#include "arena/field.h"
#include "sim/world.h"

namespace mural::arena {

class SkillArena {
 public:
  // A fresh in-process world with this seed; `params` defaults to the server's (noise on).
  explicit SkillArena(uint64_t seed, const sim::ServerParams& params = sim::ServerParams());
  // Players borrowed from `field` (which must outlive the arena), parked at the start.
  explicit SkillArena(Field* field);

  // Places a pooled player of `team` (body in degrees) and gives it a fresh world model
  // and an agenda whose default action is WatchBall. Returns its handle, or -1 when the
  // arena has an error (status()).
  int AddAgent(const std::string& team, const Vec2& pos, double body_deg);
  void PlaceBall(const Vec2& pos, const Vec2& vel = Vec2::Zero());
  void Start();  // play_on

  // One cycle: each agent reads its messages, updates its model, runs its agenda and
  // sends; then the field advances.
  void Step();
  void Run(int cycles) {
    for (int i = 0; i < cycles; ++i) Step();
  }

  // The first error of the field or a connection (a trainer command refused, a lost
  // server); once there is one, AddAgent, PlaceBall, Start, Step and Look do nothing more
  // (nothing waits on a lost server again).
  const absl::Status& status() const { return status_; }

  // The in-process world (only for arenas on an in-process field).
  sim::World& world() { return *field_->world(); }
  agent::Agenda& agenda(int agent) { return agents_[agent].agenda; }
  // Replaces an agent's default action (WatchBall) with another.
  void SetDefault(int agent, std::unique_ptr<agent::Skill> skill) {
    agents_[agent].agenda = agent::Agenda(std::move(skill));
  }
  const agent::WorldModel& model(int agent) const { return agents_[agent].wm; }
  int unum(int agent) const { return agents_[agent].unum; }
  // The agent's true state (in-process fields only).
  const sim::PlayerState& truth(int agent);
  // Ground truth from the field (a look over UDP); empty after an error (see status()).
  Truth Look();
  // Outcomes of finished agenda actions since the agent started ("pass-ball:ok", ...).
  const std::vector<std::string>& finished(int agent) const { return agents_[agent].finished; }
  // Self-localization and ball-velocity errors measured right after each see.
  const std::vector<double>& localization_errors(int agent) const {
    return agents_[agent].localization_errors;
  }
  const std::vector<double>& ball_velocity_errors(int agent) const {
    return agents_[agent].ball_velocity_errors;
  }
  // The ground truth: the ball is within the agent's kickable area.
  bool Kickable(int agent);

 private:
  struct Agent {
    agent::ServerConnection* connection;
    std::string team;
    int unum;
    agent::WorldModel wm;
    agent::Agenda agenda;
    std::vector<std::string> finished;
    std::vector<double> localization_errors;
    std::vector<double> ball_velocity_errors;
  };
  // Keeps the first error; true while there is none.
  bool Note(const absl::Status& s);
  std::unique_ptr<Field> owned_;
  Field* field_;
  std::vector<Agent> agents_;
  absl::Status status_;
};

// Figures of `mural bench skills`, each over `trials` seeded trials.
struct SkillFigures {
  double localization_error_mean_m = 0, localization_error_p95_m = 0;
  double ball_velocity_error_mean = 0;
  double pass_completion_10m = 0, pass_completion_20m = 0, pass_completion_30m = 0;
  double pass_completion_20m_one_opponent = 0;
  double interception_success = 0;
  double dribble_success = 0, dribble_mean_cycles = 0;
};

// Single trials (true = success), for tests. `field` null: a fresh in-process world with
// the trial's seed; otherwise the trial borrows players from that field. Errors: the
// arena's (SkillArena::status()).
absl::StatusOr<bool> PassTrial(uint64_t seed, double distance, bool opponent_near_lane,
                               Field* field = nullptr);
absl::StatusOr<bool> InterceptTrial(uint64_t seed, Field* field = nullptr);
// A 10-15 m dribble; `end_speed` is DribbleBall's (the ball's speed at the waypoint).
absl::StatusOr<bool> DribbleTrial(uint64_t seed, int* cycles, Field* field = nullptr,
                                  double end_speed = 0);

absl::StatusOr<SkillFigures> RunSkillBench(int trials, uint64_t seed, Field* field = nullptr);

}  // namespace mural::arena

#endif  // MURAL_ARENA_SKILL_ARENA_H_
