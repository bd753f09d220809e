#include "plans/validate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"

namespace mural::plans {
namespace {

// Argument shapes of the primitives. Every primitive in Appendices A and B names the
// player it is about first: `(has-ball A)`, `(pass-ball A B)`.
enum class Shape {
  kRole,           // R
  kRoleRole,       // R R2 (pass-ball: passer and receiver)
  kRoleRect,       // R x1 y1 x2 y2 x3 y3 x4 y4 | R x y width height
  kRolePoint,      // R x y
  kRoleWaypoints,  // R x1 y1 ... xn yn, n >= 1
  kRoleUniform,    // R num (1..11)
  kRoleSymbol,     // R mode
  kRoleBodyFlag,   // R [use_body | no_use_body]
};

struct Primitive {
  absl::string_view name;
  Shape shape;
};

// §4.2.1.
constexpr std::array kConditions = {
    Primitive{"has-ball", Shape::kRole},
    Primitive{"in-rectangle-rel", Shape::kRoleRect},
    Primitive{"in-rectangle-abs", Shape::kRoleRect},
    Primitive{"ready-to-receive-pass", Shape::kRole},
    Primitive{"play-mode", Shape::kRoleSymbol},
    Primitive{"true", Shape::kRole},
    Primitive{"false", Shape::kRole},
    Primitive{"uniform-no", Shape::kRoleUniform},
};

// §4.2.2 (its "goto-position-re" is a typo for goto-position-rel; its second
// "pass-ball-to-area-rel" is the -abs form).
constexpr std::array kActions = {
    Primitive{"goto-area-rel", Shape::kRoleRect},
    Primitive{"goto-area-abs", Shape::kRoleRect},
    Primitive{"goto-position-rel", Shape::kRolePoint},
    Primitive{"goto-position-abs", Shape::kRolePoint},
    Primitive{"dribble-ball-rel", Shape::kRoleWaypoints},
    Primitive{"dribble-ball-abs", Shape::kRoleWaypoints},
    Primitive{"intercept-ball", Shape::kRole},
    Primitive{"pass-ball", Shape::kRoleRole},
    Primitive{"pass-ball-to-area-rel", Shape::kRoleRect},
    Primitive{"pass-ball-to-area-abs", Shape::kRoleRect},
    Primitive{"scan-field", Shape::kRoleBodyFlag},
    Primitive{"goto-ball", Shape::kRole},
};

template <size_t N>
const Primitive* Find(const std::array<Primitive, N>& table, absl::string_view name) {
  for (const Primitive& p : table) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

template <size_t N>
std::string Names(const std::array<Primitive, N>& table) {
  std::vector<absl::string_view> names;
  for (const Primitive& p : table) names.push_back(p.name);
  return absl::StrJoin(names, ", ");
}

// What the lexer accepts as a symbol, so that every valid plan prints to text that parses
// back (plans that arrive as protos never went through the lexer).
bool IsSymbolText(const std::string& s) {
  if (s.empty() || s.size() > 128) return false;
  auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  if (!alpha(s[0])) return false;
  for (char c : s) {
    if (!(alpha(c) || (c >= '0' && c <= '9') || c == '-' || c == '.')) return false;
  }
  return true;
}

// Counts must stay exact when printed and read back as numbers.
constexpr int64_t kMaxCount = int64_t{1} << 53;

class Checker {
 public:
  Checker(const Plan& plan, absl::string_view filename) : plan_(plan), filename_(filename) {}

  absl::Status Run() {
    CheckPlan();
    if (errors_.empty()) return absl::OkStatus();
    if (dropped_ > 0) errors_.push_back(absl::StrFormat("... and %d more errors", dropped_));
    return absl::InvalidArgumentError(absl::StrJoin(errors_, "\n"));
  }

 private:
  // `where` renders the element's path; it is only called for elements without a
  // location, so the happy path builds no strings.
  template <typename Where>
  void Error(SourceLocation loc, const Where& where, absl::string_view message) {
    if (errors_.size() >= kMaxReportedErrors) {
      ++dropped_;
      return;
    }
    if (loc.known()) {
      errors_.push_back(
          absl::StrFormat("%s:%d:%d: error: %s", filename_, loc.line, loc.column, message));
    } else {
      errors_.push_back(absl::StrFormat("%s: error: %s: %s", filename_, where(), message));
    }
  }

  template <typename Where>
  void Symbol(SourceLocation loc, const Where& where, absl::string_view what,
              const std::string& s) {
    if (!IsSymbolText(s)) {
      Error(loc, where,
            absl::StrCat(what, " '", s, "' is not a symbol ([A-Za-z_][A-Za-z0-9_.-]*)"));
    }
  }

  template <typename Where>
  void Count(SourceLocation loc, const Where& where, absl::string_view what, int64_t n) {
    if (n < 0) {
      Error(loc, where, absl::StrCat(what, " count is negative"));
    } else if (n > kMaxCount) {
      Error(loc, where, absl::StrCat(what, " count is larger than 2^53"));
    }
  }

  void CheckPlan() {
    auto plan_where = [] { return std::string("plan"); };
    if (plan_.name.empty()) {
      Error(plan_.loc, plan_where, "the plan has no name");
    } else {
      Symbol(plan_.loc, plan_where, "plan name", plan_.name);
    }
    Count(plan_.loc, plan_where, "plan success", plan_.success);
    Count(plan_.loc, plan_where, "plan failure", plan_.failure);
    if (const auto& limit = plan_.rotation_limit) {
      if (!(limit->max_rotation >= 0 && limit->max_rotation <= 180)) {
        Error(plan_.loc, plan_where,
              absl::StrCat("rotation-limit max-rotation ", limit->max_rotation,
                           " is outside [0, 180]"));
      }
      if (!(limit->increment >= 0 && limit->increment <= 90)) {
        Error(plan_.loc, plan_where,
              absl::StrCat("rotation-limit rotation-increment ", limit->increment,
                           " is outside [0, 90]"));
      } else if (limit->increment == 0 && limit->max_rotation > 0) {
        Error(plan_.loc, plan_where,
              "rotation-limit rotation-increment must be positive when max-rotation is");
      }
    }
    if (plan_.steps.empty()) Error(plan_.loc, plan_where, "the plan has no steps");

    std::set<int> numbers;
    for (const Step& step : plan_.steps) {
      auto where = [&] { return absl::StrCat("step ", step.number); };
      if (step.number < 0) Error(step.loc, where, "step numbers must be non-negative");
      if (!numbers.insert(step.number).second) {
        Error(step.loc, where, absl::StrCat("step number ", step.number, " is used twice"));
      }
    }
    for (const Step& step : plan_.steps) CheckStep(step, numbers);
  }

  void CheckStep(const Step& step, const std::set<int>& numbers) {
    auto where = [&] { return absl::StrCat("step ", step.number); };
    if (step.is_goto()) {
      if (*step.goto_step == step.number) {
        Error(step.loc, where, "a step cannot go to itself");
      } else if (!numbers.count(*step.goto_step)) {
        Error(step.loc, where,
              absl::StrCat("goto names step ", *step.goto_step, ", which the plan does not have"));
      }
      if (!step.precondition.roles.empty() || !step.postcondition.roles.empty() ||
          !step.cases.empty()) {
        Error(step.loc, where, "a (goto ...) step has no conditions or cases");
      }
      return;
    }
    const std::vector<std::string> roles = step.Roles();
    if (roles.empty()) Error(step.precondition.loc, where, "the precondition names no role");
    CheckConditionSet(step, step.precondition, "precondition", roles);
    CheckConditionSet(step, step.postcondition, "postcondition", roles);
    // Both sets must speak for the same roles: each agent checks its own perspective.
    std::set<std::string> pre(roles.begin(), roles.end());
    std::set<std::string> post;
    for (const RolePerspective& r : step.postcondition.roles) post.insert(r.role);
    for (const std::string& r : pre) {
      if (!post.count(r)) {
        Error(step.postcondition.loc, where,
              absl::StrCat("role ", r, " is in the precondition but not in the postcondition"));
      }
    }
    for (const std::string& r : post) {
      if (!pre.count(r)) {
        Error(step.postcondition.loc, where,
              absl::StrCat("role ", r, " is in the postcondition but not in the precondition"));
      }
    }
    for (size_t i = 0; i < step.cases.size(); ++i) CheckCase(step, step.cases[i], i, roles);
  }

  void CheckConditionSet(const Step& step, const ConditionSet& set, absl::string_view which,
                         const std::vector<std::string>& roles) {
    auto where = [&] { return absl::StrCat("step ", step.number, ", ", which); };
    if (set.timeout < 0) {
      Error(set.loc, where, absl::StrCat("timeout must be non-negative, found ", set.timeout));
    }
    std::set<absl::string_view> seen;
    for (const RolePerspective& role : set.roles) {
      auto role_where = [&] { return absl::StrCat(where(), ", role ", role.role); };
      Symbol(role.loc, role_where, "role name", role.role);
      if (!seen.insert(role.role).second) {
        Error(role.loc, role_where,
              absl::StrCat("role ", role.role, " appears twice in the ", which));
      }
      for (size_t i = 0; i < role.conditions.size(); ++i) {
        const Condition& cond = role.conditions[i];
        auto cond_where = [&] { return absl::StrCat(role_where(), ", condition ", i + 1); };
        const Primitive* p = Find(kConditions, cond.name);
        for (const Arg& a : cond.args) {
          if (a.is_symbol())
            Symbol(a.loc.known() ? a.loc : cond.loc, cond_where, "argument", a.symbol);
        }
        if (!p) {
          Error(cond.loc, cond_where,
                absl::StrCat("unknown condition '", cond.name, "' (expected one of ",
                             Names(kConditions), ")"));
          continue;
        }
        CheckArgs(cond.name, p->shape, cond.args, cond.loc, cond_where, roles);
      }
    }
  }

  void CheckCase(const Step& step, const Case& c, size_t index,
                 const std::vector<std::string>& roles) {
    auto where = [&] { return absl::StrCat("step ", step.number, ", case ", index + 1); };
    if (c.plan != plan_.name) {
      Error(c.loc, where,
            absl::StrCat("case names plan ", c.plan, " but sits in plan ", plan_.name));
    }
    if (c.step != step.number) {
      Error(c.loc, where,
            absl::StrCat("case names step ", c.step, " but sits in step ", step.number));
    }
    const bool role_ok = std::find(roles.begin(), roles.end(), c.role) != roles.end();
    if (!role_ok) {
      Error(
          c.loc, where,
          absl::StrCat("case names role ", c.role, ", which step ", step.number, " does not have"));
    }
    if (!(c.gridunit > 0)) {
      Error(c.loc, where, absl::StrCat("gridunit must be positive, found ", c.gridunit));
    }
    Count(c.loc, where, "success", c.success);
    Count(c.loc, where, "failure", c.failure);
    if (c.action_sequence.empty()) Error(c.loc, where, "the action-sequence is empty");
    for (size_t i = 0; i < c.action_sequence.size(); ++i) {
      const Action& a = c.action_sequence[i];
      auto action_where = [&] { return absl::StrCat(where(), ", action ", i + 1); };
      const Primitive* p = Find(kActions, a.name);
      for (const Arg& arg : a.args) {
        if (arg.is_symbol()) {
          Symbol(arg.loc.known() ? arg.loc : a.loc, action_where, "argument", arg.symbol);
        }
      }
      if (!p) {
        Error(
            a.loc, action_where,
            absl::StrCat("unknown action '", a.name, "' (expected one of ", Names(kActions), ")"));
        continue;
      }
      if (!CheckArgs(a.name, p->shape, a.args, a.loc, action_where, roles)) continue;
      if (role_ok && a.args[0].symbol != c.role) {
        Error(a.args[0].loc.known() ? a.args[0].loc : a.loc, action_where,
              absl::StrCat("an action of role ", c.role, "'s case must be ", c.role,
                           "'s own, found ", a.args[0].symbol));
      }
    }
  }

  // Checks a primitive's arguments against its shape; false when they do not fit.
  template <typename Where>
  bool CheckArgs(absl::string_view name, Shape shape, const std::vector<Arg>& args,
                 SourceLocation loc, const Where& where, const std::vector<std::string>& roles) {
    auto at = [&](size_t i) { return i < args.size() && args[i].loc.known() ? args[i].loc : loc; };
    auto is_role = [&](size_t i) {
      if (i >= args.size() || !args[i].is_symbol()) {
        Error(at(i), where, absl::StrCat("(", name, " ...) needs a role name as argument ", i + 1));
        return false;
      }
      if (std::find(roles.begin(), roles.end(), args[i].symbol) == roles.end()) {
        Error(at(i), where,
              absl::StrCat("role ", args[i].symbol,
                           " is not a role of this step (roles: ", absl::StrJoin(roles, " "), ")"));
        return false;
      }
      return true;
    };
    auto numbers_from = [&](size_t first, absl::string_view expected) {
      for (size_t i = first; i < args.size(); ++i) {
        if (!args[i].is_number()) {
          Error(at(i), where,
                absl::StrCat("(", name, " ...) expects ", expected, ", found '", args[i].symbol,
                             "'"));
          return false;
        }
      }
      return true;
    };
    auto arity = [&](absl::string_view expected) {
      Error(
          loc, where,
          absl::StrCat("(", name, " ...) takes ", expected, ", found ", args.size(), " arguments"));
      return false;
    };

    if (!is_role(0)) return false;
    const size_t rest = args.size() - 1;
    switch (shape) {
      case Shape::kRole:
        return rest == 0 || arity("a role");
      case Shape::kRoleRole:
        if (rest != 1) return arity("two roles");
        if (!is_role(1)) return false;
        if (args[1].symbol == args[0].symbol) {
          Error(at(1), where, "a player cannot pass to itself");
          return false;
        }
        return true;
      case Shape::kRoleRect:
        if (rest != 8 && rest != 4) {
          return arity("a role and 8 corner coordinates or x y width height");
        }
        if (!numbers_from(1, "numbers")) return false;
        if (rest == 4) {
          for (size_t i : {size_t{3}, size_t{4}}) {
            if (args[i].number > 0) continue;
            Error(at(i), where,
                  absl::StrCat("a rectangle's ", i == 3 ? "width" : "height",
                               " must be positive, found ", args[i].number));
            return false;
          }
        }
        return true;
      case Shape::kRolePoint:
        if (rest != 2) return arity("a role and x y");
        return numbers_from(1, "numbers");
      case Shape::kRoleWaypoints:
        if (rest < 2 || rest % 2 != 0) return arity("a role and x y pairs of waypoints");
        return numbers_from(1, "numbers");
      case Shape::kRoleUniform:
        if (rest != 1) return arity("a role and a uniform number");
        if (!numbers_from(1, "a uniform number")) return false;
        if (!(args[1].number >= 1 && args[1].number <= 11) ||
            args[1].number != std::floor(args[1].number)) {
          Error(at(1), where, "a uniform number is an integer from 1 to 11");
          return false;
        }
        return true;
      case Shape::kRoleSymbol:
        if (rest != 1) return arity("a role and a play mode");
        if (!args[1].is_symbol()) {
          Error(at(1), where, "a play mode is a symbol such as play_on");
          return false;
        }
        return true;
      case Shape::kRoleBodyFlag:
        if (rest > 1) return arity("a role and optionally use_body or no_use_body");
        if (rest == 1 && !(args[1].is_symbol() &&
                           (args[1].symbol == "use_body" || args[1].symbol == "no_use_body"))) {
          Error(at(1), where, "expected use_body or no_use_body");
          return false;
        }
        return true;
    }
    return false;
  }

  const Plan& plan_;
  absl::string_view filename_;
  std::vector<std::string> errors_;
  int dropped_ = 0;
};

}  // namespace

absl::Status ValidatePlan(const Plan& plan, absl::string_view filename) {
  return Checker(plan, filename).Run();
}

bool IsKnownCondition(absl::string_view name) { return Find(kConditions, name) != nullptr; }
bool IsKnownAction(absl::string_view name) { return Find(kActions, name) != nullptr; }

}  // namespace mural::plans
