// Messages of the Soccer Server text protocol as structs: what the server sends players
// and the trainer (see, sense_body, hear, init, look, ...) and what clients send (commands).
// The agent consumes these structs whether they came from our in-process simulator or
// from text over UDP; codec.h turns them into text and back.
//
// Numbers are kept as doubles exactly as the server prints them (with %g, so "-0" stays
// "-0"), which makes text -> struct -> text lossless for everything the server emits.
#ifndef MURAL_SIM_PROTOCOL_MESSAGES_H_
#define MURAL_SIM_PROTOCOL_MESSAGES_H_

#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mural::protocol {

enum class ViewWidth { kNarrow, kNormal, kWide };
enum class ViewQuality { kHigh, kLow };
enum class Side { kLeft, kRight };

// The name part of a seen object: `(f r t)`, `(g l)`, `(b)`, `(p "Ref" 1 goalie)`,
// `(l b)`, or the close-range generic `(F)`, `(G)`, `(B)`, `(P)`.
struct ObjectName {
  enum class Kind {
    kFlag,
    kGoal,
    kBall,
    kPlayer,
    kLine,
    kCloseFlag,
    kCloseGoal,
    kCloseBall,
    kClosePlayer
  };
  Kind kind = Kind::kFlag;
  std::string id;    // flags, goals, lines: the words after f/g/l, e.g. "r t 10", "r", "b"
  std::string team;  // players: empty when too far to tell
  int unum = 0;      // players: 0 when too far to tell
  bool goalie = false;
};

struct SeenObject {
  ObjectName name;
  std::optional<double> dist;  // absent in low view quality
  double dir = 0;
  std::optional<double> dist_chg;  // with dir_chg, for near enough movable objects and flags
  std::optional<double> dir_chg;
  std::optional<double> body_dir;  // players identified by number
  std::optional<double> head_dir;
  std::optional<double> point_dir;
  bool tackling = false;  // trailing `t`
  bool kicked = false;    // trailing `k`
};

struct See {
  int time = 0;
  std::vector<SeenObject> objects;
};

struct SenseBody {
  int time = 0;
  ViewQuality view_quality = ViewQuality::kHigh;
  ViewWidth view_width = ViewWidth::kNormal;
  double stamina = 0, effort = 0, capacity = 0;
  double speed = 0;      // rounded to 0.01
  double speed_dir = 0;  // degrees relative to the head, truncated
  double head_angle = 0;
  int kick = 0, dash = 0, turn = 0, say = 0, turn_neck = 0, catch_count = 0, move = 0,
      change_view = 0, change_focus = 0;
  struct Arm {
    int movable = 0, expires = 0;
    double target_dist = 0, target_dir = 0;
    int count = 0;
  } arm;
  struct Focus {
    std::string side;  // "" for none, else "l" or "r"
    int unum = 0;
    int count = 0;
  } focus;
  struct Tackle {
    int expires = 0, count = 0;
  } tackle;
  bool collision_ball = false, collision_player = false, collision_post = false;
  struct Foul {
    int charged = 0;
    std::string card = "none";
  } foul;
  double focus_point_dist = 0, focus_point_dir = 0;
};

// One object of the trainer's `(look)` / `(see_global)`.
struct GlobalObject {
  enum class Kind { kGoal, kBall, kPlayer };
  Kind kind = Kind::kBall;
  std::string goal_side;  // "l" or "r"
  std::string team;
  int unum = 0;
  bool goalie = false;
  double x = 0, y = 0, vx = 0, vy = 0;
  double body = 0, neck = 0;  // players, degrees
  std::optional<double> point_dir;
  bool tackling = false, kicked = false;
};

// `(ok look T ...)` (look = true) or `(see_global T ...)`.
struct GlobalView {
  bool look = true;
  int time = 0;
  std::vector<GlobalObject> objects;
};

// `(hear T SENDER MSG)`: sender is "referee", "self", "online_coach_left", a direction...
struct Hear {
  int time = 0;
  std::string sender;  // as printed, e.g. "referee" or "12" (a direction)
  std::string message;
};

// `(init l 1 before_kick_off)` / `(reconnect l before_kick_off)` / `(init ok)`.
struct InitReply {
  bool reconnect = false;
  bool trainer_ok = false;  // `(init ok)`
  Side side = Side::kLeft;
  int unum = 0;
  std::string play_mode;
};

struct Think {};

// `(ok CMD [ARGS...])`, `(error REASON)`, `(warning REASON)` with the rest verbatim.
struct Reply {
  enum class Kind { kOk, kError, kWarning };
  Kind kind = Kind::kOk;
  std::string text;  // everything after the keyword, e.g. "move" or "illegal_command_form"
};

// A message the server sends. Parameter lists (server_param etc.) are carried verbatim.
struct ServerParamText {
  std::string text;
};

using ServerMessage =
    std::variant<See, SenseBody, GlobalView, Hear, InitReply, Think, Reply, ServerParamText>;

// --- Client commands -----------------------------------------------------------------------

// A command a player sends. Arguments as the protocol gives them; the simulator clamps.
struct PlayerCommand {
  enum class Kind {
    kDash,
    kTurn,
    kTurnNeck,
    kKick,
    kMove,
    kCatch,
    kChangeView,
    kSay,
    kAttentionTo,
    kPointTo,
    kSenseBody,
    kDone,
    kBye,
    kSynchSee,
    kScore,
    kEar,
    kTackle,
  };
  Kind kind = Kind::kDone;
  double a = 0, b = 0;  // dash power/dir, turn moment, kick power/dir, move x/y, catch dir...
  bool has_b = false;   // dash/tackle: second argument present
  ViewWidth width = ViewWidth::kNormal;  // change_view
  std::optional<ViewQuality> quality;    // change_view
  std::string text;                      // say message, attentionto target, ...
};

// An init-time message from a client: `(init TEAM (version V) [(goalie)])`,
// `(reconnect TEAM UNUM)`, or the trainer's `(init (version V))`.
struct ClientInit {
  bool reconnect = false;
  std::string team;  // empty for the trainer
  double version = 3;
  bool goalie = false;
  int unum = 0;
};

struct TrainerCommand {
  enum class Kind {
    kStart,
    kChangeMode,
    kMoveBall,
    kMovePlayer,
    kLook,
    kEye,
    kEar,
    kRecover,
    kCheckBall,
    kTeamNames,
    kSay,
    kDone,
    kChangePlayerType,
  };
  Kind kind = Kind::kLook;
  std::string text;  // play mode, say message
  std::string team;  // kMovePlayer, kChangePlayerType
  int unum = 0;
  bool on = false;  // eye / ear
  double x = 0, y = 0;
  std::optional<double> angle;   // degrees
  std::optional<double> vx, vy;  // both or neither
  int player_type = 0;
};

}  // namespace mural::protocol

#endif  // MURAL_SIM_PROTOCOL_MESSAGES_H_
