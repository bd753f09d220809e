#include "experiment/spec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "base/random.h"
#include "base/read_file.h"
#include "base/status_macros.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/message.h"
#include "google/protobuf/text_format.h"
#include "plans/parser.h"

namespace mural::experiment {
namespace {

class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, int column, const std::string& message) override {
    if (!set_) {
      line_ = line + 1;  // the parser counts from 0
      column_ = column + 1;
      message_ = message;
      set_ = true;
    }
  }
  bool set_ = false;
  int line_ = 0, column_ = 0;
  std::string message_;
};

// splitmix64 (base/random.h) over the scenario's coordinates: the same on every platform.
uint64_t Mix(uint64_t z) { return SplitMix64(z); }

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}
  double Uniform(double lo, double hi) {
    state_ = Mix(state_);
    return lo + (hi - lo) * UnitInterval(state_);
  }
  uint64_t Next() { return state_ = Mix(state_); }

 private:
  uint64_t state_;
};

// Every double (or float) of `m` and of the messages in it, by reflection so that a field
// added to experiment.proto is checked too: "team[0] (role A) pose.x is not a finite number".
void CheckFinite(const google::protobuf::Message& m, const std::string& prefix,
                 const std::function<void(std::string)>& error) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Reflection& r = *m.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  r.ListFields(m, &fields);  // the fields that are set: a NaN or an infinity is never default
  const std::string sep = prefix.empty() ? "" : (prefix.back() == ')' ? " " : ".");
  for (const FieldDescriptor* f : fields) {
    const std::string name = absl::StrCat(prefix, sep, f->name());
    const int n = f->is_repeated() ? r.FieldSize(m, f) : 1;
    for (int i = 0; i < n; ++i) {
      const std::string at = f->is_repeated() ? absl::StrCat(name, "[", i, "]") : name;
      double v = 0;
      switch (f->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          v = f->is_repeated() ? r.GetRepeatedDouble(m, f, i) : r.GetDouble(m, f);
          break;
        case FieldDescriptor::CPPTYPE_FLOAT:
          v = f->is_repeated() ? r.GetRepeatedFloat(m, f, i) : r.GetFloat(m, f);
          break;
        case FieldDescriptor::CPPTYPE_MESSAGE: {
          const google::protobuf::Message& sub =
              f->is_repeated() ? r.GetRepeatedMessage(m, f, i) : r.GetMessage(m, f);
          // A team entry is known by its role.
          const FieldDescriptor* role = sub.GetDescriptor()->FindFieldByName("role");
          const bool named = f->is_repeated() && role != nullptr &&
                             role->cpp_type() == FieldDescriptor::CPPTYPE_STRING &&
                             !role->is_repeated();
          CheckFinite(
              sub,
              named ? absl::StrCat(at, " (role ", sub.GetReflection()->GetString(sub, role), ")")
                    : at,
              error);
          continue;
        }
        default:
          continue;
      }
      if (!std::isfinite(v)) error(absl::StrCat(at, " is not a finite number (", v, ")"));
    }
  }
}

}  // namespace

absl::StatusOr<mural::v1::ExperimentSpec> ParseSpec(const std::string& text,
                                                    const std::string& filename) {
  mural::v1::ExperimentSpec spec;
  google::protobuf::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &spec)) {
    return absl::InvalidArgumentError(absl::StrCat(filename, ":", errors.line_, ":", errors.column_,
                                                   ": error: ", errors.message_));
  }
  return spec;
}

absl::Status ValidateSpec(const mural::v1::ExperimentSpec& spec, const plans::Plan& plan,
                          const std::string& filename) {
  std::vector<std::string> errors;
  auto error = [&](std::string m) { errors.push_back(absl::StrCat(filename, ": error: ", m)); };
  if (plan.steps.empty() || plan.steps[0].is_goto()) {
    error("the plan has no first step to start from");
    return absl::InvalidArgumentError(absl::StrJoin(errors, "\n"));
  }
  CheckFinite(spec, "", error);
  const std::vector<std::string> roles = plan.steps[0].Roles();
  std::set<std::string> placed;
  for (const mural::v1::RoleStart& r : spec.team()) {
    if (std::find(roles.begin(), roles.end(), r.role()) == roles.end()) {
      error(absl::StrCat("team role ", r.role(), " is not a role of plan ", plan.name));
    }
    if (!placed.insert(r.role()).second) error(absl::StrCat("role ", r.role(), " is placed twice"));
    if (std::fabs(r.pose().x()) > 52.5 || std::fabs(r.pose().y()) > 34) {
      error(absl::StrCat("role ", r.role(), " starts off the pitch"));
    }
  }
  for (const std::string& role : roles) {
    if (!placed.count(role))
      error(absl::StrCat("role ", role, " of plan ", plan.name, " has no start"));
  }
  if (!placed.count(spec.ball_holder())) {
    error(absl::StrCat("ball_holder '", spec.ball_holder(), "' is not a placed role"));
  }
  if (spec.opponent_regions().empty()) error("no opponent_regions");
  for (const mural::v1::Region& g : spec.opponent_regions()) {
    if (!(g.width() > 0 && g.height() > 0)) error("an opponent region has no area");
  }
  if (spec.opponent_counts().empty()) error("no opponent_counts");
  for (int k : spec.opponent_counts()) {
    if (k < 1 || k > 5) error(absl::StrCat("opponent count ", k, " is outside 1..5"));
  }
  if (spec.training_trials() < 0 || spec.test_trials() < 0 || spec.rl_trials() < 0) {
    error("trial counts must be non-negative");
  }
  if (spec.rl_round_size() < 1) error("rl_round_size must be at least 1");
  if (!(spec.gridunit() > 0)) error("gridunit must be positive");
  if (spec.search_depth() < 1) error("search_depth must be at least 1");
  if (spec.cycle_limit() < 1) error("cycle_limit must be at least 1");
  if (spec.look_cycles() < 0 || spec.look_cycles() > 100) error("look_cycles must be in 0..100");
  if (spec.dribble_end_speed() < 0 || spec.dribble_end_speed() > 1.2) {
    error("dribble_end_speed must be in 0..1.2 m/cycle");
  }
  if (spec.refine_rounds() < 0 || spec.refine_rounds() > 10) {
    error("refine_rounds must be in 0..10");
  }
  if (!mural::v1::PlayerTypes_IsValid(spec.player_types())) {
    error(absl::StrCat("player_types ", spec.player_types(),
                       " is neither DEFAULT nor HETEROGENEOUS"));
  }
  if (spec.generalize_grid() < 0) {
    error("generalize_grid must be 0 (off) or a positive number of metres");
  }
  if (!errors.empty()) return absl::InvalidArgumentError(absl::StrJoin(errors, "\n"));
  return absl::OkStatus();
}

absl::StatusOr<Experiment> ExperimentFromText(const std::string& spec_text,
                                              const std::string& plan_text,
                                              const std::string& source) {
  MURAL_ASSIGN_OR_RETURN(mural::v1::ExperimentSpec spec, ParseSpec(spec_text, source + " (spec)"));
  MURAL_ASSIGN_OR_RETURN(plans::Plan plan, plans::ParsePlan(plan_text, source + " (plan)"));
  MURAL_RETURN_IF_ERROR(ValidateSpec(spec, plan, source + " (spec)"));
  return Experiment{std::move(spec), std::move(plan), spec_text, plan_text};
}

std::string ResolvePlanFile(const std::string& spec_path, const std::string& plan_file) {
  // operator/ keeps an absolute right-hand side as it is; a spec path without a directory
  // has an empty parent, and the plan file stays relative to the working directory.
  return (std::filesystem::path(spec_path).parent_path() / plan_file).string();
}

absl::StatusOr<Experiment> LoadExperiment(const std::string& path) {
  MURAL_ASSIGN_OR_RETURN(std::string spec_text, ReadSmallFile(path));
  MURAL_ASSIGN_OR_RETURN(mural::v1::ExperimentSpec spec, ParseSpec(spec_text, path));
  if (spec.plan_file().empty()) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": error: plan_file is not set"));
  }
  const std::string plan_path = ResolvePlanFile(path, spec.plan_file());
  // The plan's own code stays: a missing plan file is a missing file, a bad one a bad plan.
  auto plan_error = [&](const absl::Status& s) {
    return absl::Status(s.code(), absl::StrCat(path, ": plan_file: ", s.message()));
  };
  absl::StatusOr<std::string> plan_text = ReadSmallFile(plan_path);
  if (!plan_text.ok()) return plan_error(plan_text.status());
  absl::StatusOr<plans::Plan> plan = plans::ParsePlan(*plan_text, plan_path);
  if (!plan.ok()) return plan_error(plan.status());
  MURAL_RETURN_IF_ERROR(ValidateSpec(spec, *plan, path));
  return Experiment{std::move(spec), *std::move(plan), std::move(spec_text), *std::move(plan_text)};
}

absl::Status CheckScale(double scale) {
  if (!std::isfinite(scale) || !(scale > 0) || scale > 100) {
    return absl::InvalidArgumentError(absl::StrCat("scale must be in (0, 100], not ", scale));
  }
  return absl::OkStatus();
}

absl::StatusOr<double> ParseScale(std::string_view text) {
  double scale = 0;
  const char* first = text.data();
  const char* last = first + text.size();
  // from_chars: no leading space or '+', no hex; "nan" and "inf" parse and fail the range.
  const auto [end, ec] = std::from_chars(first, last, scale);
  if (text.empty() || ec != std::errc() || end != last || !CheckScale(scale).ok()) {
    return absl::InvalidArgumentError("--scale is a number in (0, 100]");
  }
  return scale;
}

absl::StatusOr<Experiment> Scaled(Experiment e, double scale) {
  MURAL_RETURN_IF_ERROR(CheckScale(scale));
  if (e.scale != 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("the experiment is already scaled (by ", e.scale, ")"));
  }
  // Clamped to int32: CheckLimits refuses such a spec, but nothing may overflow before.
  auto scaled = [&](int n) {
    return static_cast<int32_t>(std::clamp(std::round(n * scale), 1.0, 2147483647.0));
  };
  mural::v1::ExperimentSpec& s = e.spec;
  s.set_training_trials(scaled(s.training_trials()));
  s.set_test_trials(scaled(s.test_trials()));
  s.set_rl_trials(scaled(s.rl_trials()));
  e.scale = scale;
  return e;
}

Scenario MakeScenario(const mural::v1::ExperimentSpec& spec, ScenarioSet set, int opponents,
                      int index, int round) {
  // The coordinates of the scenario, mixed: independent of every other scenario. Round 0
  // mixes nothing more, so the dissertation's sets are what they always were.
  uint64_t key = Mix(spec.seed());
  key = Mix(key ^ (set == ScenarioSet::kTraining ? 0x7261696eULL : 0x74657374ULL));
  if (round > 0) key = Mix(key ^ (0x726f756e64ULL + static_cast<uint64_t>(round)));
  key = Mix(key ^ static_cast<uint64_t>(opponents));
  key = Mix(key ^ static_cast<uint64_t>(index));
  Random r(key);
  Scenario s;
  for (const mural::v1::RoleStart& t : spec.team()) {
    s.team.push_back({t.role(), t.pose().x(), t.pose().y(), t.pose().body()});
    if (t.role() == spec.ball_holder()) {
      // At the holder's feet, half a metre along its body direction.
      const double a = t.pose().body() * 3.14159265358979323846 / 180;
      s.ball_x = t.pose().x() + 0.5 * std::cos(a);
      s.ball_y = t.pose().y() + 0.5 * std::sin(a);
    }
  }
  // Opponents: a region by turn, a uniform point in it, facing the ball.
  for (int i = 0; i < opponents; ++i) {
    const mural::v1::Region& g = spec.opponent_regions(i % spec.opponent_regions_size());
    Scenario::Placed o;
    o.x = r.Uniform(g.x(), g.x() + g.width());
    o.y = r.Uniform(g.y(), g.y() + g.height());
    o.body = std::atan2(s.ball_y - o.y, s.ball_x - o.x) * 180 / 3.14159265358979323846;
    s.opponents.push_back(o);
  }
  s.seed = r.Next();
  return s;
}

}  // namespace mural::experiment
