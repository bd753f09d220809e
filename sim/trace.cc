#include "sim/trace.h"

#include <optional>
#include <variant>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/read_file.h"
#include "base/status_macros.h"
#include "sim/protocol/codec.h"
#include "sim/world.h"

namespace mural::sim {
namespace {

using protocol::ObjectName;

struct Cycle {
  std::string commands;  // p0's commands, "" for none
  std::string look;
  std::string sense_body;
  std::string see;  // "" when no see was recorded for this cycle
};

struct Scenario {
  std::string name;
  std::vector<std::string> setup;  // trainer commands
  std::string first_look;
  std::vector<Cycle> cycles;
};

absl::StatusOr<std::vector<Scenario>> ParseTrace(absl::string_view text) {
  std::vector<Scenario> out;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = absl::StripTrailingAsciiWhitespace(line);
    if (line.empty()) continue;
    auto error = [&](absl::string_view what) {
      return absl::InvalidArgumentError(absl::StrCat("trace:", line_number, ": ", what));
    };
    if (absl::ConsumePrefix(&line, "### scenario ")) {
      out.emplace_back().name = std::string(line);
      continue;
    }
    if (out.empty()) return error("text before the first '### scenario'");
    Scenario& s = out.back();
    if (absl::ConsumePrefix(&line, "# setup ")) {
      s.setup.emplace_back(line);
    } else if (absl::StartsWith(line, "#")) {
      continue;
    } else if (absl::ConsumePrefix(&line, "look ")) {
      if (s.cycles.empty()) {
        if (!s.first_look.empty()) return error("two looks before the first cycle");
        s.first_look = std::string(line);
      } else {
        s.cycles.back().look = std::string(line);
      }
    } else if (absl::ConsumePrefix(&line, "cycle ")) {
      const size_t cmds = line.find(" cmds");
      if (cmds == absl::string_view::npos) return error("expected 'cycle K cmds ...'");
      absl::string_view rest = absl::StripLeadingAsciiWhitespace(line.substr(cmds + 5));
      s.cycles.emplace_back().commands = rest == "-" ? "" : std::string(rest);
    } else if (absl::ConsumePrefix(&line, "p0 ")) {
      if (s.cycles.empty()) return error("p0 message before the first cycle");
      if (absl::StartsWith(line, "(sense_body")) {
        s.cycles.back().sense_body = std::string(line);
      } else if (absl::StartsWith(line, "(see")) {
        s.cycles.back().see = std::string(line);
      } else {
        return error("unknown p0 message");
      }
    } else {
      return error(absl::StrCat("unrecognized line '", line.substr(0, 40), "'"));
    }
  }
  if (out.empty()) return absl::InvalidArgumentError("trace: no scenarios");
  return out;
}

int LookTime(const std::string& look) {
  // "(ok look T ..."
  std::vector<absl::string_view> words = absl::StrSplit(look, ' ');
  int t = 0;
  if (words.size() > 2 && absl::SimpleAtoi(words[2], &t)) return t;
  return -1;
}

std::string Describe(const protocol::SeenObject& o) {
  protocol::See one;
  one.objects.push_back(o);
  std::string s = protocol::FormatSee(one, 15);
  return s.substr(7, s.size() - 8);  // drop "(see 0 " and ")"
}

bool InRange(const std::optional<double>& d, double lo, double hi) {
  return d && *d >= lo && *d <= hi;
}

class Replayer {
 public:
  Replayer(int window_phase, int visual_count) {
    const ServerParams params = ServerParams::NoiseOff();
    World::Options options;
    options.referee = false;
    options.window_phase = window_phase;
    world_.emplace(params, /*seed=*/1, options);
    // The recording's three players: ours is the first, the other two are only seen.
    absl::StatusOr<int> p0 = world_->Connect("Ref", false, 15);
    absl::StatusOr<int> p1 = world_->Connect("Ref", false, 15);
    absl::StatusOr<int> p2 = world_->Connect("Opp", false, 15);
    if (!p0.ok() || !p1.ok() || !p2.ok()) {
      setup_error_ = "the replay's three players could not connect";
      return;
    }
    p0_ = *p0;
    world_->SetVisualCount(p0_, visual_count);
    world_->Trainer(ChangeMode("play_on"));
  }

  ScenarioResult Run(const Scenario& s) {
    ScenarioResult r;
    r.name = s.name;
    auto fail = [&](std::string what) {
      if (r.ok) {
        r.ok = false;
        r.first_difference = std::move(what);
      }
    };
    if (!setup_error_.empty()) {
      fail(setup_error_);
      return r;
    }
    Trainer("(recover)");
    for (const std::string& cmd : s.setup) {
      if (std::string err = Trainer(cmd); !err.empty())
        fail(absl::StrCat("setup ", cmd, ": ", err));
    }
    const int target = LookTime(s.first_look);
    while (world_->time() < target) {
      world_->Step();
      world_->TakeMessages(p0_);
    }
    ++r.looks;
    if (std::string ours = protocol::FormatGlobalView(world_->Look()); ours != s.first_look) {
      fail(absl::StrCat("setup look:\n  ours   ", ours, "\n  server ", s.first_look));
    }
    for (size_t k = 0; k < s.cycles.size(); ++k) {
      const Cycle& c = s.cycles[k];
      if (k == 0) AlignCounters(c);
      if (!c.commands.empty()) {
        absl::StatusOr<std::vector<protocol::PlayerCommand>> cmds =
            protocol::ParsePlayerCommands(c.commands);
        if (!cmds.ok()) {
          fail(absl::StrCat("cycle ", k, ": cannot parse commands: ", cmds.status().message()));
          break;
        }
        for (const protocol::PlayerCommand& cmd : *cmds) {
          // The real server took every recorded command; ours refusing one is a difference.
          if (absl::Status refused = world_->Command(p0_, cmd); !refused.ok()) {
            fail(absl::StrCat("cycle ", k, ": our server refused ", c.commands, ": ",
                              refused.message()));
          }
        }
      }
      world_->Step();
      ++r.cycles;
      std::string sense_body, see;
      int sees = 0;
      for (const protocol::ServerMessage& m : world_->TakeMessages(p0_)) {
        if (const auto* sb = std::get_if<protocol::SenseBody>(&m)) {
          sense_body = protocol::FormatSenseBody(*sb, 15);
        } else if (const auto* v = std::get_if<protocol::See>(&m)) {
          see = protocol::FormatSee(*v, 15);
          ++sees;
        }
      }
      const std::string look = protocol::FormatGlobalView(world_->Look());
      ++r.looks;
      if (look != c.look)
        fail(absl::StrCat("cycle ", k, " look:\n  ours   ", look, "\n  server ", c.look));
      ++r.sense_bodies;
      if (sense_body != c.sense_body) {
        fail(absl::StrCat("cycle ", k, " sense_body:\n  ours   ", sense_body, "\n  server ",
                          c.sense_body));
      }
      if (c.see.empty() != see.empty()) {
        ++r.see_timing_errors;
        fail(absl::StrCat("cycle ", k, ": ",
                          see.empty() ? "the server sent a see, we did not"
                                      : "we sent a see, the server did not"));
      } else if (!see.empty()) {
        ++r.sees;
        if (std::string diff = CompareSee(see, c.see); !diff.empty()) {
          fail(absl::StrCat("cycle ", k, " see: ", diff, "\n  ours   ", see, "\n  server ", c.see));
        }
      }
    }
    return r;
  }

 private:
  // The recording's scenarios are excerpts of one server session, and commands sent
  // between them are not all listed (between kick_d0.9_a0_p60_k30 and stamina the kick
  // counter grows by 7 with no kick recorded). So each scenario starts with p0's command
  // counters set to the recording's, less what its first cycle's commands add.
  void AlignCounters(const Cycle& first) {
    absl::StatusOr<protocol::ServerMessage> m = protocol::ParseServerMessage(first.sense_body);
    const auto* sb = m.ok() ? std::get_if<protocol::SenseBody>(&*m) : nullptr;
    if (!sb) return;
    absl::StatusOr<std::vector<protocol::PlayerCommand>> cmds =
        protocol::ParsePlayerCommands(first.commands.empty() ? "(done)" : first.commands);
    auto count = [&](protocol::PlayerCommand::Kind kind) {
      int n = 0;
      if (cmds.ok()) {
        for (const protocol::PlayerCommand& c : *cmds) n += c.kind == kind ? 1 : 0;
      }
      return n;
    };
    using K = protocol::PlayerCommand::Kind;
    PlayerState& p = world_->mutable_player(p0_);
    p.kick_count = sb->kick - count(K::kKick);
    p.dash_count = sb->dash - count(K::kDash);
    p.turn_count = sb->turn - count(K::kTurn);
    p.say_count = sb->say - count(K::kSay);
    p.turn_neck_count = sb->turn_neck - count(K::kTurnNeck);
    p.catch_count = sb->catch_count - count(K::kCatch);
    p.move_count = sb->move - count(K::kMove);
    p.change_view_count = sb->change_view - count(K::kChangeView);
  }

  std::string Trainer(const std::string& text) {
    absl::StatusOr<std::vector<protocol::TrainerCommand>> cmds =
        protocol::ParseTrainerCommands(text);
    if (!cmds.ok()) return std::string(cmds.status().message());
    for (const protocol::TrainerCommand& c : *cmds) {
      protocol::ServerMessage reply = world_->Trainer(c);
      if (const auto* r = std::get_if<protocol::Reply>(&reply);
          r && r->kind == protocol::Reply::Kind::kError) {
        return r->text;
      }
    }
    return "";
  }

  std::optional<World> world_;
  int p0_ = 0;
  std::string setup_error_;  // why the replay cannot run (empty: it can)
};

}  // namespace

std::string CompareSee(absl::string_view ours_text, absl::string_view theirs_text) {
  absl::StatusOr<protocol::ServerMessage> a = protocol::ParseServerMessage(ours_text);
  absl::StatusOr<protocol::ServerMessage> b = protocol::ParseServerMessage(theirs_text);
  if (!a.ok() || !b.ok()) return "unparsable see";
  const auto* ours = std::get_if<protocol::See>(&*a);
  const auto* theirs = std::get_if<protocol::See>(&*b);
  if (!ours || !theirs) return "not a see";
  if (ours->time != theirs->time) return absl::StrCat("time ", ours->time, " vs ", theirs->time);
  const size_t n = std::min(ours->objects.size(), theirs->objects.size());
  for (size_t i = 0; i < n; ++i) {
    const protocol::SeenObject& x = ours->objects[i];
    const protocol::SeenObject& y = theirs->objects[i];
    auto differ = [&](absl::string_view what) {
      return absl::StrCat("object ", i + 1, " (", what, "): ours ", Describe(x), ", server ",
                          Describe(y));
    };
    if (x.name.kind != y.name.kind || x.name.id != y.name.id) return differ("name");
    if (x.dist != y.dist || x.dir != y.dir) return differ("distance or direction");
    const bool player = x.name.kind == ObjectName::Kind::kPlayer;
    if (player) {
      if (x.name.team.empty() != y.name.team.empty()) {
        if (!InRange(y.dist, 40, 60)) return differ("team");
        continue;  // the rest depends on the same draw
      }
      if (x.name.team != y.name.team) return differ("team");
      if ((x.name.unum == 0) != (y.name.unum == 0)) {
        if (!InRange(y.dist, 20, 40)) return differ("uniform number");
        continue;
      }
      if (x.name.unum != y.name.unum || x.name.goalie != y.name.goalie) return differ("number");
      if (x.body_dir != y.body_dir || x.head_dir != y.head_dir) return differ("body or head");
    }
    if (x.dist_chg.has_value() != y.dist_chg.has_value()) {
      if (!InRange(y.dist, 20, 40)) return differ("change values present");
    } else if (x.dist_chg != y.dist_chg || x.dir_chg != y.dir_chg ||
               (x.dist_chg && std::signbit(*x.dist_chg) != std::signbit(*y.dist_chg)) ||
               (x.dir_chg && std::signbit(*x.dir_chg) != std::signbit(*y.dir_chg))) {
      return differ("change values");
    }
    if (x.kicked != y.kicked || x.tackling != y.tackling) return differ("flags");
  }
  if (ours->objects.size() != theirs->objects.size()) {
    return absl::StrCat(ours->objects.size(), " objects vs ", theirs->objects.size(),
                        "; first extra: ",
                        Describe(ours->objects.size() > n ? ours->objects[n] : theirs->objects[n]));
  }
  return "";
}

absl::StatusOr<TraceReport> ReplayTrace(absl::string_view text) {
  MURAL_ASSIGN_OR_RETURN(const std::vector<Scenario> scenarios, ParseTrace(text));
  // Find the visual phase on the first scenario: the (window, counter) pair whose see
  // cycles agree with the recording.
  int best_window = 0, best_count = 0;
  bool found = false;
  for (int window = 0; window < 3 && !found; ++window) {
    for (int count = 0; count < 4 && !found; ++count) {
      Replayer probe(window, count);
      if (probe.Run(scenarios.front()).see_timing_errors == 0) {
        best_window = window;
        best_count = count;
        found = true;
      }
    }
  }
  TraceReport report;
  report.visual_phase =
      found ? absl::StrCat("window ", best_window, ", counter ", best_count) : "none agrees";
  Replayer replayer(best_window, best_count);
  for (const Scenario& s : scenarios) report.scenarios.push_back(replayer.Run(s));
  return report;
}

absl::StatusOr<TraceReport> ReplayTraceFile(const std::string& path) {
  MURAL_ASSIGN_OR_RETURN(const std::string text, ReadSmallFile(path));
  return ReplayTrace(text);
}

}  // namespace mural::sim
