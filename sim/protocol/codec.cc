#include "sim/protocol/codec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "base/status_macros.h"
#include "sim/protocol/sexpr.h"

namespace mural::protocol {
namespace {

absl::Status IllegalForm(absl::string_view what = "") {
  return absl::InvalidArgumentError(what.empty() ? std::string("illegal_command_form")
                                                 : absl::StrCat("illegal_command_form: ", what));
}
absl::Status Unknown(absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("unknown_command: ", what));
}

// An integral double that fits an int; anything else is not a valid protocol integer
// (and casting it would be undefined behaviour).
std::optional<int> CheckedInt(double v) {
  if (!(v >= -2147483648.0 && v <= 2147483647.0) || v != std::floor(v)) return std::nullopt;
  return static_cast<int>(v);
}

void Num(std::string* out, double v) {
  out->push_back(' ');
  AppendNumber(v, out);
}

// A command's number in the fewest digits that read back as the same double: the server
// then runs the command the sender computed. With the server's own 6 significant digits
// (Num) a trial over UDP kicked and placed by a few micrometres other than in-process, and
// ended a cycle later now and then (issue 17 item 5: Singlepass training index 13).
void ExactNum(std::string* out, double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v);
  out->push_back(' ');
  out->append(buf, r.ptr);
}

std::string NameText(const ObjectName& n, int version) {
  const bool long_names = version < 6;
  switch (n.kind) {
    case ObjectName::Kind::kFlag:
      return absl::StrCat("(", long_names ? "flag " : "f ", n.id, ")");
    case ObjectName::Kind::kGoal:
      return absl::StrCat("(", long_names ? "goal " : "g ", n.id, ")");
    case ObjectName::Kind::kLine:
      return absl::StrCat("(", long_names ? "line " : "l ", n.id, ")");
    case ObjectName::Kind::kBall:
      return long_names ? "(ball)" : "(b)";
    case ObjectName::Kind::kCloseFlag:
      return long_names ? "(Flag)" : "(F)";
    case ObjectName::Kind::kCloseGoal:
      return long_names ? "(Goal)" : "(G)";
    case ObjectName::Kind::kCloseBall:
      return long_names ? "(Ball)" : "(B)";
    case ObjectName::Kind::kClosePlayer:
      return long_names ? "(Player)" : "(P)";
    case ObjectName::Kind::kPlayer: {
      std::string s = long_names ? "(player" : "(p";
      if (!n.team.empty()) {
        absl::StrAppend(&s, long_names ? " " : " \"", n.team, long_names ? "" : "\"");
        if (n.unum > 0) absl::StrAppend(&s, " ", n.unum, n.goalie ? " goalie" : "");
      }
      return s + ")";
    }
  }
  return "()";
}

absl::StatusOr<ObjectName> ParseName(const SExpr& e) {
  if (!e.is_list() || e.list.empty() || !e.list[0].is_atom()) return IllegalForm("object name");
  ObjectName n;
  const std::string& head = e.list[0].atom;
  bool bad_word = false;  // ids are plain words; lists or strings would not print back
  auto rest_words = [&]() {
    std::vector<std::string> words;
    for (size_t i = 1; i < e.list.size(); ++i) {
      if (!e.list[i].is_atom()) bad_word = true;
      words.push_back(e.list[i].atom);
    }
    return absl::StrJoin(words, " ");
  };
  if (head == "f" || head == "flag") {
    n.kind = ObjectName::Kind::kFlag;
    n.id = rest_words();
  } else if (head == "g" || head == "goal") {
    n.kind = ObjectName::Kind::kGoal;
    n.id = rest_words();
  } else if (head == "l" || head == "line") {
    n.kind = ObjectName::Kind::kLine;
    n.id = rest_words();
  } else if (head == "b" || head == "ball") {
    n.kind = ObjectName::Kind::kBall;
  } else if (head == "F" || head == "Flag") {
    n.kind = ObjectName::Kind::kCloseFlag;
  } else if (head == "G" || head == "Goal") {
    n.kind = ObjectName::Kind::kCloseGoal;
  } else if (head == "B" || head == "Ball") {
    n.kind = ObjectName::Kind::kCloseBall;
  } else if (head == "P" || head == "Player") {
    n.kind = ObjectName::Kind::kClosePlayer;
  } else if (head == "p" || head == "player") {
    n.kind = ObjectName::Kind::kPlayer;
    if (e.list.size() > 1) n.team = e.list[1].atom;
    if (e.list.size() > 2) {
      std::optional<double> u = e.list[2].AsNumber();
      std::optional<int> unum = u ? CheckedInt(*u) : std::nullopt;
      if (!unum || *unum <= 0) return IllegalForm("uniform number");
      n.unum = *unum;
    }
    if (e.list.size() > 3) n.goalie = e.list[3].IsSymbol("goalie");
  } else {
    return IllegalForm(absl::StrCat("object ", head));
  }
  if (bad_word) return IllegalForm("object name");
  return n;
}

absl::StatusOr<See> ParseSee(const SExpr& e) {
  See see;
  if (e.list.size() < 2) return IllegalForm("see");
  std::optional<double> t = e.list[1].AsNumber();
  std::optional<int> time = t ? CheckedInt(*t) : std::nullopt;
  if (!time) return IllegalForm("see time");
  see.time = *time;
  for (size_t i = 2; i < e.list.size(); ++i) {
    const SExpr& o = e.list[i];
    if (!o.is_list() || o.list.empty()) return IllegalForm("seen object");
    SeenObject obj;
    MURAL_ASSIGN_OR_RETURN(obj.name, ParseName(o.list[0]));
    std::vector<double> nums;
    for (size_t j = 1; j < o.list.size(); ++j) {
      if (o.list[j].IsSymbol("t")) {
        obj.tackling = true;
      } else if (o.list[j].IsSymbol("k")) {
        obj.kicked = true;
      } else if (std::optional<double> v = o.list[j].AsNumber()) {
        nums.push_back(*v);
      } else {
        return IllegalForm("seen object value");
      }
    }
    // dir only (low quality) | dist dir | dist dir point | dist dir dchg dirchg
    // | ... body head | ... body head point.
    switch (nums.size()) {
      case 1:
        obj.dir = nums[0];
        break;
      case 2:
        obj.dist = nums[0];
        obj.dir = nums[1];
        break;
      case 3:
        obj.dist = nums[0];
        obj.dir = nums[1];
        obj.point_dir = nums[2];
        break;
      case 4:
      case 6:
      case 7:
        obj.dist = nums[0];
        obj.dir = nums[1];
        obj.dist_chg = nums[2];
        obj.dir_chg = nums[3];
        if (nums.size() >= 6) {
          obj.body_dir = nums[4];
          obj.head_dir = nums[5];
        }
        if (nums.size() == 7) obj.point_dir = nums[6];
        break;
      default:
        return IllegalForm("seen object arity");
    }
    see.objects.push_back(std::move(obj));
  }
  return see;
}

std::optional<int> Int(const SExpr& e) {
  std::optional<double> v = e.AsNumber();
  if (!v) return std::nullopt;
  return CheckedInt(*v);
}

// One field of a sense_body, e.g. (stamina 8000 1 130600) or (arm (movable 0) (count 2)).
// A value that is there but is not a number (or an integer field that is not an int)
// makes the message malformed; a value that is not there reads as 0, since older protocol
// versions send fewer of them (stamina without capacity before v13).
class BodyField {
 public:
  explicit BodyField(const SExpr& f) : f_(f) {}
  double Num(size_t k) { return k < f_.list.size() ? Checked(f_.list[k]) : 0; }
  int Int(size_t k) { return AsInt(Num(k)); }
  const SExpr* Sub(absl::string_view name) const {
    for (size_t k = 1; k < f_.list.size(); ++k) {
      if (f_.list[k].Head() == name) return &f_.list[k];
    }
    return nullptr;
  }
  double SubNum(absl::string_view name, size_t k = 1) {
    const SExpr* s = Sub(name);
    return s && k < s->list.size() ? Checked(s->list[k]) : 0;
  }
  int SubInt(absl::string_view name) { return AsInt(SubNum(name)); }
  int AsInt(double v) {
    std::optional<int> i = CheckedInt(v);
    if (!i) bad = true;
    return i.value_or(0);
  }
  const SExpr& expr() const { return f_; }
  bool bad = false;

 private:
  double Checked(const SExpr& e) {
    std::optional<double> v = e.AsNumber();
    if (!v) bad = true;
    return v.value_or(0);
  }
  const SExpr& f_;
};

// The counters of commands executed so far: (kick 3), (dash 120), ...
constexpr std::pair<absl::string_view, int SenseBody::*> kBodyCounts[] = {
    {"kick", &SenseBody::kick},
    {"dash", &SenseBody::dash},
    {"turn", &SenseBody::turn},
    {"say", &SenseBody::say},
    {"turn_neck", &SenseBody::turn_neck},
    {"catch", &SenseBody::catch_count},
    {"move", &SenseBody::move},
    {"change_view", &SenseBody::change_view},
    {"change_focus", &SenseBody::change_focus},
};

// Every field but view_mode and the counters; false for a field it does not know (ignored,
// as the real server's clients ignore what they do not know).
bool ReadBodyField(absl::string_view key, BodyField& f, SenseBody& sb) {
  if (key == "stamina") {
    sb.stamina = f.Num(1);
    sb.effort = f.Num(2);
    sb.capacity = f.Num(3);
  } else if (key == "speed") {
    sb.speed = f.Num(1);
    sb.speed_dir = f.Num(2);
  } else if (key == "head_angle") {
    sb.head_angle = f.Num(1);
  } else if (key == "arm") {
    sb.arm.movable = f.SubInt("movable");
    sb.arm.expires = f.SubInt("expires");
    sb.arm.target_dist = f.SubNum("target", 1);
    sb.arm.target_dir = f.SubNum("target", 2);
    sb.arm.count = f.SubInt("count");
  } else if (key == "focus") {
    if (const SExpr* target = f.Sub("target"); target && target->list.size() >= 3) {
      if (!target->list[1].IsSymbol("l") && !target->list[1].IsSymbol("r")) f.bad = true;
      sb.focus.side = target->list[1].atom;
      std::optional<int> unum = Int(target->list[2]);
      if (!unum) f.bad = true;
      sb.focus.unum = unum.value_or(0);
    }
    sb.focus.count = f.SubInt("count");
  } else if (key == "tackle") {
    sb.tackle.expires = f.SubInt("expires");
    sb.tackle.count = f.SubInt("count");
  } else if (key == "collision") {
    for (size_t k = 1; k < f.expr().list.size(); ++k) {
      const absl::string_view c = f.expr().list[k].Head();
      sb.collision_ball |= c == "ball";
      sb.collision_player |= c == "player";
      sb.collision_post |= c == "post";
    }
  } else if (key == "foul") {
    sb.foul.charged = f.SubInt("charged");
    if (const SExpr* card = f.Sub("card"); card && card->list.size() > 1) {
      if (!card->list[1].is_atom()) f.bad = true;
      sb.foul.card = card->list[1].atom;
    }
  } else if (key == "focus_point") {
    sb.focus_point_dist = f.Num(1);
    sb.focus_point_dir = f.Num(2);
  } else {
    return false;
  }
  return true;
}

absl::StatusOr<SenseBody> ParseSenseBody(const SExpr& e) {
  SenseBody sb;
  if (e.list.size() < 2) return IllegalForm("sense_body");
  std::optional<int> t = Int(e.list[1]);
  if (!t) return IllegalForm("sense_body time");
  sb.time = *t;
  for (size_t i = 2; i < e.list.size(); ++i) {
    BodyField f(e.list[i]);
    const absl::string_view key = e.list[i].Head();
    if (key == "view_mode") {
      const SExpr& v = e.list[i];
      if (v.list.size() != 3) return IllegalForm("view_mode");
      sb.view_quality = v.list[1].IsSymbol("low") ? ViewQuality::kLow : ViewQuality::kHigh;
      sb.view_width = v.list[2].IsSymbol("narrow") ? ViewWidth::kNarrow
                      : v.list[2].IsSymbol("wide") ? ViewWidth::kWide
                                                   : ViewWidth::kNormal;
      continue;
    }
    const auto* count = std::find_if(std::begin(kBodyCounts), std::end(kBodyCounts),
                                     [&](const auto& c) { return c.first == key; });
    if (count != std::end(kBodyCounts)) {
      sb.*(count->second) = f.Int(1);
    } else {
      ReadBodyField(key, f, sb);
    }
    if (f.bad) return IllegalForm(absl::StrCat("sense_body field ", key));
  }
  return sb;
}

absl::StatusOr<GlobalView> ParseGlobalView(const SExpr& e, bool look) {
  GlobalView v;
  v.look = look;
  const size_t first = look ? 2 : 1;  // (ok look T ...) vs (see_global T ...)
  if (e.list.size() < first + 1) return IllegalForm("look");
  std::optional<int> t = Int(e.list[first]);
  if (!t) return IllegalForm("look time");
  v.time = *t;
  for (size_t i = first + 1; i < e.list.size(); ++i) {
    const SExpr& o = e.list[i];
    if (!o.is_list() || o.list.empty() || !o.list[0].is_list() || o.list[0].list.empty()) {
      return IllegalForm("look object");
    }
    const SExpr& name = o.list[0];
    GlobalObject g;
    std::vector<double> nums;
    for (size_t j = 1; j < o.list.size(); ++j) {
      if (o.list[j].IsSymbol("t")) {
        g.tackling = true;
      } else if (o.list[j].IsSymbol("k")) {
        g.kicked = true;
      } else if (std::optional<double> n = o.list[j].AsNumber()) {
        nums.push_back(*n);
      } else {
        return IllegalForm("look value");
      }
    }
    auto at = [&](size_t k) { return k < nums.size() ? nums[k] : 0.0; };
    const absl::string_view head = name.Head();
    if (head == "g") {
      g.kind = GlobalObject::Kind::kGoal;
      g.goal_side = name.list.size() > 1 ? name.list[1].atom : "";
      g.x = at(0);
      g.y = at(1);
    } else if (head == "b") {
      g.kind = GlobalObject::Kind::kBall;
      g.x = at(0), g.y = at(1), g.vx = at(2), g.vy = at(3);
    } else if (head == "p") {
      g.kind = GlobalObject::Kind::kPlayer;
      if (name.list.size() < 3) return IllegalForm("look player");
      g.team = name.list[1].atom;
      std::optional<int> unum = Int(name.list[2]);
      if (!unum) return IllegalForm("look player number");
      g.unum = *unum;
      g.goalie = name.list.size() > 3 && name.list[3].IsSymbol("goalie");
      g.x = at(0), g.y = at(1), g.vx = at(2), g.vy = at(3), g.body = at(4), g.neck = at(5);
      if (nums.size() > 6) g.point_dir = nums[6];
    } else {
      return IllegalForm("look object name");
    }
    v.objects.push_back(std::move(g));
  }
  return v;
}

std::string AtomText(const SExpr& e) {
  if (e.kind == SExpr::Kind::kString) return absl::StrCat("\"", e.atom, "\"");
  if (e.is_atom()) return e.atom;
  std::vector<std::string> parts;
  for (const SExpr& c : e.list) parts.push_back(AtomText(c));
  return absl::StrCat("(", absl::StrJoin(parts, " "), ")");
}

absl::StatusOr<double> NumberArg(const SExpr& e, size_t i) {
  if (i >= e.list.size()) return IllegalForm(absl::StrCat(e.Head(), ": missing argument"));
  std::optional<double> v = e.list[i].AsNumber();
  if (!v) return IllegalForm(absl::StrCat(e.Head(), ": argument ", i, " is not a number"));
  return *v;
}

// --- Command tables ------------------------------------------------------------------------

// A row of a command table: the command's name, its kind and the parser of its arguments,
// which fills in the command (its kind set already) or refuses the form.
template <typename Command>
struct CommandForm {
  absl::string_view name;
  typename Command::Kind kind;
  absl::Status (*parse_args)(const SExpr& e, Command* c);
};

// The command `e` is, parsed by the row of `table` that names it; an unknown name is
// unknown_command.
template <typename Command, size_t N>
absl::StatusOr<Command> ParseByTable(const SExpr& e, const CommandForm<Command> (&table)[N]) {
  if (!e.is_list() || e.list.empty() || !e.list[0].is_atom()) return IllegalForm();
  const std::string& head = e.list[0].atom;
  for (const CommandForm<Command>& form : table) {
    if (head != form.name) continue;
    Command c;
    c.kind = form.kind;
    MURAL_RETURN_IF_ERROR(form.parse_args(e, &c));
    return c;
  }
  return Unknown(head);
}

// --- Player commands: a parser per argument shape, and a table of the names ---------------

absl::Status CheckArgCount(const SExpr& e, size_t min, size_t max) {
  const size_t n = e.list.size() - 1;
  if (n < min || n > max) {
    return IllegalForm(absl::StrCat(e.list[0].atom, ": wrong number of arguments"));
  }
  return absl::OkStatus();
}

// `a`, then `b` if given (required unless `b_optional`).
absl::Status ParseNumbers(const SExpr& e, bool b_optional, PlayerCommand* c) {
  MURAL_RETURN_IF_ERROR(CheckArgCount(e, b_optional ? 1 : 2, 2));
  MURAL_ASSIGN_OR_RETURN(c->a, NumberArg(e, 1));
  if (e.list.size() > 2) {
    MURAL_ASSIGN_OR_RETURN(c->b, NumberArg(e, 2));
    c->has_b = true;
  }
  return absl::OkStatus();
}

// The argument parsers of kPlayerCommands.
absl::Status ParseNoArgs(const SExpr& e, PlayerCommand*) { return CheckArgCount(e, 0, 0); }

absl::Status ParseOneNumber(const SExpr& e, PlayerCommand* c) {
  MURAL_RETURN_IF_ERROR(CheckArgCount(e, 1, 1));
  MURAL_ASSIGN_OR_RETURN(c->a, NumberArg(e, 1));
  return absl::OkStatus();
}

absl::Status ParseNumberAndOptionalNumber(const SExpr& e, PlayerCommand* c) {
  return ParseNumbers(e, /*b_optional=*/true, c);
}

absl::Status ParseTwoNumbers(const SExpr& e, PlayerCommand* c) {
  return ParseNumbers(e, /*b_optional=*/false, c);
}

// (tackle POWER [foul]): the optional word is kept as text.
absl::Status ParseTackle(const SExpr& e, PlayerCommand* c) {
  MURAL_RETURN_IF_ERROR(CheckArgCount(e, 1, 2));
  MURAL_ASSIGN_OR_RETURN(c->a, NumberArg(e, 1));
  if (e.list.size() > 2) c->text = e.list[2].atom;
  return absl::OkStatus();
}

// (change_view WIDTH [QUALITY]).
absl::Status ParseChangeView(const SExpr& e, PlayerCommand* c) {
  MURAL_RETURN_IF_ERROR(CheckArgCount(e, 1, 2));
  const std::string& w = e.list[1].atom;
  if (w == "narrow") {
    c->width = ViewWidth::kNarrow;
  } else if (w == "normal") {
    c->width = ViewWidth::kNormal;
  } else if (w == "wide") {
    c->width = ViewWidth::kWide;
  } else {
    return IllegalForm("change_view: width");
  }
  if (e.list.size() > 2) {
    const std::string& q = e.list[2].atom;
    if (q == "high") {
      c->quality = ViewQuality::kHigh;
    } else if (q == "low") {
      c->quality = ViewQuality::kLow;
    } else {
      return IllegalForm("change_view: quality");
    }
  }
  return absl::OkStatus();
}

// (say MESSAGE): one word.
absl::Status ParseSay(const SExpr& e, PlayerCommand* c) {
  MURAL_RETURN_IF_ERROR(CheckArgCount(e, 1, 1));
  c->text = e.list[1].atom;
  return absl::OkStatus();
}

// attentionto, pointto, ear: not simulated, so any arguments, kept as their text.
absl::Status ParseArgsAsText(const SExpr& e, PlayerCommand* c) {
  std::vector<std::string> parts;
  for (size_t i = 1; i < e.list.size(); ++i) parts.push_back(AtomText(e.list[i]));
  c->text = absl::StrJoin(parts, " ");
  return absl::OkStatus();
}

constexpr CommandForm<PlayerCommand> kPlayerCommands[] = {
    {"dash", PlayerCommand::Kind::kDash, ParseNumberAndOptionalNumber},
    {"turn", PlayerCommand::Kind::kTurn, ParseOneNumber},
    {"turn_neck", PlayerCommand::Kind::kTurnNeck, ParseOneNumber},
    {"kick", PlayerCommand::Kind::kKick, ParseTwoNumbers},
    {"move", PlayerCommand::Kind::kMove, ParseTwoNumbers},
    {"catch", PlayerCommand::Kind::kCatch, ParseOneNumber},
    {"tackle", PlayerCommand::Kind::kTackle, ParseTackle},
    {"change_view", PlayerCommand::Kind::kChangeView, ParseChangeView},
    {"say", PlayerCommand::Kind::kSay, ParseSay},
    {"attentionto", PlayerCommand::Kind::kAttentionTo, ParseArgsAsText},
    {"pointto", PlayerCommand::Kind::kPointTo, ParseArgsAsText},
    {"ear", PlayerCommand::Kind::kEar, ParseArgsAsText},
    {"sense_body", PlayerCommand::Kind::kSenseBody, ParseNoArgs},
    {"done", PlayerCommand::Kind::kDone, ParseNoArgs},
    {"bye", PlayerCommand::Kind::kBye, ParseNoArgs},
    {"synch_see", PlayerCommand::Kind::kSynchSee, ParseNoArgs},
    {"score", PlayerCommand::Kind::kScore, ParseNoArgs},
};

absl::StatusOr<PlayerCommand> ParseOneCommand(const SExpr& e) {
  return ParseByTable(e, kPlayerCommands);
}

absl::StatusOr<std::vector<SExpr>> SplitMessages(absl::string_view text) {
  // Several commands may share a datagram: wrap them in one list to read them all.
  std::string wrapped = absl::StrCat("(", text.substr(0, text.find('\0')), ")");
  absl::StatusOr<SExpr> all = ParseSExpr(wrapped);
  if (!all.ok()) return IllegalForm(all.status().message());
  if (all->list.empty()) return IllegalForm("empty message");
  return std::move(all->list);
}

// --- Trainer commands: the same, a parser per shape and a table of the names --------------

// The argument parsers of kTrainerCommands; the arguments are e.list[1...].
absl::Status ParseTrainerNoArgs(const SExpr& e, TrainerCommand*) {
  if (e.list.size() != 1) return IllegalForm(e.list[0].atom);
  return absl::OkStatus();
}

// (eye on|off), (ear on|off).
absl::Status ParseOnOff(const SExpr& e, TrainerCommand* c) {
  if (e.list.size() != 2 || !(e.list[1].IsSymbol("on") || e.list[1].IsSymbol("off"))) {
    return IllegalForm(e.list[0].atom);
  }
  c->on = e.list[1].IsSymbol("on");
  return absl::OkStatus();
}

// (change_mode MODE): the world checks the mode's name.
absl::Status ParseChangeMode(const SExpr& e, TrainerCommand* c) {
  if (e.list.size() != 2 || !e.list[1].is_atom()) return IllegalForm(e.list[0].atom);
  c->text = e.list[1].atom;
  return absl::OkStatus();
}

absl::Status ParseTrainerSay(const SExpr& e, TrainerCommand* c) {
  if (e.list.size() != 2) return IllegalForm(e.list[0].atom);
  c->text = AtomText(e.list[1]);
  return absl::OkStatus();
}

// (change_player_type TEAM UNUM TYPE).
absl::Status ParseChangePlayerType(const SExpr& e, TrainerCommand* c) {
  if (e.list.size() != 4) return IllegalForm(e.list[0].atom);
  c->team = e.list[1].atom;
  std::optional<int> unum = Int(e.list[2]), type = Int(e.list[3]);
  if (!unum || !type) return IllegalForm(e.list[0].atom);
  c->unum = *unum;
  c->player_type = *type;
  return absl::OkStatus();
}

// (move (ball) X Y [ANGLE [VX VY]]) or (move (player TEAM UNUM) ...): the object decides
// the kind. A malformed object or number is the server's illegal_object_form.
absl::Status ParseTrainerMove(const SExpr& e, TrainerCommand* c) {
  if (e.list.size() < 4) return IllegalForm(e.list[0].atom);
  const SExpr& obj = e.list[1];
  if (obj.Head() == "ball" && obj.list.size() == 1) {
    c->kind = TrainerCommand::Kind::kMoveBall;
  } else if ((obj.Head() == "player" || obj.Head() == "p") && obj.list.size() == 3) {
    c->kind = TrainerCommand::Kind::kMovePlayer;
    c->team = obj.list[1].atom;
    std::optional<double> u = obj.list[2].AsNumber();
    std::optional<int> unum = u ? CheckedInt(*u) : std::nullopt;
    if (!unum) return absl::InvalidArgumentError("illegal_object_form");
    c->unum = *unum;
  } else {
    return absl::InvalidArgumentError("illegal_object_form");
  }
  std::vector<double> nums;
  for (size_t i = 2; i < e.list.size(); ++i) {
    std::optional<double> v = e.list[i].AsNumber();
    if (!v) return absl::InvalidArgumentError("illegal_object_form");
    nums.push_back(*v);
  }
  if (nums.size() != 2 && nums.size() != 3 && nums.size() != 5) {
    return absl::InvalidArgumentError("illegal_object_form");
  }
  c->x = nums[0];
  c->y = nums[1];
  if (nums.size() >= 3) c->angle = nums[2];
  if (nums.size() == 5) {
    c->vx = nums[3];
    c->vy = nums[4];
  }
  return absl::OkStatus();
}

// move's kind is kMoveBall until its parser finds a player.
constexpr CommandForm<TrainerCommand> kTrainerCommands[] = {
    {"start", TrainerCommand::Kind::kStart, ParseTrainerNoArgs},
    {"look", TrainerCommand::Kind::kLook, ParseTrainerNoArgs},
    {"recover", TrainerCommand::Kind::kRecover, ParseTrainerNoArgs},
    {"check_ball", TrainerCommand::Kind::kCheckBall, ParseTrainerNoArgs},
    {"team_names", TrainerCommand::Kind::kTeamNames, ParseTrainerNoArgs},
    {"done", TrainerCommand::Kind::kDone, ParseTrainerNoArgs},
    {"eye", TrainerCommand::Kind::kEye, ParseOnOff},
    {"ear", TrainerCommand::Kind::kEar, ParseOnOff},
    {"change_mode", TrainerCommand::Kind::kChangeMode, ParseChangeMode},
    {"say", TrainerCommand::Kind::kSay, ParseTrainerSay},
    {"change_player_type", TrainerCommand::Kind::kChangePlayerType, ParseChangePlayerType},
    {"move", TrainerCommand::Kind::kMoveBall, ParseTrainerMove},
};

// One trainer command. A known name in the wrong form is illegal_command_form (a move's
// bad object or numbers illegal_object_form), an unknown name unknown_command.
absl::StatusOr<TrainerCommand> ParseTrainerCommand(const SExpr& e) {
  return ParseByTable(e, kTrainerCommands);
}

}  // namespace

void AppendNumber(double v, std::string* out) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%g", v);
  out->append(buf, static_cast<size_t>(n));
}

std::string FormatNumber(double v) {
  std::string s;
  AppendNumber(v, &s);
  return s;
}

absl::string_view ViewWidthName(ViewWidth w) {
  switch (w) {
    case ViewWidth::kNarrow:
      return "narrow";
    case ViewWidth::kNormal:
      return "normal";
    case ViewWidth::kWide:
      return "wide";
  }
  return "normal";
}

absl::string_view ViewQualityName(ViewQuality q) {
  return q == ViewQuality::kHigh ? "high" : "low";
}

std::string FormatSee(const See& see, int version) {
  std::string out = absl::StrCat("(see ", see.time);
  for (const SeenObject& o : see.objects) {
    absl::StrAppend(&out, " (", NameText(o.name, version));
    if (o.dist) Num(&out, *o.dist);
    Num(&out, o.dir);
    if (o.dist_chg && o.dir_chg) {
      Num(&out, *o.dist_chg);
      Num(&out, *o.dir_chg);
    }
    if (o.body_dir && o.head_dir) {
      Num(&out, *o.body_dir);
      Num(&out, *o.head_dir);
    }
    if (o.point_dir) Num(&out, *o.point_dir);
    if (o.tackling) {
      out += " t";
    } else if (o.kicked) {
      out += " k";
    }
    out += ")";
  }
  out += ")";
  return out;
}

std::string FormatSenseBody(const SenseBody& sb, int version) {
  std::string out =
      absl::StrCat("(sense_body ", sb.time, " (view_mode ", ViewQualityName(sb.view_quality), " ",
                   ViewWidthName(sb.view_width), ") (stamina");
  Num(&out, sb.stamina);
  Num(&out, sb.effort);
  if (version >= 13) Num(&out, sb.capacity);
  out += ") (speed";
  Num(&out, sb.speed);
  Num(&out, sb.speed_dir);
  out += ") (head_angle";
  Num(&out, sb.head_angle);
  absl::StrAppend(&out, ") (kick ", sb.kick, ") (dash ", sb.dash, ") (turn ", sb.turn, ") (say ",
                  sb.say, ") (turn_neck ", sb.turn_neck, ") (catch ", sb.catch_count, ") (move ",
                  sb.move, ") (change_view ", sb.change_view, ")");
  if (version >= 19) absl::StrAppend(&out, " (change_focus ", sb.change_focus, ")");
  if (version >= 8) {
    absl::StrAppend(&out, " (arm (movable ", sb.arm.movable, ") (expires ", sb.arm.expires,
                    ") (target");
    Num(&out, sb.arm.target_dist);
    Num(&out, sb.arm.target_dir);
    absl::StrAppend(&out, ") (count ", sb.arm.count, ")) (focus (target ");
    if (sb.focus.side.empty()) {
      out += "none";
    } else {
      absl::StrAppend(&out, sb.focus.side, " ", sb.focus.unum);
    }
    absl::StrAppend(&out, ") (count ", sb.focus.count, ")) (tackle (expires ", sb.tackle.expires,
                    ") (count ", sb.tackle.count, "))");
  }
  if (version >= 12) {
    out += " (collision";
    if (!sb.collision_ball && !sb.collision_player && !sb.collision_post) out += " none";
    if (sb.collision_ball) out += " (ball)";
    if (sb.collision_player) out += " (player)";
    if (sb.collision_post) out += " (post)";
    out += ")";
  }
  if (version >= 14) {
    absl::StrAppend(&out, " (foul (charged ", sb.foul.charged, ") (card ", sb.foul.card, "))");
  }
  if (version >= 18) {
    out += " (focus_point";
    Num(&out, sb.focus_point_dist);
    Num(&out, sb.focus_point_dir);
    out += ")";
  }
  out += ")";
  return out;
}

std::string FormatGlobalView(const GlobalView& view) {
  std::string out =
      view.look ? absl::StrCat("(ok look ", view.time) : absl::StrCat("(see_global ", view.time);
  for (const GlobalObject& g : view.objects) {
    switch (g.kind) {
      case GlobalObject::Kind::kGoal:
        absl::StrAppend(&out, " ((g ", g.goal_side, ")");
        Num(&out, g.x);
        Num(&out, g.y);
        break;
      case GlobalObject::Kind::kBall:
        out += " ((b)";
        Num(&out, g.x);
        Num(&out, g.y);
        Num(&out, g.vx);
        Num(&out, g.vy);
        break;
      case GlobalObject::Kind::kPlayer:
        absl::StrAppend(&out, " ((p \"", g.team, "\" ", g.unum, g.goalie ? " goalie" : "", ")");
        for (double v : {g.x, g.y, g.vx, g.vy, g.body, g.neck}) Num(&out, v);
        if (g.point_dir) Num(&out, *g.point_dir);
        if (g.tackling) {
          out += " t";
        } else if (g.kicked) {
          out += " k";
        }
        break;
    }
    out += ")";
  }
  out += ")";
  return out;
}

std::string FormatHear(const Hear& hear) {
  return absl::StrCat("(hear ", hear.time, " ", hear.sender, " ", hear.message, ")");
}

std::string FormatInitReply(const InitReply& init) {
  if (init.trainer_ok) return "(init ok)";
  const char* side = init.side == Side::kLeft ? "l" : "r";
  if (init.reconnect) return absl::StrCat("(reconnect ", side, " ", init.play_mode, ")");
  return absl::StrCat("(init ", side, " ", init.unum, " ", init.play_mode, ")");
}

std::string FormatReply(const Reply& reply) {
  const char* kind = reply.kind == Reply::Kind::kOk      ? "ok"
                     : reply.kind == Reply::Kind::kError ? "error"
                                                         : "warning";
  return absl::StrCat("(", kind, " ", reply.text, ")");
}

std::string FormatServerMessage(const ServerMessage& m, int version) {
  struct Visitor {
    int version;
    std::string operator()(const See& s) const { return FormatSee(s, version); }
    std::string operator()(const SenseBody& s) const { return FormatSenseBody(s, version); }
    std::string operator()(const GlobalView& s) const { return FormatGlobalView(s); }
    std::string operator()(const Hear& s) const { return FormatHear(s); }
    std::string operator()(const InitReply& s) const { return FormatInitReply(s); }
    std::string operator()(const Think&) const { return "(think)"; }
    std::string operator()(const Reply& s) const { return FormatReply(s); }
    std::string operator()(const ServerParamText& s) const { return s.text; }
  };
  return std::visit(Visitor{version}, m);
}

absl::StatusOr<ServerMessage> ParseServerMessage(absl::string_view text) {
  MURAL_ASSIGN_OR_RETURN(const SExpr e, ParseSExpr(text));
  const absl::string_view head = e.Head();
  if (head == "see") {
    MURAL_ASSIGN_OR_RETURN(See s, ParseSee(e));
    return ServerMessage(std::move(s));
  }
  if (head == "sense_body") {
    MURAL_ASSIGN_OR_RETURN(SenseBody s, ParseSenseBody(e));
    return ServerMessage(std::move(s));
  }
  if (head == "see_global" || (head == "ok" && e.list.size() > 1 && e.list[1].IsSymbol("look"))) {
    MURAL_ASSIGN_OR_RETURN(GlobalView v, ParseGlobalView(e, head == "ok"));
    return ServerMessage(std::move(v));
  }
  if (head == "think") return ServerMessage(Think{});
  if (head == "hear") {
    if (e.list.size() < 4) return IllegalForm("hear");
    Hear h;
    h.time = Int(e.list[1]).value_or(0);
    h.sender = AtomText(e.list[2]);
    std::vector<std::string> rest;
    for (size_t i = 3; i < e.list.size(); ++i) rest.push_back(AtomText(e.list[i]));
    h.message = absl::StrJoin(rest, " ");
    return ServerMessage(h);
  }
  if (head == "init" || head == "reconnect") {
    InitReply r;
    r.reconnect = head == "reconnect";
    if (e.list.size() == 2 && e.list[1].IsSymbol("ok")) {
      r.trainer_ok = true;
      return ServerMessage(r);
    }
    const size_t need = r.reconnect ? 3 : 4;
    if (e.list.size() != need) return IllegalForm("init reply");
    r.side = e.list[1].IsSymbol("r") ? Side::kRight : Side::kLeft;
    if (!r.reconnect) r.unum = Int(e.list[2]).value_or(0);
    r.play_mode = e.list[need - 1].atom;
    return ServerMessage(r);
  }
  if (head == "ok" || head == "error" || head == "warning") {
    Reply r;
    r.kind = head == "ok"      ? Reply::Kind::kOk
             : head == "error" ? Reply::Kind::kError
                               : Reply::Kind::kWarning;
    std::vector<std::string> rest;
    for (size_t i = 1; i < e.list.size(); ++i) rest.push_back(AtomText(e.list[i]));
    r.text = absl::StrJoin(rest, " ");
    return ServerMessage(r);
  }
  if (head == "server_param" || head == "player_param" || head == "player_type" ||
      head == "change_player_type") {
    return ServerMessage(ServerParamText{std::string(text.substr(0, text.find('\0')))});
  }
  return Unknown(head);
}

absl::StatusOr<std::vector<PlayerCommand>> ParsePlayerCommands(absl::string_view text) {
  MURAL_ASSIGN_OR_RETURN(const std::vector<SExpr> parts, SplitMessages(text));
  std::vector<PlayerCommand> out;
  for (const SExpr& e : parts) {
    MURAL_ASSIGN_OR_RETURN(PlayerCommand c, ParseOneCommand(e));
    out.push_back(std::move(c));
  }
  return out;
}

std::string FormatPlayerCommand(const PlayerCommand& c) {
  using K = PlayerCommand::Kind;
  std::string out;
  auto with = [&](absl::string_view name, std::initializer_list<double> nums) {
    out = absl::StrCat("(", name);
    for (double v : nums) ExactNum(&out, v);
    out += ")";
  };
  switch (c.kind) {
    case K::kDash:
      if (c.has_b) {
        with("dash", {c.a, c.b});
      } else {
        with("dash", {c.a});
      }
      break;
    case K::kTurn:
      with("turn", {c.a});
      break;
    case K::kTurnNeck:
      with("turn_neck", {c.a});
      break;
    case K::kKick:
      with("kick", {c.a, c.b});
      break;
    case K::kMove:
      with("move", {c.a, c.b});
      break;
    case K::kCatch:
      with("catch", {c.a});
      break;
    case K::kTackle:
      with("tackle", {c.a});
      if (!c.text.empty()) out.insert(out.size() - 1, absl::StrCat(" ", c.text));
      break;
    case K::kChangeView:
      out = absl::StrCat("(change_view ", ViewWidthName(c.width),
                         c.quality ? absl::StrCat(" ", ViewQualityName(*c.quality)) : "", ")");
      break;
    case K::kSay:
      out = absl::StrCat("(say ", c.text, ")");
      break;
    case K::kAttentionTo:
      out = absl::StrCat("(attentionto ", c.text, ")");
      break;
    case K::kPointTo:
      out = absl::StrCat("(pointto ", c.text, ")");
      break;
    case K::kEar:
      out = absl::StrCat("(ear ", c.text, ")");
      break;
    case K::kSenseBody:
      out = "(sense_body)";
      break;
    case K::kDone:
      out = "(done)";
      break;
    case K::kBye:
      out = "(bye)";
      break;
    case K::kSynchSee:
      out = "(synch_see)";
      break;
    case K::kScore:
      out = "(score)";
      break;
  }
  return out;
}

absl::StatusOr<ClientInit> ParseClientInit(absl::string_view text) {
  absl::StatusOr<SExpr> e = ParseSExpr(text);
  if (!e.ok()) return IllegalForm(e.status().message());
  ClientInit init;
  const absl::string_view head = e->Head();
  if (head == "reconnect") {
    if (e->list.size() != 3) return IllegalForm("reconnect");
    init.reconnect = true;
    init.team = e->list[1].atom;
    std::optional<int> unum = Int(e->list[2]);
    if (!unum || *unum < 1 || *unum > 11) return IllegalForm("reconnect");
    init.unum = *unum;
    return init;
  }
  if (head != "init") return Unknown(head);
  for (size_t i = 1; i < e->list.size(); ++i) {
    const SExpr& p = e->list[i];
    if (p.is_atom()) {
      if (i != 1) return IllegalForm("init");
      init.team = p.atom;
    } else if (p.Head() == "version" && p.list.size() == 2) {
      std::optional<double> v = p.list[1].AsNumber();
      if (!v) return IllegalForm("init version");
      init.version = *v;
    } else if (p.Head() == "goalie" && p.list.size() == 1) {
      init.goalie = true;
    } else {
      return IllegalForm("init");
    }
  }
  return init;
}

absl::StatusOr<std::vector<TrainerCommand>> ParseTrainerCommands(absl::string_view text) {
  MURAL_ASSIGN_OR_RETURN(const std::vector<SExpr> parts, SplitMessages(text));
  std::vector<TrainerCommand> out;
  for (const SExpr& e : parts) {
    MURAL_ASSIGN_OR_RETURN(TrainerCommand c, ParseTrainerCommand(e));
    out.push_back(std::move(c));
  }
  return out;
}

std::string FormatTrainerCommand(const TrainerCommand& c) {
  using K = TrainerCommand::Kind;
  std::string out;
  switch (c.kind) {
    case K::kStart:
      return "(start)";
    case K::kLook:
      return "(look)";
    case K::kRecover:
      return "(recover)";
    case K::kCheckBall:
      return "(check_ball)";
    case K::kTeamNames:
      return "(team_names)";
    case K::kDone:
      return "(done)";
    case K::kEye:
      return c.on ? "(eye on)" : "(eye off)";
    case K::kEar:
      return c.on ? "(ear on)" : "(ear off)";
    case K::kChangeMode:
      return absl::StrCat("(change_mode ", c.text, ")");
    case K::kSay:
      return absl::StrCat("(say ", c.text, ")");
    case K::kChangePlayerType:
      return absl::StrCat("(change_player_type ", c.team, " ", c.unum, " ", c.player_type, ")");
    case K::kMoveBall:
    case K::kMovePlayer:
      out = c.kind == K::kMoveBall ? "(move (ball)"
                                   : absl::StrCat("(move (player ", c.team, " ", c.unum, ")");
      ExactNum(&out, c.x);
      ExactNum(&out, c.y);
      if (c.angle || c.vx) ExactNum(&out, c.angle.value_or(0));
      if (c.vx && c.vy) {
        ExactNum(&out, *c.vx);
        ExactNum(&out, *c.vy);
      }
      return out + ")";
  }
  return out;
}

std::optional<double> ParamMessage::Number(const std::string& name) const {
  auto it = fields.find(name);
  double v = 0;
  if (it == fields.end() || !absl::SimpleAtod(it->second, &v) || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::optional<ParamMessage> ParseParamMessage(absl::string_view text) {
  absl::StatusOr<SExpr> e = ParseSExpr(text);
  if (!e.ok() || e->Head().empty()) return std::nullopt;
  ParamMessage m;
  m.head = std::string(e->Head());
  for (size_t i = 1; i < e->list.size(); ++i) {
    const SExpr& f = e->list[i];
    if (!f.is_list() || f.list.size() != 2 || f.Head().empty() || f.list[1].is_list()) continue;
    m.fields[std::string(f.Head())] = f.list[1].atom;
  }
  return m;
}

}  // namespace mural::protocol
