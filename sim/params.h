// Soccer Server parameters with the defaults of rcssserver 19.0.0 (facts sheet §2), for the
// rules this simulator implements. Every parameter is registered once, with its name as
// in server.conf, so that it can be overridden from a file or by name from code.
//
//   ServerParams p;                          // defaults
//   MURAL_RETURN_IF_ERROR(p.Set("ball_rand", 0));
//   MURAL_RETURN_IF_ERROR(p.LoadConfig("server.conf"));   // "server::ball_decay = 0.94"
#ifndef MURAL_SIM_PARAMS_H_
#define MURAL_SIM_PARAMS_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace mural::sim {

struct ServerParams {
  // Objects and actuators.
  double ball_size = 0.085;
  double ball_decay = 0.94;
  double ball_rand = 0.05;
  double ball_speed_max = 3.0;
  double ball_accel_max = 2.7;
  double player_size = 0.3;
  double player_decay = 0.4;
  double player_rand = 0.1;
  double player_speed_max = 1.05;
  double player_accel_max = 1.0;
  double inertia_moment = 5.0;
  double dash_power_rate = 0.006;
  double kick_power_rate = 0.027;
  double kickable_margin = 0.7;
  double kick_rand = 0.1;
  double stamina_max = 8000;
  double stamina_inc_max = 45;
  double stamina_capacity = 130600;  // < 0 disables the capacity limit
  double extra_stamina = 50;
  double recover_init = 1.0;
  double recover_dec_thr = 0.3;
  double recover_dec = 0.002;
  double recover_min = 0.5;
  double effort_init = 1.0;
  double effort_dec_thr = 0.3;
  double effort_dec = 0.005;
  double effort_min = 0.6;
  double effort_max = 1.0;
  double effort_inc_thr = 0.6;
  double effort_inc = 0.01;
  double maxpower = 100;
  double minpower = -100;
  double max_dash_power = 100;
  double min_dash_power = 0;
  double max_dash_angle = 180;
  double min_dash_angle = -180;
  double dash_angle_step = 1;
  double side_dash_rate = 0.4;
  double back_dash_rate = 0.7;
  double maxmoment = 180;
  double minmoment = -180;
  double maxneckmoment = 180;
  double minneckmoment = -180;
  double maxneckang = 90;
  double minneckang = -90;
  double visible_angle = 90;
  double visible_distance = 3.0;
  double quantize_step = 0.1;
  double quantize_step_l = 0.01;
  double catchable_area_l = 1.2;
  double catchable_area_w = 1.0;
  double catch_probability = 1.0;
  double catch_ban_cycle = 5;
  double goalie_max_moves = 2;
  double goal_width = 14.02;
  double audio_cut_dist = 50;
  // Observation limits of the classic (v < 18) visual sensor.
  double unum_far_length = 20;
  double unum_too_far_length = 40;
  double team_far_length = 40;
  double team_too_far_length = 60;
  double max_observation_length = 125.096;  // sqrt(105^2 + 68^2): the whole pitch
  // Timing (milliseconds).
  double simulator_step = 100;
  double send_step = 150;
  double drop_ball_time = 100;  // cycles; 0 disables
  bool synch_mode = false;
  bool coach = true;  // trainer allowed
  int port = 6000;

  // The defaults with every noise source off (ball_rand, player_rand, kick_rand = 0), as
  // the reference traces were recorded.
  static ServerParams NoiseOff();

  absl::Status Set(absl::string_view name, double value);
  absl::Status Get(absl::string_view name, double* value) const;

  // Reads "server::name = value" lines ("name = value" and "name value" too); '#' starts
  // a comment. An unknown name or bad value is an error naming FILE:LINE; nothing is
  // changed then. The file is read with ReadSmallFile (base/read_file.h) and its errors.
  absl::Status LoadConfig(const std::string& path);
  absl::Status LoadConfigText(absl::string_view text, absl::string_view filename);

  // Every registered name, in alphabetical order (for server_param messages and --help).
  static std::vector<std::string> Names();

  // The default player type (id 0) as rcssserver 19's player_type message lists it: its 29
  // fields after the id, in the server's order (the first 14 those of protocol version 14,
  // then v18's observation lengths, then v19's noise rates). From these parameters; what
  // the world does not model (foul detection, the catch stretch, the noise rates) at the
  // server's defaults.
  std::vector<std::pair<const char*, double>> DefaultPlayerType() const;
  // Every parameter with its value (booleans as 0 and 1), in the order of Names().
  std::vector<std::pair<std::string, double>> Values() const;
};

// A heterogeneous player type (facts §2.3): what differs from player to player. Type 0 has
// the server's parameters; the server draws the others from its seed.
struct PlayerType {
  int id = 0;
  double player_speed_max = 1.05, stamina_inc_max = 45, player_decay = 0.4, inertia_moment = 5;
  double dash_power_rate = 0.006, player_size = 0.3, kickable_margin = 0.7, kick_rand = 0.1;
  double extra_stamina = 50, effort_max = 1, effort_min = 0.6, kick_power_rate = 0.027;
  double foul_detect_probability = 0.5, catchable_area_l_stretch = 1;
  friend bool operator==(const PlayerType&, const PlayerType&) = default;
};

// rcssserver 19's player_param ranges (facts §2.3): each random type draws one delta per
// trade-off, uniformly in [min, max]; a range with min == max draws nothing.
struct PlayerParams {
  int player_types = 18;
  double player_decay_delta_min = -0.1, player_decay_delta_max = 0.1;
  double inertia_moment_delta_factor = 25;
  double new_dash_power_rate_delta_min = -0.0012, new_dash_power_rate_delta_max = 0.0008;
  double new_stamina_inc_max_delta_factor = -6000;
  double kickable_margin_delta_min = -0.1, kickable_margin_delta_max = 0.1;
  double kick_rand_delta_factor = 1;
  double extra_stamina_delta_min = 0, extra_stamina_delta_max = 50;
  double effort_max_delta_factor = -0.004, effort_min_delta_factor = -0.004;
  double catchable_area_l_stretch_min = 1, catchable_area_l_stretch_max = 1.3;
  double player_speed_max_min = 0.75;
};

// Type 0: the server's own parameters.
PlayerType DefaultType(const ServerParams& p);

// The server's player_types types: id 0 the default, ids 1.. drawn as rcssserver 19's
// HeteroPlayer draws them. A std::mt19937 seeded with `seed` gives, per type and in this
// order, the deltas of player_decay (inertia_moment follows), new_dash_power_rate
// (stamina_inc_max follows), kickable_margin (kick_rand follows), extra_stamina (effort_max
// and effort_min follow) and the catch stretch, each from std::uniform_real_distribution.
// A type whose top speed 100 * dash_power_rate * effort_max / (1 - player_decay) falls
// outside (player_speed_max_min, player_speed_max) (1e-10 either side) is drawn again; after
// 1,000 tries it keeps the defaults. The same seed gives the same types, whatever else
// the server draws: the generator is the types' own.
std::vector<PlayerType> DrawPlayerTypes(const ServerParams& p, uint64_t seed,
                                        const PlayerParams& pp = PlayerParams());

// A type's 29 fields after the id, in rcssserver 19's player_type order (the first 14
// those of protocol version 14), with the observation lengths and noise rates from `p`.
std::vector<std::pair<const char*, double>> PlayerTypeFields(const PlayerType& t,
                                                             const ServerParams& p);

}  // namespace mural::sim

#endif  // MURAL_SIM_PARAMS_H_
