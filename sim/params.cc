#include "sim/params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <variant>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/read_file.h"
#include "base/status_macros.h"

namespace mural::sim {
namespace {

using Field = std::variant<double ServerParams::*, bool ServerParams::*, int ServerParams::*>;

struct Entry {
  absl::string_view name;
  Field field;
};

#define MURAL_PARAM(name) \
  Entry { #name, &ServerParams::name }

// The one table of parameters, in alphabetical order.
const std::vector<Entry>& Table() {
  static const std::vector<Entry>* table = [] {
    auto* t = new std::vector<Entry>{
        MURAL_PARAM(audio_cut_dist),      MURAL_PARAM(back_dash_rate),
        MURAL_PARAM(ball_accel_max),      MURAL_PARAM(ball_decay),
        MURAL_PARAM(ball_rand),           MURAL_PARAM(ball_size),
        MURAL_PARAM(ball_speed_max),      MURAL_PARAM(catch_ban_cycle),
        MURAL_PARAM(catch_probability),   MURAL_PARAM(catchable_area_l),
        MURAL_PARAM(catchable_area_w),    MURAL_PARAM(coach),
        MURAL_PARAM(dash_angle_step),     MURAL_PARAM(dash_power_rate),
        MURAL_PARAM(drop_ball_time),      MURAL_PARAM(effort_dec),
        MURAL_PARAM(effort_dec_thr),      MURAL_PARAM(effort_inc),
        MURAL_PARAM(effort_inc_thr),      MURAL_PARAM(effort_init),
        MURAL_PARAM(effort_max),          MURAL_PARAM(effort_min),
        MURAL_PARAM(extra_stamina),       MURAL_PARAM(goal_width),
        MURAL_PARAM(goalie_max_moves),    MURAL_PARAM(inertia_moment),
        MURAL_PARAM(kick_power_rate),     MURAL_PARAM(kick_rand),
        MURAL_PARAM(kickable_margin),     MURAL_PARAM(max_dash_angle),
        MURAL_PARAM(max_dash_power),      MURAL_PARAM(max_observation_length),
        MURAL_PARAM(maxmoment),           MURAL_PARAM(maxneckang),
        MURAL_PARAM(maxneckmoment),       MURAL_PARAM(maxpower),
        MURAL_PARAM(min_dash_angle),      MURAL_PARAM(min_dash_power),
        MURAL_PARAM(minmoment),           MURAL_PARAM(minneckang),
        MURAL_PARAM(minneckmoment),       MURAL_PARAM(minpower),
        MURAL_PARAM(player_accel_max),    MURAL_PARAM(player_decay),
        MURAL_PARAM(player_rand),         MURAL_PARAM(player_size),
        MURAL_PARAM(player_speed_max),    MURAL_PARAM(port),
        MURAL_PARAM(quantize_step),       MURAL_PARAM(quantize_step_l),
        MURAL_PARAM(recover_dec),         MURAL_PARAM(recover_dec_thr),
        MURAL_PARAM(recover_init),        MURAL_PARAM(recover_min),
        MURAL_PARAM(send_step),           MURAL_PARAM(side_dash_rate),
        MURAL_PARAM(simulator_step),      MURAL_PARAM(stamina_capacity),
        MURAL_PARAM(stamina_inc_max),     MURAL_PARAM(stamina_max),
        MURAL_PARAM(synch_mode),          MURAL_PARAM(team_far_length),
        MURAL_PARAM(team_too_far_length), MURAL_PARAM(unum_far_length),
        MURAL_PARAM(unum_too_far_length), MURAL_PARAM(visible_angle),
        MURAL_PARAM(visible_distance),
    };
    std::sort(t->begin(), t->end(), [](const Entry& a, const Entry& b) { return a.name < b.name; });
    return t;
  }();
  return *table;
}

#undef MURAL_PARAM

double ValueOf(const ServerParams& p, const Entry& e) {
  if (auto* d = std::get_if<double ServerParams::*>(&e.field)) return p.*(*d);
  if (auto* b = std::get_if<bool ServerParams::*>(&e.field)) return (p.*(*b)) ? 1 : 0;
  return p.*(*std::get_if<int ServerParams::*>(&e.field));
}

const Entry* Find(absl::string_view name) {
  for (const Entry& e : Table()) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

}  // namespace

absl::Status ServerParams::Set(absl::string_view name, double value) {
  const Entry* e = Find(name);
  if (!e) return absl::NotFoundError(absl::StrCat("unknown parameter '", name, "'"));
  if (!std::isfinite(value)) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": value is not finite"));
  }
  if (auto* d = std::get_if<double ServerParams::*>(&e->field)) {
    this->*(*d) = value;
  } else if (auto* b = std::get_if<bool ServerParams::*>(&e->field)) {
    if (value != 0 && value != 1) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": expected 0 or 1"));
    }
    this->*(*b) = value != 0;
  } else {
    auto* i = std::get_if<int ServerParams::*>(&e->field);
    if (value != std::floor(value) || std::fabs(value) > 1e9) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": expected an integer"));
    }
    this->*(*i) = static_cast<int>(value);
  }
  return absl::OkStatus();
}

absl::Status ServerParams::Get(absl::string_view name, double* value) const {
  const Entry* e = Find(name);
  if (!e) return absl::NotFoundError(absl::StrCat("unknown parameter '", name, "'"));
  *value = ValueOf(*this, *e);
  return absl::OkStatus();
}

std::vector<std::pair<std::string, double>> ServerParams::Values() const {
  std::vector<std::pair<std::string, double>> out;
  for (const Entry& e : Table()) out.emplace_back(e.name, ValueOf(*this, e));
  return out;
}

ServerParams ServerParams::NoiseOff() {
  ServerParams p;
  p.ball_rand = 0;
  p.player_rand = 0;
  p.kick_rand = 0;
  return p;
}

std::vector<std::pair<const char*, double>> ServerParams::DefaultPlayerType() const {
  return PlayerTypeFields(DefaultType(*this), *this);
}

PlayerType DefaultType(const ServerParams& p) {
  PlayerType t;
  t.player_speed_max = p.player_speed_max;
  t.stamina_inc_max = p.stamina_inc_max;
  t.player_decay = p.player_decay;
  t.inertia_moment = p.inertia_moment;
  t.dash_power_rate = p.dash_power_rate;
  t.player_size = p.player_size;
  t.kickable_margin = p.kickable_margin;
  t.kick_rand = p.kick_rand;
  t.extra_stamina = p.extra_stamina;
  t.effort_max = p.effort_max;
  t.effort_min = p.effort_min;
  t.kick_power_rate = p.kick_power_rate;
  return t;
}

std::vector<PlayerType> DrawPlayerTypes(const ServerParams& p, uint64_t seed,
                                        const PlayerParams& pp) {
  std::mt19937 engine(static_cast<uint32_t>(seed));
  auto delta = [&engine](double min, double max) {
    if (min == max) return min;
    if (min > max) std::swap(min, max);
    return std::uniform_real_distribution<double>(min, max)(engine);
  };
  constexpr int kMaxTries = 1000;
  constexpr double kEps = 1e-10;
  std::vector<PlayerType> types;
  types.push_back(DefaultType(p));
  for (int id = 1; id < pp.player_types; ++id) {
    PlayerType t = DefaultType(p);
    bool accepted = false;
    for (int tries = 0; tries < kMaxTries && !accepted; ++tries) {
      t = DefaultType(p);
      double d = delta(pp.player_decay_delta_min, pp.player_decay_delta_max);
      t.player_decay = p.player_decay + d;
      t.inertia_moment = p.inertia_moment + d * pp.inertia_moment_delta_factor;
      d = delta(pp.new_dash_power_rate_delta_min, pp.new_dash_power_rate_delta_max);
      t.dash_power_rate = p.dash_power_rate + d;
      t.stamina_inc_max = p.stamina_inc_max + d * pp.new_stamina_inc_max_delta_factor;
      d = delta(pp.kickable_margin_delta_min, pp.kickable_margin_delta_max);
      t.kickable_margin = p.kickable_margin + d;
      t.kick_rand = p.kick_rand + d * pp.kick_rand_delta_factor;
      d = delta(pp.extra_stamina_delta_min, pp.extra_stamina_delta_max);
      t.extra_stamina = p.extra_stamina + d;
      t.effort_max = p.effort_max + d * pp.effort_max_delta_factor;
      t.effort_min = p.effort_min + d * pp.effort_min_delta_factor;
      t.catchable_area_l_stretch =
          delta(pp.catchable_area_l_stretch_min, pp.catchable_area_l_stretch_max);
      // A draw that leaves a parameter out of its domain is drawn again, as the server does.
      if (t.player_decay <= 0 || t.inertia_moment < 0 || t.dash_power_rate <= 0 ||
          t.stamina_inc_max <= 0 || t.kickable_margin <= 0 || t.kick_rand < 0 ||
          t.extra_stamina < 0 || t.effort_max <= 0 || t.effort_min <= 0) {
        continue;
      }
      const double top_speed =
          p.maxpower * t.dash_power_rate * t.effort_max / (1.0 - t.player_decay);
      accepted =
          pp.player_speed_max_min - kEps < top_speed && top_speed < t.player_speed_max + kEps;
    }
    if (!accepted) t = DefaultType(p);
    t.id = id;
    types.push_back(t);
  }
  return types;
}

std::vector<std::pair<const char*, double>> PlayerTypeFields(const PlayerType& t,
                                                             const ServerParams& p) {
  return {
      {"player_speed_max", t.player_speed_max},
      {"stamina_inc_max", t.stamina_inc_max},
      {"player_decay", t.player_decay},
      {"inertia_moment", t.inertia_moment},
      {"dash_power_rate", t.dash_power_rate},
      {"player_size", t.player_size},
      {"kickable_margin", t.kickable_margin},
      {"kick_rand", t.kick_rand},
      {"extra_stamina", t.extra_stamina},
      {"effort_max", t.effort_max},
      {"effort_min", t.effort_min},
      {"kick_power_rate", t.kick_power_rate},
      {"foul_detect_probability", t.foul_detect_probability},
      {"catchable_area_l_stretch", t.catchable_area_l_stretch},
      {"unum_far_length", p.unum_far_length},
      {"unum_too_far_length", p.unum_too_far_length},
      {"team_far_length", p.team_far_length},
      {"team_too_far_length", p.team_too_far_length},
      {"player_max_observation_length", p.max_observation_length},
      {"ball_vel_far_length", 20},
      {"ball_vel_too_far_length", 40},
      {"ball_max_observation_length", p.max_observation_length},
      {"flag_chg_far_length", 20},
      {"flag_chg_too_far_length", 40},
      {"flag_max_observation_length", p.max_observation_length},
      {"dist_noise_rate", 0.0125},
      {"focus_dist_noise_rate", 0.0125},
      {"land_dist_noise_rate", 0.00125},
      {"land_focus_dist_noise_rate", 0.00125},
  };
}

std::vector<std::string> ServerParams::Names() {
  std::vector<std::string> names;
  for (const Entry& e : Table()) names.emplace_back(e.name);
  return names;
}

absl::Status ServerParams::LoadConfigText(absl::string_view text, absl::string_view filename) {
  ServerParams updated = *this;  // all or nothing
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = line.substr(0, line.find('#'));
    line = absl::StripAsciiWhitespace(line);
    if (line.empty()) continue;
    auto where = [&] { return absl::StrCat(filename, ":", line_number, ": "); };
    absl::string_view name, value;
    if (size_t eq = line.find('='); eq != absl::string_view::npos) {
      name = absl::StripAsciiWhitespace(line.substr(0, eq));
      value = absl::StripAsciiWhitespace(line.substr(eq + 1));
    } else {
      std::vector<absl::string_view> parts = absl::StrSplit(line, ' ', absl::SkipEmpty());
      if (parts.size() != 2) {
        return absl::InvalidArgumentError(absl::StrCat(where(), "expected NAME = VALUE"));
      }
      name = parts[0];
      value = parts[1];
    }
    absl::ConsumePrefix(&name, "server::");
    double v = 0;
    if (value == "true" || value == "on") {
      v = 1;
    } else if (value == "false" || value == "off") {
      v = 0;
    } else {
      auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
      if (ec != std::errc() || end != value.data() + value.size()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where(), "'", value, "' is not a number for ", name));
      }
    }
    if (absl::Status s = updated.Set(name, v); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat(where(), s.message()));
    }
  }
  *this = updated;
  return absl::OkStatus();
}

absl::Status ServerParams::LoadConfig(const std::string& path) {
  MURAL_ASSIGN_OR_RETURN(const std::string text, ReadSmallFile(path));
  return LoadConfigText(text, path);
}

}  // namespace mural::sim
