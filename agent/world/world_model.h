// What one agent believes about the world, built only from the messages it receives
// (sense_body, see, hear): its own pose from Appendix D triangulation, the ball and other
// players with velocities from Appendix E, and memory of unseen objects that is projected
// forward and forgotten as its confidence decays (§3.3.3, §4.3).
//
//   WorldModel wm(WorldModel::Options{.team = "Ref"});
//   for (const ServerMessage& m : connection.Receive()) wm.Update(m);
//   if (wm.ball()) ... wm.ball()->pos ...
//
// Coordinates are the server's global ones (the left team's frame: x toward the opponent
// goal). Angles in radians, server convention. Not thread-safe.
#ifndef MURAL_AGENT_WORLD_WORLD_MODEL_H_
#define MURAL_AGENT_WORLD_WORLD_MODEL_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/strings/string_view.h"
#include "sim/protocol/messages.h"

namespace mural::agent {

using Vec2 = Eigen::Vector2d;

struct SelfState {
  Vec2 pos{0, 0};
  Vec2 vel{0, 0};
  double body = 0;  // radians
  double neck = 0;  // radians, relative to body
  double stamina = 0;
  int time = -1;
  bool localized = false;  // a triangulation has succeeded at least once
  double gaze() const { return body + neck; }
};

struct Estimate {
  Vec2 pos{0, 0};
  Vec2 vel{0, 0};
  double confidence = 0;  // 1.0 when just seen; decays while unseen
  int seen_time = -1;
};

struct PlayerEstimate : Estimate {
  std::string team;  // empty when never identified
  int unum = 0;      // 0 when never identified
  // Stable within one model while the player is remembered (1, 2, ...): what a role is
  // bound to before the player's number has been seen (far players are shown without it).
  int track = 0;
  bool goalie = false;
  std::optional<double> body;  // radians, when seen close enough
};

// A heterogeneous player type as the server's player_type message lists it: the fields
// the agent plans with.
struct PlayerType {
  int id = 0;
  double player_speed_max = 1.05, player_decay = 0.4, inertia_moment = 5;
  double dash_power_rate = 0.006, player_size = 0.3, kickable_margin = 0.7;
  double kick_power_rate = 0.027, effort_max = 1;
};

// `(player_type (id N)(name value)...)`; nullopt for any other text or one without an id.
std::optional<PlayerType> ParsePlayerTypeText(absl::string_view text);

// `(change_player_type UNUM TYPE)`, heard of a teammate or oneself, or
// `(change_player_type UNUM)`, of an opponent (no type); nullopt for any other text.
struct PlayerTypeChange {
  int unum = 0;
  std::optional<int> type;
};
std::optional<PlayerTypeChange> ParseChangePlayerTypeText(absl::string_view text);

class WorldModel {
 public:
  struct Options {
    std::string team;
    // Per-cycle confidence decay of unseen objects, and the level below which they are
    // forgotten. The dissertation gives no numbers; these keep a ball for ~30 cycles.
    double confidence_decay = 0.95;
    double forget_threshold = 0.2;
    double ball_decay = 0.94;  // for projecting unseen objects forward
    double player_decay = 0.4;
    // How far (m) a newly seen anonymous player may be from a remembered one to be taken
    // for it (§4.3, step 2).
    // Quantised distances err by about a tenth of the distance, so far players get the
    // larger of the two.
    double resolve_distance = 5.0;
    double resolve_fraction = 0.15;
    // For predicting the effect of the agent's own commands (the server's defaults).
    double kick_power_rate = 0.027, kickable_margin = 0.7, player_size = 0.3, ball_size = 0.085;
    double inertia_moment = 5.0, ball_accel_max = 2.7, ball_speed_max = 3.0;
  };

  explicit WorldModel(Options options) : options_(std::move(options)) {}

  // Tells the model what the agent just sent, so that it expects the effects until the
  // next see confirms them: a kick's push on the ball (the server's kick formula) and a
  // turn's new heading. Without this the ball the agent just kicked would sit where it
  // was in memory until it is seen again.
  void NoteSent(const std::vector<protocol::PlayerCommand>& commands);

  // Feeds one message. sense_body starts a new cycle: memory is projected one cycle
  // forward and its confidence decays; see then corrects what it shows.
  void Update(const protocol::ServerMessage& message);

  const SelfState& self() const { return self_; }
  const std::optional<Estimate>& ball() const { return ball_; }
  const std::vector<PlayerEstimate>& players() const { return players_; }
  std::vector<const PlayerEstimate*> Teammates() const;
  std::vector<const PlayerEstimate*> Opponents() const;
  // A remembered teammate by uniform number, or nullptr.
  const PlayerEstimate* Teammate(int unum) const;

  // The ball is within the kickable area of this player now.
  bool BallKickable(double kickable_area = 1.085) const;
  // Possession as an observable over time (§6's caution): the ball has stayed within
  // `radius` of the player for the last `cycles` observations.
  bool HasBallSince(int cycles, double radius = 1.085) const;

  using PlayerType = ::mural::agent::PlayerType;
  // This player's type once the server said it changed ((change_player_type UNUM TYPE) for
  // our uniform number) and its player_type message has come; nullopt while it has the
  // default type. The model's own predictions (NoteSent, projections) use it from then on.
  const std::optional<PlayerType>& self_type() const { return self_type_; }

  // Time of the last see message (-1: none yet).
  int last_see_time() const { return last_see_time_; }
  std::string play_mode() const { return play_mode_; }
  protocol::Side side() const { return side_; }
  int unum() const { return unum_; }

 private:
  void OnSenseBody(const protocol::SenseBody& sb);
  void OnSee(const protocol::See& see);
  void Localize(const protocol::See& see);
  void ResolvePlayers(const protocol::See& see);
  // player_type and change_player_type; other parameter messages are ignored.
  void OnParamText(const std::string& text);

  Options options_;
  SelfState self_;
  std::optional<Estimate> ball_;
  std::vector<PlayerEstimate> players_;
  std::vector<double> ball_distance_history_;   // newest last, for HasBallSince
  double last_speed_ = 0, last_speed_dir_ = 0;  // from sense_body, relative to the head
  Vec2 pending_kick_{0, 0};                     // expected ball acceleration, next step
  // The turn and neck turn sent since the last sense_body: the server has made them (on
  // arrival) but its sees show the body and neck the last step committed (rcssserver's
  // VisualSenderPlayer uses angleBodyCommitted and angleNeckCommitted), until the next step.
  double sent_turn_ = 0, sent_neck_ = 0;
  // The gaze a see of this cycle was taken with: the committed body and neck.
  double SeenGaze() const { return self_.gaze() - sent_turn_ - sent_neck_; }
  std::string play_mode_ = "before_kick_off";
  int last_see_time_ = -1;
  protocol::Side side_ = protocol::Side::kLeft;
  int unum_ = 0;
  int next_track_ = 1;
  std::map<int, PlayerType> types_;  // by id, from player_type messages
  int self_type_id_ = 0;
  std::optional<PlayerType> self_type_;
};

}  // namespace mural::agent

#endif  // MURAL_AGENT_WORLD_WORLD_MODEL_H_
