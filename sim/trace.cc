#include "sim/trace.h"

#include <algorithm>
#include <optional>
#include <variant>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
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
  // The sees recorded in this cycle's block, in order: one sent after p0's (done) for the
  // cycle before comes first (it carries that cycle's time), then this cycle's.
  std::vector<std::string> sees;
};

struct Scenario {
  std::string name;
  int file = 0;                    // which of the replayed files it came from
  std::vector<std::string> setup;  // trainer commands
  std::string first_look;
  std::vector<Cycle> cycles;
};

// Errors name the line as NAME:LINE.
absl::StatusOr<std::vector<Scenario>> ParseTrace(absl::string_view name, absl::string_view text) {
  std::vector<Scenario> out;
  int line_number = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    ++line_number;
    line = absl::StripTrailingAsciiWhitespace(line);
    if (line.empty()) continue;
    auto error = [&](absl::string_view what) {
      return absl::InvalidArgumentError(absl::StrCat(name, ":", line_number, ": ", what));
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
        s.cycles.back().sees.emplace_back(line);
      } else {
        return error("unknown p0 message");
      }
    } else {
      return error(absl::StrCat("unrecognized line '", line.substr(0, 40), "'"));
    }
  }
  if (out.empty()) return absl::InvalidArgumentError(absl::StrCat(name, ": no scenarios"));
  return out;
}

int LookTime(const std::string& look) {
  // "(ok look T ..."
  std::vector<absl::string_view> words = absl::StrSplit(look, ' ');
  int t = 0;
  if (words.size() > 2 && absl::SimpleAtoi(words[2], &t)) return t;
  return -1;
}

// "(see T ..." -> T.
int SeeTime(const std::string& see) {
  std::vector<absl::string_view> words = absl::StrSplit(see, absl::MaxSplits(' ', 2));
  int t = -1;
  if (words.size() > 1 && absl::SimpleAtoi(words[1], &t)) return t;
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
    // The trainer set the scenario up two cycles before its first look: the cycle of its
    // recover and moves, then the idle one. Cycles before that which no scenario records
    // are run idle first, so that what the setup starts moving has moved only those two.
    const int target = LookTime(s.first_look);
    while (world_->time() < target - 2) {
      world_->Step();
      world_->TakeMessages(p0_);
    }
    Trainer("(recover)");
    for (const std::string& cmd : s.setup) {
      if (std::string err = Trainer(cmd); !err.empty())
        fail(absl::StrCat("setup ", cmd, ": ", err));
    }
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
      std::string sense_body;
      std::vector<std::string> sees;
      for (const protocol::ServerMessage& m : world_->TakeMessages(p0_)) {
        if (const auto* sb = std::get_if<protocol::SenseBody>(&m)) {
          sense_body = protocol::FormatSenseBody(*sb, 15);
        } else if (const auto* v = std::get_if<protocol::See>(&m)) {
          sees.push_back(protocol::FormatSee(*v, 15));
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
      // A see is compared with the recorded one of the same time; a time only one side
      // sent is a timing error.
      for (const std::string& theirs : c.sees) {
        auto same_time = [&](const std::string& ours) { return SeeTime(ours) == SeeTime(theirs); };
        auto ours = std::find_if(sees.begin(), sees.end(), same_time);
        if (ours == sees.end()) {
          ++r.see_timing_errors;
          fail(absl::StrCat("cycle ", k, ": the server sent a see of time ", SeeTime(theirs),
                            ", we did not"));
          continue;
        }
        ++r.sees;
        if (std::string diff = CompareSee(*ours, theirs); !diff.empty()) {
          fail(absl::StrCat("cycle ", k, " see: ", diff, "\n  ours   ", *ours, "\n  server ",
                            theirs));
        }
        sees.erase(ours);
      }
      for (const std::string& extra : sees) {
        ++r.see_timing_errors;
        fail(absl::StrCat("cycle ", k, ": we sent a see of time ", SeeTime(extra),
                          ", the server did not"));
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

absl::StatusOr<TraceReport> ReplayTraceTexts(const std::vector<TraceText>& texts) {
  if (texts.empty()) return absl::InvalidArgumentError("trace: no files");
  // One timeline of every file's scenarios, by the time of their first look.
  std::vector<Scenario> timeline;
  for (size_t f = 0; f < texts.size(); ++f) {
    MURAL_ASSIGN_OR_RETURN(std::vector<Scenario> parsed, ParseTrace(texts[f].name, texts[f].text));
    for (Scenario& sc : parsed) {
      sc.file = static_cast<int>(f);
      timeline.push_back(std::move(sc));
    }
  }
  auto first_time = [](const Scenario& sc) { return LookTime(sc.first_look); };
  auto last_time = [](const Scenario& sc) {
    return sc.cycles.empty() ? LookTime(sc.first_look) : LookTime(sc.cycles.back().look);
  };
  std::stable_sort(timeline.begin(), timeline.end(), [&](const Scenario& a, const Scenario& b) {
    return first_time(a) < first_time(b);
  });
  for (size_t i = 0; i + 1 < timeline.size(); ++i) {
    // The next scenario is set up two cycles before its first look, after this one ended.
    if (first_time(timeline[i + 1]) - 2 < last_time(timeline[i])) {
      const Scenario& a = timeline[i];
      const Scenario& b = timeline[i + 1];
      return absl::InvalidArgumentError(absl::StrCat(
          "trace: ", texts[b.file].name, ": scenario ", b.name, " (from time ", first_time(b) - 2,
          ") overlaps ", texts[a.file].name, ": ", a.name, " (until time ", last_time(a),
          "): the files are not excerpts of one server session"));
    }
  }
  // Each file is one recording with its own player's visual clock. Its phase is the first
  // (window, counter) pair under which every see of its own scenarios falls in the cycle
  // the server sent it; its scenarios are then compared under that phase, the other files'
  // scenarios only replaying the cycles its session ran but did not record.
  std::vector<std::optional<ScenarioResult>> results(timeline.size());
  std::vector<std::string> phases;
  // A phase's replay of the whole timeline, made once and shared by the files.
  constexpr int kWindows = 3, kCounters = 4;
  std::vector<std::optional<std::vector<ScenarioResult>>> runs(kWindows * kCounters);
  auto run_of = [&](int k) -> const std::vector<ScenarioResult>& {
    if (!runs[k]) {
      Replayer replayer(k / kCounters, k % kCounters);
      runs[k].emplace();
      for (const Scenario& sc : timeline) runs[k]->push_back(replayer.Run(sc));
    }
    return *runs[k];
  };
  for (size_t f = 0; f < texts.size(); ++f) {
    // With no phase agreeing, the first one tried (window 0, counter 0) shows its
    // differences.
    int chosen = 0;
    std::string phase = "none agrees";
    for (int k = 0; k < kWindows * kCounters; ++k) {
      int timing_errors = 0;
      const std::vector<ScenarioResult>& run = run_of(k);
      for (size_t i = 0; i < timeline.size(); ++i) {
        if (timeline[i].file == static_cast<int>(f)) timing_errors += run[i].see_timing_errors;
      }
      if (timing_errors == 0) {
        chosen = k;
        phase = absl::StrCat("window ", k / kCounters, ", counter ", k % kCounters);
        break;
      }
    }
    for (size_t i = 0; i < timeline.size(); ++i) {
      if (timeline[i].file == static_cast<int>(f)) results[i] = run_of(chosen)[i];
    }
    phases.push_back(texts.size() == 1 ? phase : absl::StrCat(texts[f].name, ": ", phase));
  }
  TraceReport report;
  report.visual_phase = absl::StrJoin(phases, "; ");
  for (std::optional<ScenarioResult>& r : results) report.scenarios.push_back(std::move(*r));
  return report;
}

absl::StatusOr<TraceReport> ReplayTrace(absl::string_view text) {
  return ReplayTraceTexts({TraceText{"trace", std::string(text)}});
}

absl::StatusOr<TraceReport> ReplayTraceFiles(const std::vector<std::string>& paths) {
  std::vector<TraceText> texts;
  for (const std::string& path : paths) {
    MURAL_ASSIGN_OR_RETURN(std::string text, ReadSmallFile(path));
    texts.push_back(TraceText{path, std::move(text)});
  }
  return ReplayTraceTexts(texts);
}

absl::StatusOr<TraceReport> ReplayTraceFile(const std::string& path) {
  return ReplayTraceFiles({path});
}

}  // namespace mural::sim
