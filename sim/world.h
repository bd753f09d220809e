// The simulated world: ball, players, play mode and clock, stepped one 100 ms cycle at a
// time under the Soccer Server's rules (facts sheet §3-§4, §6).
//
// This is the in-process face of the simulator: clients are handles, commands go in as
// protocol structs, sensory messages come out as protocol structs. No text, no sockets.
//
//   World world(params, /*seed=*/7);
//   int me = *world.Connect("Ref", /*goalie=*/false, /*version=*/15);
//   world.Trainer(MoveBall(0, 0));
//   world.Command(me, Dash(100));
//   world.Step();
//   for (const ServerMessage& m : world.TakeMessages(me)) { ... sense_body, see ... }
//
// Like the real server, kick, turn, turn_neck, move, catch and change_view take effect
// when the command arrives; dash is recorded and applied at the start of the next step;
// one body command (dash, turn, kick, move, catch, tackle) counts per cycle.
//
// Deterministic: all noise and every random choice (including which far objects are
// identified in a see) come from the seed. Not thread-safe; one world per thread.
#ifndef MURAL_SIM_WORLD_H_
#define MURAL_SIM_WORLD_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "sim/params.h"
#include "sim/protocol/commands.h"
#include "sim/protocol/messages.h"

namespace mural::sim {

// Play modes in the server's index order (facts sheet §8); only the first ones matter to
// the scenarios here, the rest exist so that change_mode accepts every name.
enum class PlayMode {
  kBeforeKickOff,
  kTimeOver,
  kPlayOn,
  kKickOffL,
  kKickOffR,
  kKickInL,
  kKickInR,
  kFreeKickL,
  kFreeKickR,
  kCornerKickL,
  kCornerKickR,
  kGoalKickL,
  kGoalKickR,
  kGoalL,
  kGoalR,
  kDropBall,
  kOffsideL,
  kOffsideR,
};
const char* PlayModeName(PlayMode m);
std::optional<PlayMode> PlayModeFromName(const std::string& name);

using Vec2 = Eigen::Vector2d;

// The server keeps angles in radians and converts with these exact expressions; matching
// them reproduces its printed degrees bit for bit (e.g. a neck of 30 reads back 29.99...).
inline double Deg2Rad(double d) { return d * 3.14159265358979323846 / 180.0; }
inline double Rad2Deg(double r) { return r * 180.0 / 3.14159265358979323846; }
double NormalizeAngle(double rad);  // into (-pi, pi], as the server (a flag behind reads 180)
// rcssserver's normalize_angle: into [-pi, pi], an angle of exactly -pi kept as -pi (so
// sense_body's speed direction of a player standing with its back to +x reads -180).
double ServerNormalizeAngle(double rad);

struct BallState {
  Vec2 pos{0, 0}, vel{0, 0}, accel{0, 0};
};

struct PlayerState {
  std::string team;
  protocol::Side side = protocol::Side::kLeft;
  int unum = 0;
  bool goalie = false;
  int version = 15;
  Vec2 pos{0, 0}, vel{0, 0}, accel{0, 0};
  double body = 0;  // radians, server coordinates (clockwise positive)
  double neck = 0;  // radians, relative to body
  // The body and neck as the last step left them: what this player's sees, and the sees of
  // those who see it, show (rcssserver's angleBodyCommitted / angleNeckCommitted, which
  // VisualSenderPlayer uses). A turn or turn_neck changes body and neck on arrival; the step
  // commits them.
  double committed_body = 0, committed_neck = 0;
  double stamina = 0, effort = 0, recovery = 0, capacity = 0;
  protocol::ViewWidth view_width = protocol::ViewWidth::kNormal;
  protocol::ViewQuality view_quality = protocol::ViewQuality::kHigh;
  int kick_count = 0, dash_count = 0, turn_count = 0, say_count = 0, turn_neck_count = 0,
      catch_count = 0, move_count = 0, change_view_count = 0;
  bool kicked_this_cycle = false;  // a kick since the last step: the look's `k`
  bool kicked_last_step = false;   // kicked before this step: see's `k`, the log's kick flag
  bool collided_ball = false, collided_player = false;
  int type = 0;  // heterogeneous player type (World::player_types); 0 until the trainer changes it
};

// rcssserver's StandardTimer (real time) on its 10 ms clock, ticks 1..30 of each 300 ms:
// the step (and sense_body) at ticks 10, 20 and 30; a visual tick at each multiple of
// 37.5 ms taken on the clock (4, 8, 12, 15, 19, 23, 27 and 30), the one at 30 after the step.
bool IsStepTick(int tick);
bool IsVisualTick(int tick);

// A player type's player_type message: by default as the server sends it to players
// (protocol version 14 and later: the first 14 of its fields); the game log has all 29.
std::string PlayerTypeText(const PlayerType& type, const ServerParams& params,
                           size_t fields_sent = 14);

class World {
 public:
  struct Options {
    // The real server's referee is off when a trainer (offline coach) is allowed.
    bool referee = false;
    // Which tick of the 300 ms visual window the first step falls on (0, 1 or 2): fixes
    // when players' see messages are due, to align with a recorded server.
    int window_phase = 0;
  };

  World(const ServerParams& params, uint64_t seed) : World(params, seed, Options()) {}
  World(const ServerParams& params, uint64_t seed, Options options);

  // Connects a player. The first team to connect plays left, the second right; at most
  // 11 per team. Errors as the server's: no_more_team, no_more_player_or_goalie...
  // Its sense_body of the current cycle is queued at once, as the server sends it.
  absl::StatusOr<int> Connect(const std::string& team, bool goalie, int version);
  size_t num_players() const { return players_.size(); }
  const PlayerState& player(int id) const { return players_[id].state; }
  PlayerState& mutable_player(int id) { return players_[id].state; }
  const BallState& ball() const { return ball_; }
  int time() const { return time_; }
  int score_left() const { return score_left_; }
  int score_right() const { return score_right_; }
  PlayMode play_mode() const { return play_mode_; }
  const ServerParams& params() const { return params_; }
  // The server's player types (facts §2.3), drawn from the world's seed: id 0 the default.
  const std::vector<PlayerType>& player_types() const { return types_; }

  // A player command, applied as the server applies it on arrival. Returns an error reply
  // for a command that the server would refuse; the world is then unchanged.
  absl::Status Command(int id, const protocol::PlayerCommand& cmd);

  // A trainer command; returns the server's reply (`(ok move)`, `(ok look ...)`, ...).
  protocol::ServerMessage Trainer(const protocol::TrainerCommand& cmd);

  // One simulation cycle. First the sees due at the visual tick after the cycle's think
  // (the state the commands left, the old time); then dashes, movement with noise,
  // collisions, referee, stamina; then each player's sense_body and the sees due before
  // the new cycle's think.
  void Step();

  // Real time runs the step and the visual ticks on clocks of their own, as rcssserver's
  // StandardTimer does (a step every 100 ms, a visual tick every 37.5 ms on its 10 ms clock:
  // 40, 80, 120, 150, 190, 230, 270 and 300 ms of each 300, the tick at 300 after the step).
  // Advance is the step without visual ticks (its sense_body queued at the end); VisualTick
  // queues a see for each player whose visual counter is due. Step is VisualTick, Advance
  // and the ticks up to the next think.
  void Advance();
  void VisualTick();

  // The messages queued for a player since the last call, in the order the server sends
  // them (a referee's hear when the play mode changed, sense_body, then see).
  std::vector<protocol::ServerMessage> TakeMessages(int id);

  // Sensor snapshots of the current state (what Step queues).
  protocol::SenseBody SenseBody(int id) const;
  protocol::See See(int id);
  protocol::GlobalView Look(bool look = true) const;

  // The visual counter of a player (ticks since its last see), for alignment with a
  // recorded server; see Options::window_phase.
  void SetVisualCount(int id, int ticks) { players_[id].visual_count = ticks; }

 private:
  struct Player {
    PlayerState state;
    double dash_power = 0, dash_dir = 0;  // recorded dash, applied at step start
    bool dash_pending = false;
    bool body_done = false, neck_done = false, view_done = false;
    int visual_count = 0;
    std::vector<protocol::ServerMessage> outbox;
  };

  double Uniform();  // [0, 1), from the world's generator
  void ApplyDash(Player& p);
  void MoveObject(Vec2& pos, Vec2& vel, Vec2& accel, double accel_max, double speed_max,
                  double rand, double decay);
  void ResolveCollisions();
  // `ticks` ticks of every player's visual clock, queueing a see each time one is due.
  void VisualTicks(int ticks);
  void Referee();
  // Changes the play mode, queueing the referee's (hear T referee MODE) for every player.
  void SetPlayMode(PlayMode m);
  void UpdateStamina(PlayerState& s);
  int VisualPeriodTicks(const PlayerState& s) const;
  // Whether the kick took effect (the ball within reach, a mode that allows kicks): only
  // such a kick counts in sense_body, as rcssserver counts M_kick_count.
  bool Kick(Player& p, double power, double dir_deg);
  // The effects of turn, turn_neck and move on arrival (Command counts them).
  void ApplyTurn(PlayerState& s, double moment);
  void ApplyTurnNeck(PlayerState& s, double moment) const;
  void ApplyMove(PlayerState& s, double x, double y);
  void Recover(PlayerState& s) const;
  const PlayerType& TypeOf(const PlayerState& s) const { return types_[s.type]; }
  // (change_player_type TEAM UNUM TYPE) from the trainer; its reply.
  protocol::ServerMessage ChangePlayerType(const std::string& team, int unum, int type);

  // The steps of See, one per kind of object in the order the server reports them;
  // Viewer (world.cc) is the observer they share, Sighting where an object lies for it.
  struct Viewer;
  struct Sighting;
  void SeeLandmarks(const Viewer& v, protocol::See* see);
  void SeeBall(const Viewer& v, protocol::See* see);
  void SeePlayers(const Viewer& v, protocol::See* see);
  void SeeLines(const Viewer& v, protocol::See* see) const;
  // What a see tells of a landmark or the ball in the view cone: its direction and, in
  // high quality, its distance and (if they survive) its changes, given its velocity.
  void ReportInCone(const Viewer& v, const Sighting& at, double quantize_step, const Vec2& vel,
                    protocol::SeenObject* o);
  // Whether a see's change fields (or identity) survive at reported distance d: certain
  // below `near`, never beyond `far`, a coin toss in between (facts sheet §4.2).
  bool Survives(double d, double near, double far);

  ServerParams params_;
  Options options_;
  std::vector<PlayerType> types_;
  uint64_t rng_state_;
  BallState ball_;
  std::vector<Player> players_;
  std::string left_team_, right_team_;
  int time_ = 0;
  int64_t steps_ = 0;  // every step, including those that do not advance time
  PlayMode play_mode_ = PlayMode::kBeforeKickOff;
  int last_kicker_side_ = 0;  // 0 none, 1 left, -1 right
  int score_left_ = 0, score_right_ = 0;
};

// The command constructors, where the simulator's users have always found them.
using protocol::ChangeMode;
using protocol::ChangePlayerType;
using protocol::Dash;
using protocol::Kick;
using protocol::MoveBall;
using protocol::MovePlayer;
using protocol::Turn;
using protocol::TurnNeck;

}  // namespace mural::sim

#endif  // MURAL_SIM_WORLD_H_
