#include "sim/game_log.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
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

// A slot no client holds, as the server writes its disabled Player: state 0, the default
// type, parked at (-+3 unum, -37) at rest, full stamina, normal view, nothing counted.
void AppendAbsentPlayer(protocol::Side side, int unum, const ServerParams& params,
                        std::string* out) {
  const bool left = side == protocol::Side::kLeft;
  absl::StrAppend(out, " ((", left ? "l" : "r", " ", unum, ") 0 0");
  Num(out, left ? -3.0 * unum : 3.0 * unum);
  Num(out, -37);
  out->append(" 0 0 0 0 (v h");
  Num(out, Round(params.visible_angle, kAngleStep));
  out->append(") (s");
  Num(out, params.stamina_max);
  Num(out, params.effort_init);
  Num(out, params.recover_init);
  Num(out, params.stamina_capacity);
  out->append(") (c 0 0 0 0 0 0 0 0 0 0 0))");
}

}  // namespace

bool IsRcssServerParam(absl::string_view name) {
  // rcssserver 19's server parameters (ServerParam::addParams): the names its logger writes.
  static const auto* const kNames =
      new absl::flat_hash_set<absl::string_view>({"audio_cut_dist",
                                                  "auto_mode",
                                                  "back_dash_rate",
                                                  "back_passes",
                                                  "ball_accel_max",
                                                  "ball_decay",
                                                  "ball_rand",
                                                  "ball_size",
                                                  "ball_speed_max",
                                                  "ball_stuck_area",
                                                  "ball_weight",
                                                  "catch_ban_cycle",
                                                  "catch_probability",
                                                  "catchable_area_l",
                                                  "catchable_area_w",
                                                  "ckick_margin",
                                                  "clang_advice_win",
                                                  "clang_define_win",
                                                  "clang_del_win",
                                                  "clang_info_win",
                                                  "clang_mess_delay",
                                                  "clang_mess_per_cycle",
                                                  "clang_meta_win",
                                                  "clang_rule_win",
                                                  "clang_win_size",
                                                  "coach",
                                                  "coach_msg_file",
                                                  "coach_port",
                                                  "coach_w_referee",
                                                  "connect_wait",
                                                  "control_radius",
                                                  "dash_angle_step",
                                                  "dash_power_rate",
                                                  "dist_noise_rate",
                                                  "drop_ball_time",
                                                  "effort_dec",
                                                  "effort_dec_thr",
                                                  "effort_inc",
                                                  "effort_inc_thr",
                                                  "effort_init",
                                                  "effort_min",
                                                  "extra_half_time",
                                                  "extra_stamina",
                                                  "fixed_teamname_l",
                                                  "fixed_teamname_r",
                                                  "focus_dist_noise_rate",
                                                  "forbid_kick_off_offside",
                                                  "foul_cycles",
                                                  "foul_detect_probability",
                                                  "foul_exponent",
                                                  "free_kick_faults",
                                                  "freeform_send_period",
                                                  "freeform_wait_period",
                                                  "fullstate_l",
                                                  "fullstate_r",
                                                  "game_log_compression",
                                                  "game_log_dated",
                                                  "game_log_dir",
                                                  "game_log_fixed",
                                                  "game_log_fixed_name",
                                                  "game_log_version",
                                                  "game_logging",
                                                  "game_over_wait",
                                                  "goal_width",
                                                  "goalie_max_moves",
                                                  "golden_goal",
                                                  "half_time",
                                                  "hear_decay",
                                                  "hear_inc",
                                                  "hear_max",
                                                  "illegal_defense_dist_x",
                                                  "illegal_defense_duration",
                                                  "illegal_defense_number",
                                                  "illegal_defense_width",
                                                  "inertia_moment",
                                                  "keepaway",
                                                  "keepaway_length",
                                                  "keepaway_log_dated",
                                                  "keepaway_log_dir",
                                                  "keepaway_log_fixed",
                                                  "keepaway_log_fixed_name",
                                                  "keepaway_logging",
                                                  "keepaway_start",
                                                  "keepaway_width",
                                                  "kick_off_wait",
                                                  "kick_power_rate",
                                                  "kick_rand",
                                                  "kick_rand_factor_l",
                                                  "kick_rand_factor_r",
                                                  "kickable_margin",
                                                  "land_dist_noise_rate",
                                                  "land_focus_dist_noise_rate",
                                                  "landmark_file",
                                                  "log_date_format",
                                                  "log_times",
                                                  "max_back_tackle_power",
                                                  "max_catch_angle",
                                                  "max_dash_angle",
                                                  "max_dash_power",
                                                  "max_goal_kicks",
                                                  "max_monitors",
                                                  "max_tackle_power",
                                                  "maxmoment",
                                                  "maxneckang",
                                                  "maxneckmoment",
                                                  "maxpower",
                                                  "min_catch_angle",
                                                  "min_dash_angle",
                                                  "min_dash_power",
                                                  "minmoment",
                                                  "minneckang",
                                                  "minneckmoment",
                                                  "minpower",
                                                  "nr_extra_halfs",
                                                  "nr_normal_halfs",
                                                  "offside_active_area_size",
                                                  "offside_kick_margin",
                                                  "olcoach_port",
                                                  "old_coach_hear",
                                                  "pen_allow_mult_kicks",
                                                  "pen_before_setup_wait",
                                                  "pen_coach_moves_players",
                                                  "pen_dist_x",
                                                  "pen_max_extra_kicks",
                                                  "pen_max_goalie_dist_x",
                                                  "pen_nr_kicks",
                                                  "pen_random_winner",
                                                  "pen_ready_wait",
                                                  "pen_setup_wait",
                                                  "pen_taken_wait",
                                                  "penalty_shoot_outs",
                                                  "player_accel_max",
                                                  "player_decay",
                                                  "player_rand",
                                                  "player_size",
                                                  "player_speed_max",
                                                  "player_speed_max_min",
                                                  "player_weight",
                                                  "point_to_ban",
                                                  "point_to_duration",
                                                  "port",
                                                  "prand_factor_l",
                                                  "prand_factor_r",
                                                  "profile",
                                                  "proper_goal_kicks",
                                                  "quantize_step",
                                                  "quantize_step_l",
                                                  "record_messages",
                                                  "recover_dec",
                                                  "recover_dec_thr",
                                                  "recover_init",
                                                  "recover_min",
                                                  "recv_step",
                                                  "red_card_probability",
                                                  "say_coach_cnt_max",
                                                  "say_coach_msg_size",
                                                  "say_msg_size",
                                                  "send_comms",
                                                  "send_step",
                                                  "send_vi_step",
                                                  "sense_body_step",
                                                  "side_dash_rate",
                                                  "simulator_step",
                                                  "slow_down_factor",
                                                  "slowness_on_top_for_left_team",
                                                  "slowness_on_top_for_right_team",
                                                  "stamina_capacity",
                                                  "stamina_inc_max",
                                                  "stamina_max",
                                                  "start_goal_l",
                                                  "start_goal_r",
                                                  "stopped_ball_vel",
                                                  "synch_micro_sleep",
                                                  "synch_mode",
                                                  "synch_offset",
                                                  "synch_see_offset",
                                                  "tackle_back_dist",
                                                  "tackle_cycles",
                                                  "tackle_dist",
                                                  "tackle_exponent",
                                                  "tackle_power_rate",
                                                  "tackle_rand_factor",
                                                  "tackle_width",
                                                  "team_actuator_noise",
                                                  "team_l_start",
                                                  "team_r_start",
                                                  "text_log_compression",
                                                  "text_log_dated",
                                                  "text_log_dir",
                                                  "text_log_fixed",
                                                  "text_log_fixed_name",
                                                  "text_logging",
                                                  "use_offside",
                                                  "verbose",
                                                  "visible_angle",
                                                  "visible_distance",
                                                  "wind_ang",
                                                  "wind_dir",
                                                  "wind_force",
                                                  "wind_none",
                                                  "wind_rand",
                                                  "wind_random"});
  return kNames->contains(name);
}

std::string FormatServerParamLine(const ServerParams& params) {
  // The server's names only, in its (alphabetical) order; ours that are player-type fields
  // (effort_max, the v18 observation lengths) go in the player_type line instead.
  std::vector<std::pair<std::string, double>> values = params.Values();
  std::sort(values.begin(), values.end());
  std::string line = "(server_param ";
  for (const auto& [name, v] : values) {
    if (IsRcssServerParam(name)) Param(&line, name.c_str(), v);
  }
  line.push_back(')');
  return line;
}

std::string FormatPlayerParamLine(uint64_t random_seed, int player_types) {
  // rcssserver's 29 player parameters in its (alphabetical) order, with our values where
  // they differ from its defaults: no substitutions by an online coach, and the default type
  // may repeat (players keep type 0 until the trainer changes it; rcssserver instead gives
  // every unchanged player a random type at the first kick-off), as our server tells its
  // clients.
  std::string line = "(player_param ";
  const std::pair<const char*, double> fields[] = {
      {"allow_mult_default_type", 1},
      {"catchable_area_l_stretch_max", 1.3},
      {"catchable_area_l_stretch_min", 1},
      {"dash_power_rate_delta_max", 0},
      {"dash_power_rate_delta_min", 0},
      {"effort_max_delta_factor", -0.004},
      {"effort_min_delta_factor", -0.004},
      {"extra_stamina_delta_max", 50},
      {"extra_stamina_delta_min", 0},
      {"foul_detect_probability_delta_factor", 0},
      {"inertia_moment_delta_factor", 25},
      {"kick_power_rate_delta_max", 0},
      {"kick_power_rate_delta_min", 0},
      {"kick_rand_delta_factor", 1},
      {"kickable_margin_delta_max", 0.1},
      {"kickable_margin_delta_min", -0.1},
      {"new_dash_power_rate_delta_max", 0.0008},
      {"new_dash_power_rate_delta_min", -0.0012},
      {"new_stamina_inc_max_delta_factor", -6000},
      {"player_decay_delta_max", 0.1},
      {"player_decay_delta_min", -0.1},
      {"player_size_delta_factor", -100},
      {"player_speed_max_delta_max", 0},
      {"player_speed_max_delta_min", 0},
      {"player_types", static_cast<double>(player_types)},
      {"pt_max", 1},
  };
  for (const auto& [name, v] : fields) Param(&line, name, v);
  // rcssserver's random_seed is an int (PlayerParam::M_random_seed), and readers of its
  // player_param take it as one: our 64-bit seed mod 2^31, as the {int_seed} of a
  // --soccer-server line gives rcssserver.
  absl::StrAppend(&line, "(random_seed ", random_seed % 2147483648ULL, ")");
  Param(&line, "stamina_inc_max_delta_factor", 0);
  Param(&line, "subs_max", 0);
  line.push_back(')');
  return line;
}

std::string FormatPlayerTypeLine(const ServerParams& p) {
  return FormatPlayerTypeLine(p, DefaultType(p));
}

std::string FormatPlayerTypeLine(const ServerParams& p, const PlayerType& type) {
  // rcssserver 19's 30 fields, in its order.
  return PlayerTypeText(type, p, PlayerTypeFields(type, p).size());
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

  // All 22 of the server's player slots, left 1..11 then right 1..11, connected or not:
  // rcssmonitor and soccerwindow2 reject a show with fewer ("Illegal player info").
  const PlayerState* slots[2][11] = {};
  for (size_t i = 0; i < world.num_players(); ++i) {
    const PlayerState& p = world.player(static_cast<int>(i));
    if (p.unum >= 1 && p.unum <= 11)
      slots[p.side == protocol::Side::kRight ? 1 : 0][p.unum - 1] = &p;
  }
  const ServerParams& params = world.params();
  for (int side = 0; side < 2; ++side) {
    for (int unum = 1; unum <= 11; ++unum) {
      if (const PlayerState* p = slots[side][unum - 1]) {
        AppendPlayer(*p, params.visible_angle, &line);
      } else {
        AppendAbsentPlayer(side == 0 ? protocol::Side::kLeft : protocol::Side::kRight, unum, params,
                           &line);
      }
    }
  }
  line.push_back(')');
  return line;
}

absl::StatusOr<std::unique_ptr<GameLogWriter>> GameLogWriter::Open(const std::string& path,
                                                                   const ServerParams& params,
                                                                   const Options& options) {
  std::unique_ptr<GameLogWriter> w(new GameLogWriter(path, options));
  errno = 0;
  w->out_.open(path, std::ios::out | std::ios::binary | std::ios::trunc);
  if (!w->out_.is_open()) {
    // The system's reason gives the code: ENOENT NOT_FOUND, EACCES PERMISSION_DENIED, ...
    const int err = errno;
    return absl::Status(err ? absl::ErrnoToStatusCode(err) : absl::StatusCode::kUnknown,
                        absl::StrCat("cannot create game log '", path,
                                     "': ", err ? std::strerror(err) : "open failed"));
  }
  std::vector<PlayerType> types = options.player_types;
  if (types.empty()) types.push_back(DefaultType(params));
  std::string header = absl::StrCat(
      "ULG5\n", FormatServerParamLine(params), "\n",
      FormatPlayerParamLine(options.random_seed, static_cast<int>(types.size())), "\n");
  for (const PlayerType& t : types) absl::StrAppend(&header, FormatPlayerTypeLine(params, t), "\n");
  MURAL_RETURN_IF_ERROR(w->Write(header));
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
  // As rcssserver's logger: nothing before kick-off, time_over once.
  const PlayMode mode = world.play_mode();
  if (mode == PlayMode::kBeforeKickOff) return absl::OkStatus();
  if (mode == PlayMode::kTimeOver && wrote_play_mode_ && last_play_mode_ == PlayMode::kTimeOver) {
    return absl::OkStatus();
  }
  std::string text;
  if (!wrote_play_mode_ || mode != last_play_mode_) {
    wrote_play_mode_ = true;
    last_play_mode_ = mode;
    absl::StrAppend(&text, FormatPlayModeLine(world.time(), mode), "\n");
  }
  // A team line when a name or the score changed (none while there is neither a name nor a
  // goal, as the server's start from "" and 0).
  auto [left, right] = TeamNames(world);
  if (left != last_left_ || right != last_right_ || world.score_left() != last_score_left_ ||
      world.score_right() != last_score_right_) {
    last_left_ = std::move(left);
    last_right_ = std::move(right);
    last_score_left_ = world.score_left();
    last_score_right_ = world.score_right();
    absl::StrAppend(
        &text,
        FormatTeamLine(world.time(), last_left_, last_right_, last_score_left_, last_score_right_),
        "\n");
  }
  absl::StrAppend(&text, FormatShowLine(world), "\n");
  last_time_ = world.time();
  const absl::Status s = Write(text);
  if (s.ok()) ++shows_written_;
  return s;
}

std::string FormatResultLine(int time, absl::Time start, absl::TimeZone zone,
                             const std::string& left, const std::string& right, int score_left,
                             int score_right) {
  const auto side = [](const std::string& name, int score) {
    return name.empty() ? std::string("null") : absl::StrCat(name, "_", score);
  };
  return absl::StrCat("(msg ", time, " 1 \"(result ", absl::FormatTime("%Y%m%d%H%M", start, zone),
                      " ", side(left, score_left), "-vs-", side(right, score_right), ")\")");
}

absl::Status GameLogWriter::Close() {
  if (closed_) return absl::OkStatus();
  closed_ = true;
  // The server ends every log with the game's result, on the message board.
  const absl::Status result =
      Write(absl::StrCat(FormatResultLine(last_time_, options_.start, options_.zone, last_left_,
                                          last_right_, last_score_left_, last_score_right_),
                         "\n"));
  out_.flush();
  const bool flushed = static_cast<bool>(out_);
  out_.close();
  if (!result.ok() || !flushed || out_.fail()) {
    return absl::DataLossError(absl::StrCat("cannot write game log '", path_, "'"));
  }
  return absl::OkStatus();
}

}  // namespace mural::sim
