#include "sim/game_log.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "sim/protocol/codec.h"

namespace mural::sim {
namespace {

// rcssserver's monitor serializer rounds positions and velocities to this step...
constexpr double kPosStep = 0.0001;
// ...and angles, in degrees, to this one.
constexpr double kAngleStep = 0.001;

// Player state bits of the server (its types.h).
constexpr unsigned kStand = 0x1;
constexpr unsigned kKick = 0x2;
constexpr unsigned kGoalie = 0x8;
constexpr unsigned kBallCollide = 0x400;
constexpr unsigned kPlayerCollide = 0x800;

double Round(double v, double step) { return std::rint(v / step) * step; }

// " " then the number as the server prints it.
void Num(std::string* out, double v) {
  out->push_back(' ');
  protocol::AppendNumber(v, out);
}

// "(name value)", as the server's parameter messages.
void Param(std::string* out, const char* name, double v) {
  absl::StrAppend(out, "(", name, " ");
  protocol::AppendNumber(v, out);
  out->push_back(')');
}

// The state as a C++ stream prints it with std::hex and std::showbase: "0" for zero.
std::string Hex(unsigned v) {
  if (v == 0) return "0";
  char buf[16];
  const int n = std::snprintf(buf, sizeof buf, "0x%x", v);
  return std::string(buf, static_cast<size_t>(n));
}

double ViewWidthDegrees(protocol::ViewWidth w, double visible_angle) {
  switch (w) {
    case protocol::ViewWidth::kNarrow:
      return visible_angle / 2;
    case protocol::ViewWidth::kNormal:
      return visible_angle;
    case protocol::ViewWidth::kWide:
      return visible_angle * 2;
  }
  return visible_angle;
}

// Team names as World's players carry them: the first team to connect plays left.
std::pair<std::string, std::string> TeamNames(const World& world) {
  std::string left, right;
  for (size_t i = 0; i < world.num_players(); ++i) {
    const PlayerState& p = world.player(static_cast<int>(i));
    std::string& name = p.side == protocol::Side::kLeft ? left : right;
    if (name.empty()) name = p.team;
  }
  return {left, right};
}

void AppendPlayer(const PlayerState& p, double visible_angle, std::string* out) {
  unsigned state = kStand;
  if (p.goalie) state |= kGoalie;
  if (p.kicked_last_step) state |= kKick;
  if (p.collided_ball) state |= kBallCollide;
  if (p.collided_player) state |= kPlayerCollide;

  absl::StrAppend(out, " ((", p.side == protocol::Side::kLeft ? "l" : "r", " ", p.unum, ")");
  absl::StrAppend(out, " 0 ", Hex(state));  // player type 0: the default type
  Num(out, Round(p.pos.x(), kPosStep));
  Num(out, Round(p.pos.y(), kPosStep));
  Num(out, Round(p.vel.x(), kPosStep));
  Num(out, Round(p.vel.y(), kPosStep));
  Num(out, Round(Rad2Deg(p.body), kAngleStep));
  Num(out, Round(Rad2Deg(p.neck), kAngleStep));
  // No arm fields: the server writes them only while the player points.
  absl::StrAppend(out, " (v ", p.view_quality == protocol::ViewQuality::kHigh ? "h" : "l");
  Num(out, Round(ViewWidthDegrees(p.view_width, visible_angle), kAngleStep));
  out->append(") (s");
  Num(out, p.stamina);
  Num(out, p.effort);
  Num(out, p.recovery);
  Num(out, p.capacity);
  out->push_back(')');
  // No focus field: the server writes it only while the player attends to someone.
  // Counters in the server's order; tackle, pointto and attentionto are not kept by World.
  absl::StrAppend(out, " (c ", p.kick_count, " ", p.dash_count, " ", p.turn_count, " ",
                  p.catch_count, " ", p.move_count, " ", p.turn_neck_count, " ",
                  p.change_view_count, " ", p.say_count, " 0 0 0))");
}

}  // namespace

std::string FormatServerParamLine(const ServerParams& params) {
  std::string line = "(server_param ";
  for (const auto& [name, v] : params.Values()) Param(&line, name.c_str(), v);
  line.push_back(')');
  return line;
}

std::string FormatPlayerParamLine() {
  // One player type: World has no heterogeneous players.
  return "(player_param (player_types 1))";
}

std::string FormatPlayerTypeLine(const ServerParams& p) {
  // The default type (id 0) is the server parameters themselves; the keys are the
  // server's, in its order.
  std::string line = "(player_type (id 0)";
  Param(&line, "player_speed_max", p.player_speed_max);
  Param(&line, "stamina_inc_max", p.stamina_inc_max);
  Param(&line, "player_decay", p.player_decay);
  Param(&line, "inertia_moment", p.inertia_moment);
  Param(&line, "dash_power_rate", p.dash_power_rate);
  Param(&line, "player_size", p.player_size);
  Param(&line, "kickable_margin", p.kickable_margin);
  Param(&line, "kick_rand", p.kick_rand);
  Param(&line, "extra_stamina", p.extra_stamina);
  Param(&line, "effort_max", p.effort_max);
  Param(&line, "effort_min", p.effort_min);
  Param(&line, "kick_power_rate", p.kick_power_rate);
  line.push_back(')');
  return line;
}

std::string FormatPlayModeLine(int time, PlayMode mode) {
  return absl::StrCat("(playmode ", time, " ", PlayModeName(mode), ")");
}

std::string FormatTeamLine(int time, const std::string& left, const std::string& right,
                           int score_left, int score_right) {
  return absl::StrCat("(team ", time, " ", left.empty() ? "null" : left, " ",
                      right.empty() ? "null" : right, " ", score_left, " ", score_right, ")");
}

std::string FormatShowLine(const World& world) {
  std::string line = absl::StrCat("(show ", world.time(), " ((b)");
  const BallState& b = world.ball();
  Num(&line, Round(b.pos.x(), kPosStep));
  Num(&line, Round(b.pos.y(), kPosStep));
  Num(&line, Round(b.vel.x(), kPosStep));
  Num(&line, Round(b.vel.y(), kPosStep));
  line.push_back(')');

  // Left team then right, each by uniform number, as the server's player table.
  std::vector<int> order(world.num_players());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&world](int a, int b) {
    const PlayerState& pa = world.player(a);
    const PlayerState& pb = world.player(b);
    const bool ra = pa.side == protocol::Side::kRight, rb = pb.side == protocol::Side::kRight;
    if (ra != rb) return !ra;
    return pa.unum < pb.unum;
  });
  const double visible_angle = world.params().visible_angle;
  for (int id : order) AppendPlayer(world.player(id), visible_angle, &line);
  line.push_back(')');
  return line;
}

absl::StatusOr<std::unique_ptr<GameLogWriter>> GameLogWriter::Open(const std::string& path,
                                                                   const ServerParams& params) {
  std::unique_ptr<GameLogWriter> w(new GameLogWriter(path));
  errno = 0;
  w->out_.open(path, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!w->out_.is_open()) {
    // The system's reason gives the code: ENOENT NOT_FOUND, EACCES PERMISSION_DENIED, ...
    const int err = errno;
    return absl::Status(err ? absl::ErrnoToStatusCode(err) : absl::StatusCode::kUnknown,
                        absl::StrCat("cannot create game log '", path,
                                     "': ", err ? std::strerror(err) : "open failed"));
  }
  MURAL_RETURN_IF_ERROR(
      w->Write(absl::StrCat("ULG5\n", FormatServerParamLine(params), "\n", FormatPlayerParamLine(),
                            "\n", FormatPlayerTypeLine(params), "\n")));
  return w;
}

// A writer dropped without Close (an error path) still flushes what it has; a failure here
// has no one to tell, and the caller that wanted to know calls Close itself.
GameLogWriter::~GameLogWriter() { (void)Close(); }

absl::Status GameLogWriter::Write(const std::string& text) {
  out_.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out_) return absl::DataLossError(absl::StrCat("cannot write game log '", path_, "'"));
  return absl::OkStatus();
}

absl::Status GameLogWriter::Append(const World& world) {
  if (closed_) {
    return absl::FailedPreconditionError(absl::StrCat("game log '", path_, "' is closed"));
  }
  std::string text;
  if (!wrote_play_mode_ || world.play_mode() != last_play_mode_) {
    wrote_play_mode_ = true;
    last_play_mode_ = world.play_mode();
    absl::StrAppend(&text, FormatPlayModeLine(world.time(), last_play_mode_), "\n");
  }
  auto [left, right] = TeamNames(world);
  if (left != last_left_ || right != last_right_) {
    last_left_ = std::move(left);
    last_right_ = std::move(right);
    absl::StrAppend(&text,
                    FormatTeamLine(world.time(), last_left_, last_right_, world.score_left(),
                                   world.score_right()),
                    "\n");
  }
  absl::StrAppend(&text, FormatShowLine(world), "\n");
  const absl::Status s = Write(text);
  if (s.ok()) ++shows_written_;
  return s;
}

absl::Status GameLogWriter::Close() {
  if (closed_) return absl::OkStatus();
  closed_ = true;
  out_.flush();
  const bool flushed = static_cast<bool>(out_);
  out_.close();
  if (!flushed || out_.fail()) {
    return absl::DataLossError(absl::StrCat("cannot write game log '", path_, "'"));
  }
  return absl::OkStatus();
}

}  // namespace mural::sim
