// The MuRAL-PL plan model (dissertation §4.2, Fig. 4.4): plans, steps, conditions,
// role perspectives and the cases of each step's application knowledge.
//
// This is the data every other component shares: the parser builds it, the printer writes
// it, merge combines it, proto_convert moves it across the wire. It knows nothing about
// soccer physics.
//
//   absl::StatusOr<Plan> plan = ParsePlanFile("plans/library/givengo.mpl");
//   for (const Step& step : plan->steps) { ... step.cases ... }
//
// Source locations are carried for error messages only: they never take part in equality,
// printing, hashing or proto conversion.
#ifndef MURAL_PLANS_MODEL_H_
#define MURAL_PLANS_MODEL_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mural::plans {

// 1-based line and column (in bytes) of where an element starts; 0 when unknown (the
// element did not come from text, e.g. it arrived as a proto message).
struct SourceLocation {
  int line = 0;
  int column = 0;
  bool known() const { return line > 0; }
};

// One argument of a condition or action: a symbol (role, play mode, keyword) or a number.
struct Arg {
  enum class Kind { kSymbol, kNumber };

  static Arg Symbol(std::string s, SourceLocation loc = {});
  static Arg Number(double v, SourceLocation loc = {});

  bool is_number() const { return kind == Kind::kNumber; }
  bool is_symbol() const { return kind == Kind::kSymbol; }

  Kind kind = Kind::kSymbol;
  double number = 0;
  std::string symbol;
  SourceLocation loc;
};
bool operator==(const Arg& a, const Arg& b);

// `(has-ball A)`, `(not has-ball B)`, `(in-rectangle-rel B x1 y1 ... x4 y4)`.
struct Condition {
  bool negated = false;
  std::string name;
  std::vector<Arg> args;
  SourceLocation loc;
};
bool operator==(const Condition& a, const Condition& b);

// `(role A -1 COND...)`: the conditions seen from one role's perspective.
struct RolePerspective {
  std::string role;
  int priority = -1;
  std::vector<Condition> conditions;
  SourceLocation loc;
};
bool operator==(const RolePerspective& a, const RolePerspective& b);

// A precondition or postcondition: a timeout in cycles and one perspective per role.
struct ConditionSet {
  int timeout = 0;  // 0: the condition must match or fail on the first try (§4.2)
  std::vector<RolePerspective> roles;
  SourceLocation loc;
};
bool operator==(const ConditionSet& a, const ConditionSet& b);

// `(pass-ball A B)`, `(dribble-ball-rel A 6.75 0.75)`.
struct Action {
  std::string name;
  std::vector<Arg> args;
  SourceLocation loc;
};
bool operator==(const Action& a, const Action& b);

struct GridCell {
  int x = 0;
  int y = 0;
  friend bool operator==(const GridCell&, const GridCell&) = default;
  friend auto operator<=>(const GridCell&, const GridCell&) = default;
};

// A case of a step's application knowledge (§3.3, Fig. 4.4). Only plan, role, step and
// the action sequence are required in text; the rest default as below.
struct Case {
  static constexpr double kDefaultGridUnit = 1.5;  // Appendix B's grid unit

  std::string plan;
  std::string role;
  int step = 0;
  double gridunit = kDefaultGridUnit;
  int64_t success = 0;
  int64_t failure = 0;
  double rotation = 0;  // degrees the stored scenario was offset from the view direction
  std::vector<GridCell> opponent_constellation;
  std::vector<Action> action_sequence;
  SourceLocation loc;
};
bool operator==(const Case& a, const Case& b);

// A plan step, or a `(goto N)` step (Appendix A.5), which has no conditions or cases.
struct Step {
  int number = 0;
  std::optional<int> goto_step;
  ConditionSet precondition;
  ConditionSet postcondition;
  std::vector<Case> cases;
  SourceLocation loc;

  bool is_goto() const { return goto_step.has_value(); }
  // Roles named in the precondition, in order of appearance.
  std::vector<std::string> Roles() const;
};
bool operator==(const Step& a, const Step& b);

struct RotationLimit {
  double max_rotation = 0;  // [0, 180] degrees, centred on the view direction
  double increment = 0;     // [0, 90] degrees
  friend bool operator==(const RotationLimit&, const RotationLimit&) = default;
};

struct Plan {
  std::string name;
  int64_t success = 0;  // plan-level counts (Appendix B)
  int64_t failure = 0;
  std::optional<RotationLimit> rotation_limit;
  std::vector<Step> steps;
  SourceLocation loc;

  // The step with this number, or nullptr.
  const Step* FindStep(int number) const;
  Step* FindStep(int number);
  size_t CaseCount() const;
};
bool operator==(const Plan& a, const Plan& b);

}  // namespace mural::plans

#endif  // MURAL_PLANS_MODEL_H_
