#include "plans/parser.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "base/read_file.h"
#include "base/status_macros.h"
#include "plans/internal/lexer.h"
#include "plans/validate.h"

namespace mural::plans {
namespace {

using internal::Lexer;
using internal::Token;
using Kind = internal::Token::Kind;

// Recursive descent over the fixed grammar of Fig. 4.4. Each Parse* method starts with the
// current token just after the section's keyword and consumes its closing ')'. Methods
// return false after recording the first error; nothing is recovered.
class SyntaxReader {
 public:
  SyntaxReader(absl::string_view text, absl::string_view filename)
      : lexer_(text), filename_(filename) {
    Advance();
  }

  absl::StatusOr<Plan> Read() {
    Plan plan;
    if (!ReadPlan(&plan)) return absl::InvalidArgumentError(error_);
    return plan;
  }

 private:
  void Advance() {
    // Track unclosed '(' so that running out of input can say which one is open.
    const bool after_open = tok_.kind == Kind::kOpen;
    if (after_open) {
      open_.push_back({tok_.loc, {}});
    } else if (tok_.kind == Kind::kClose && !open_.empty()) {
      open_.pop_back();
    }
    tok_ = lexer_.Next();
    if (after_open && tok_.kind == Kind::kSymbol) open_.back().keyword = tok_.text;
    if (tok_.kind == Kind::kError && error_.empty()) {
      error_ = Format(tok_.loc, lexer_.error());
    }
  }

  std::string Format(SourceLocation loc, absl::string_view message) const {
    return absl::StrFormat("%s:%d:%d: error: %s", filename_, loc.line, loc.column, message);
  }

  bool Fail(SourceLocation loc, absl::string_view message) {
    if (error_.empty()) error_ = Format(loc, message);
    return false;
  }

  // Describes the current token for "expected X, found Y" messages.
  std::string Found() const {
    switch (tok_.kind) {
      case Kind::kOpen:
        return "'('";
      case Kind::kClose:
        return "')'";
      case Kind::kEnd:
        return "end of input";
      case Kind::kSymbol:
        return absl::StrCat("'", tok_.text, "'");
      case Kind::kNumber:
        return absl::StrCat("number ", tok_.text);
      case Kind::kError:
        return "invalid token";
    }
    return "?";
  }

  bool Expected(absl::string_view what) {
    if (tok_.kind == Kind::kError) return false;  // the lexer's message is more precise
    if (tok_.kind == Kind::kEnd && !open_.empty()) {
      const OpenParen& open = open_.back();
      const std::string section =
          open.keyword.empty() ? std::string("'('") : absl::StrCat("(", open.keyword, " ...)");
      return Fail(tok_.loc, absl::StrFormat("expected ')' to close %s opened at %d:%d, found "
                                            "end of input",
                                            section, open.loc.line, open.loc.column));
    }
    return Fail(tok_.loc, absl::StrCat("expected ", what, ", found ", Found()));
  }

  bool ExpectOpen(absl::string_view what) {
    if (tok_.kind != Kind::kOpen) return Expected(absl::StrCat("'(' to start ", what));
    Advance();
    return true;
  }

  bool ExpectClose(absl::string_view what) {
    if (tok_.kind != Kind::kClose) return Expected(absl::StrCat("')' to close ", what));
    Advance();
    return true;
  }

  bool ExpectKeyword(absl::string_view keyword) {
    if (tok_.kind != Kind::kSymbol || tok_.text != keyword) {
      return Expected(absl::StrCat("'", keyword, "'"));
    }
    Advance();
    return true;
  }

  bool ReadSymbol(absl::string_view what, std::string* out, SourceLocation* loc = nullptr) {
    if (tok_.kind != Kind::kSymbol) return Expected(what);
    out->assign(tok_.text.data(), tok_.text.size());
    if (loc) *loc = tok_.loc;
    Advance();
    return true;
  }

  bool ReadNumber(absl::string_view what, double* out) {
    if (tok_.kind != Kind::kNumber) return Expected(what);
    *out = tok_.number;
    Advance();
    return true;
  }

  template <typename Int>
  bool ReadInteger(absl::string_view what, Int* out) {
    if (tok_.kind != Kind::kNumber) return Expected(what);
    const double v = tok_.number;
    // The bound keeps every accepted value exact in a double (counts travel as doubles
    // nowhere, but 2^53 is also far beyond any trial count).
    const double limit =
        std::min(static_cast<double>(std::numeric_limits<Int>::max()), 9007199254740992.0);
    if (v != std::floor(v) || v > limit || v < -limit) {
      return Fail(tok_.loc, absl::StrCat("expected ", what, ", found ", tok_.text));
    }
    *out = static_cast<Int>(v);
    Advance();
    return true;
  }

  // Opens a `(keyword` section and returns the keyword, or fails naming the choices.
  bool OpenSection(absl::string_view context, absl::string_view choices, absl::string_view* keyword,
                   SourceLocation* loc) {
    *loc = tok_.loc;
    if (tok_.kind != Kind::kOpen) {
      return Expected(absl::StrCat("'(' to start ", choices, " in ", context));
    }
    Advance();
    if (tok_.kind != Kind::kSymbol) return Expected(absl::StrCat(choices, " in ", context));
    *keyword = tok_.text;
    Advance();
    return true;
  }

  bool Unknown(SourceLocation loc, absl::string_view keyword, absl::string_view context,
               absl::string_view choices) {
    return Fail(loc, absl::StrCat("unknown section '", keyword, "' in ", context, " (expected ",
                                  choices, ")"));
  }

  bool Duplicate(SourceLocation loc, absl::string_view keyword, absl::string_view context) {
    return Fail(loc, absl::StrCat("duplicate (", keyword, " ...) in ", context));
  }

  bool ReadPlan(Plan* plan) {
    plan->loc = tok_.loc;
    if (!ExpectOpen("the plan") || !ExpectKeyword("plan") ||
        !ReadSymbol("a plan name", &plan->name)) {
      return false;
    }
    constexpr absl::string_view kChoices = "success, failure, rotation-limit or step";
    bool seen_success = false, seen_failure = false;
    while (tok_.kind != Kind::kClose) {
      absl::string_view kw;
      SourceLocation loc;
      if (!OpenSection("plan", kChoices, &kw, &loc)) return false;
      if (kw == "success" || kw == "failure") {
        bool& seen = kw == "success" ? seen_success : seen_failure;
        if (seen) return Duplicate(loc, kw, "plan");
        seen = true;
        int64_t* count = kw == "success" ? &plan->success : &plan->failure;
        if (!ReadInteger(absl::StrCat("an integer ", kw, " count"), count) ||
            !ExpectClose(absl::StrCat("(", kw, " ...)"))) {
          return false;
        }
      } else if (kw == "rotation-limit") {
        if (plan->rotation_limit) return Duplicate(loc, kw, "plan");
        RotationLimit limit;
        if (!ReadNumber("a max-rotation in degrees", &limit.max_rotation) ||
            !ReadNumber("a rotation-increment in degrees", &limit.increment) ||
            !ExpectClose("(rotation-limit ...)")) {
          return false;
        }
        plan->rotation_limit = limit;
      } else if (kw == "step") {
        Step& step = plan->steps.emplace_back();
        step.loc = loc;
        if (!ReadStep(&step)) return false;
      } else {
        return Unknown(loc, kw, "plan", kChoices);
      }
    }
    Advance();  // the plan's ')'
    if (tok_.kind != Kind::kEnd) return Expected("end of input after the plan");
    return error_.empty();
  }

  bool ReadStep(Step* step) {
    if (!ReadInteger("a step number", &step->number)) return false;
    const std::string context = absl::StrCat("step ", step->number);
    constexpr absl::string_view kChoices =
        "precondition, postcondition, application-knowledge or goto";
    bool seen_pre = false, seen_post = false, seen_knowledge = false;
    while (tok_.kind != Kind::kClose) {
      absl::string_view kw;
      SourceLocation loc;
      if (!OpenSection(context, kChoices, &kw, &loc)) return false;
      if (kw == "precondition" || kw == "postcondition") {
        bool& seen = kw == "precondition" ? seen_pre : seen_post;
        if (seen) return Duplicate(loc, kw, context);
        seen = true;
        ConditionSet* set = kw == "precondition" ? &step->precondition : &step->postcondition;
        set->loc = loc;
        if (!ReadConditionSet(kw, set)) return false;
      } else if (kw == "application-knowledge") {
        if (seen_knowledge) return Duplicate(loc, kw, context);
        seen_knowledge = true;
        if (!ReadKnowledge(step)) return false;
      } else if (kw == "goto") {
        if (step->goto_step) return Duplicate(loc, kw, context);
        int target = 0;
        if (!ReadInteger("a step number to go to", &target) || !ExpectClose("(goto ...)")) {
          return false;
        }
        step->goto_step = target;
      } else {
        return Unknown(loc, kw, context, kChoices);
      }
    }
    if (step->goto_step && (seen_pre || seen_post || seen_knowledge)) {
      return Fail(step->loc,
                  absl::StrCat(context, ": a (goto ...) step has no conditions or cases"));
    }
    if (!step->goto_step && !seen_pre) {
      return Fail(tok_.loc, absl::StrCat("expected (precondition ...) in ", context));
    }
    if (!step->goto_step && !seen_post) {
      return Fail(tok_.loc, absl::StrCat("expected (postcondition ...) in ", context));
    }
    Advance();
    return true;
  }

  bool ReadConditionSet(absl::string_view which, ConditionSet* set) {
    constexpr absl::string_view kChoices = "timeout or role";
    bool seen_timeout = false;
    while (tok_.kind != Kind::kClose) {
      absl::string_view kw;
      SourceLocation loc;
      if (!OpenSection(which, kChoices, &kw, &loc)) return false;
      if (kw == "timeout") {
        if (seen_timeout) return Duplicate(loc, kw, which);
        seen_timeout = true;
        if (!ReadInteger("an integer timeout in cycles", &set->timeout) ||
            !ExpectClose("(timeout ...)")) {
          return false;
        }
      } else if (kw == "role") {
        RolePerspective& role = set->roles.emplace_back();
        role.loc = loc;
        if (!ReadSymbol("a role name", &role.role) ||
            !ReadInteger("an integer role priority", &role.priority)) {
          return false;
        }
        while (tok_.kind != Kind::kClose) {
          Condition& cond = role.conditions.emplace_back();
          if (!ReadCondition(&cond)) return false;
        }
        Advance();
      } else {
        return Unknown(loc, kw, which, kChoices);
      }
    }
    Advance();
    return true;
  }

  // Arguments of a condition or action: symbols and numbers up to the closing ')'.
  bool ReadArgs(absl::string_view what, std::vector<Arg>* args) {
    while (tok_.kind != Kind::kClose) {
      if (tok_.kind == Kind::kSymbol) {
        args->push_back(Arg::Symbol(std::string(tok_.text), tok_.loc));
      } else if (tok_.kind == Kind::kNumber) {
        args->push_back(Arg::Number(tok_.number, tok_.loc));
      } else {
        return Expected(absl::StrCat("a symbol, a number or ')' in ", what));
      }
      Advance();
    }
    Advance();
    return true;
  }

  bool ReadCondition(Condition* cond) {
    cond->loc = tok_.loc;
    if (!ExpectOpen("a condition")) return false;
    if (tok_.kind == Kind::kSymbol && tok_.text == "not") {
      cond->negated = true;
      Advance();
    }
    if (!ReadSymbol("a condition name", &cond->name)) return false;
    return ReadArgs(absl::StrCat("(", cond->name, " ...)"), &cond->args);
  }

  bool ReadKnowledge(Step* step) {
    while (tok_.kind != Kind::kClose) {
      absl::string_view kw;
      SourceLocation loc;
      if (!OpenSection("application-knowledge", "case", &kw, &loc)) return false;
      if (kw != "case") return Unknown(loc, kw, "application-knowledge", "case");
      Case& c = step->cases.emplace_back();
      c.loc = loc;
      if (!ReadCase(&c)) return false;
    }
    Advance();
    return true;
  }

  bool ReadCase(Case* c) {
    if (!ReadSymbol("the case's plan name", &c->plan) ||
        !ReadSymbol("the case's role name", &c->role) ||
        !ReadInteger("the case's step number", &c->step)) {
      return false;
    }
    constexpr absl::string_view kChoices =
        "gridunit, success, failure, rotation, opponent-constellation or action-sequence";
    bool seen_grid = false, seen_success = false, seen_failure = false, seen_rotation = false,
         seen_opponents = false, seen_actions = false;
    while (tok_.kind != Kind::kClose) {
      absl::string_view kw;
      SourceLocation loc;
      if (!OpenSection("case", kChoices, &kw, &loc)) return false;
      auto once = [&](bool& seen) {
        if (seen) return Duplicate(loc, kw, "case");
        seen = true;
        return true;
      };
      if (kw == "gridunit" || kw == "grid-unit") {
        if (!once(seen_grid) || !ReadNumber("a grid unit", &c->gridunit) ||
            !ExpectClose("(gridunit ...)")) {
          return false;
        }
      } else if (kw == "success" || kw == "failure") {
        int64_t* count = kw == "success" ? &c->success : &c->failure;
        if (!once(kw == "success" ? seen_success : seen_failure) ||
            !ReadInteger(absl::StrCat("an integer ", kw, " count"), count) ||
            !ExpectClose(absl::StrCat("(", kw, " ...)"))) {
          return false;
        }
      } else if (kw == "rotation") {
        if (!once(seen_rotation) || !ReadNumber("a rotation in degrees", &c->rotation) ||
            !ExpectClose("(rotation ...)")) {
          return false;
        }
      } else if (kw == "opponent-constellation") {
        if (!once(seen_opponents)) return false;
        while (tok_.kind != Kind::kClose) {
          GridCell& cell = c->opponent_constellation.emplace_back();
          if (!ExpectOpen("a grid cell (x y)") || !ReadInteger("an integer grid x", &cell.x) ||
              !ReadInteger("an integer grid y", &cell.y) || !ExpectClose("the grid cell")) {
            return false;
          }
        }
        Advance();
      } else if (kw == "action-sequence") {
        if (!once(seen_actions)) return false;
        while (tok_.kind != Kind::kClose) {
          Action& action = c->action_sequence.emplace_back();
          action.loc = tok_.loc;
          if (!ExpectOpen("an action") || !ReadSymbol("an action name", &action.name) ||
              !ReadArgs(absl::StrCat("(", action.name, " ...)"), &action.args)) {
            return false;
          }
        }
        Advance();
      } else {
        return Unknown(loc, kw, "case", kChoices);
      }
    }
    if (!seen_actions) {
      return Fail(tok_.loc, "expected (action-sequence ...) in case");
    }
    Advance();
    return true;
  }

  struct OpenParen {
    SourceLocation loc;
    absl::string_view keyword;  // the symbol after '(', if any
  };

  Lexer lexer_;
  absl::string_view filename_;
  Token tok_;
  std::vector<OpenParen> open_;
  std::string error_;  // first error, formatted; empty while all is well
};

}  // namespace

absl::StatusOr<Plan> ReadPlanSyntax(absl::string_view text, absl::string_view filename,
                                    const ParseOptions& options) {
  if (text.size() > options.max_bytes) {
    return absl::ResourceExhaustedError(
        absl::StrFormat("%s: error: input is %d bytes, more than the limit of %d", filename,
                        text.size(), options.max_bytes));
  }
  return SyntaxReader(text, filename).Read();
}

absl::StatusOr<Plan> ParsePlan(absl::string_view text, absl::string_view filename,
                               const ParseOptions& options) {
  MURAL_ASSIGN_OR_RETURN(Plan plan, ReadPlanSyntax(text, filename, options));
  MURAL_RETURN_IF_ERROR(ValidatePlan(plan, filename));
  return plan;
}

absl::StatusOr<Plan> ParsePlanFile(const std::string& path, const ParseOptions& options) {
  MURAL_ASSIGN_OR_RETURN(const std::string text, ReadSmallFile(path, options.max_bytes));
  return ParsePlan(text, path, options);
}

}  // namespace mural::plans
