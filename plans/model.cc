#include "plans/model.h"

#include <utility>

namespace mural::plans {

Arg Arg::Symbol(std::string s, SourceLocation loc) {
  Arg a;
  a.kind = Kind::kSymbol;
  a.symbol = std::move(s);
  a.loc = loc;
  return a;
}

Arg Arg::Number(double v, SourceLocation loc) {
  Arg a;
  a.kind = Kind::kNumber;
  a.number = v == 0 ? 0.0 : v;  // one zero: -0 would print differently
  a.loc = loc;
  return a;
}

// Equality compares content only; locations are for error messages.
bool operator==(const Arg& a, const Arg& b) {
  if (a.kind != b.kind) return false;
  return a.is_number() ? a.number == b.number : a.symbol == b.symbol;
}

bool operator==(const Condition& a, const Condition& b) {
  return a.negated == b.negated && a.name == b.name && a.args == b.args;
}

bool operator==(const RolePerspective& a, const RolePerspective& b) {
  return a.role == b.role && a.priority == b.priority && a.conditions == b.conditions;
}

bool operator==(const ConditionSet& a, const ConditionSet& b) {
  return a.timeout == b.timeout && a.roles == b.roles;
}

bool operator==(const Action& a, const Action& b) { return a.name == b.name && a.args == b.args; }

bool operator==(const Case& a, const Case& b) {
  return a.plan == b.plan && a.role == b.role && a.step == b.step && a.gridunit == b.gridunit &&
         a.success == b.success && a.failure == b.failure && a.rotation == b.rotation &&
         a.opponent_constellation == b.opponent_constellation &&
         a.action_sequence == b.action_sequence;
}

bool operator==(const Step& a, const Step& b) {
  return a.number == b.number && a.goto_step == b.goto_step && a.precondition == b.precondition &&
         a.postcondition == b.postcondition && a.cases == b.cases;
}

bool operator==(const Plan& a, const Plan& b) {
  return a.name == b.name && a.success == b.success && a.failure == b.failure &&
         a.rotation_limit == b.rotation_limit && a.steps == b.steps;
}

std::vector<std::string> Step::Roles() const {
  std::vector<std::string> roles;
  roles.reserve(precondition.roles.size());
  for (const RolePerspective& r : precondition.roles) roles.push_back(r.role);
  return roles;
}

const Step* Plan::FindStep(int number) const {
  for (const Step& s : steps) {
    if (s.number == number) return &s;
  }
  return nullptr;
}

Step* Plan::FindStep(int number) {
  return const_cast<Step*>(std::as_const(*this).FindStep(number));
}

size_t Plan::CaseCount() const {
  size_t n = 0;
  for (const Step& s : steps) n += s.cases.size();
  return n;
}

}  // namespace mural::plans
