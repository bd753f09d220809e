#include "plans/proto_convert.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "plans/validate.h"

namespace mural::plans {
namespace {

void ArgsToProto(const std::vector<Arg>& args,
                 google::protobuf::RepeatedPtrField<mural::v1::Arg>* out) {
  out->Reserve(static_cast<int>(args.size()));
  for (const Arg& a : args) {
    mural::v1::Arg* p = out->Add();
    if (a.is_number()) {
      p->set_number(a.number);
    } else {
      p->set_symbol(a.symbol);
    }
  }
}

absl::Status ArgsFromProto(const google::protobuf::RepeatedPtrField<mural::v1::Arg>& in,
                           absl::string_view where, std::vector<Arg>* out) {
  out->reserve(in.size());
  for (const mural::v1::Arg& p : in) {
    switch (p.value_case()) {
      case mural::v1::Arg::kSymbol:
        out->push_back(Arg::Symbol(p.symbol()));
        break;
      case mural::v1::Arg::kNumber:
        if (!std::isfinite(p.number())) {
          return absl::InvalidArgumentError(absl::StrCat(where, ": a number is not finite"));
        }
        out->push_back(Arg::Number(p.number()));
        break;
      case mural::v1::Arg::VALUE_NOT_SET:
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": an argument has neither symbol nor number"));
    }
  }
  return absl::OkStatus();
}

void ConditionSetToProto(const ConditionSet& set, mural::v1::ConditionSet* out) {
  out->set_timeout(set.timeout);
  for (const RolePerspective& r : set.roles) {
    mural::v1::RolePerspective* pr = out->add_roles();
    pr->set_role(r.role);
    pr->set_priority(r.priority);
    for (const Condition& c : r.conditions) {
      mural::v1::Condition* pc = pr->add_conditions();
      pc->set_negated(c.negated);
      pc->set_name(c.name);
      ArgsToProto(c.args, pc->mutable_args());
    }
  }
}

absl::Status ConditionSetFromProto(const mural::v1::ConditionSet& in, absl::string_view where,
                                   ConditionSet* out) {
  out->timeout = in.timeout();
  for (const mural::v1::RolePerspective& pr : in.roles()) {
    RolePerspective& r = out->roles.emplace_back();
    r.role = pr.role();
    r.priority = pr.priority();
    for (const mural::v1::Condition& pc : pr.conditions()) {
      Condition& c = r.conditions.emplace_back();
      c.negated = pc.negated();
      c.name = pc.name();
      MURAL_RETURN_IF_ERROR(ArgsFromProto(pc.args(), where, &c.args));
    }
  }
  return absl::OkStatus();
}

}  // namespace

mural::v1::Case ToProto(const Case& c) {
  mural::v1::Case pc;
  pc.set_plan(c.plan);
  pc.set_role(c.role);
  pc.set_step(c.step);
  pc.set_gridunit(c.gridunit);
  pc.set_success(c.success);
  pc.set_failure(c.failure);
  pc.set_rotation(c.rotation);
  for (const GridCell& g : c.opponent_constellation) {
    mural::v1::GridCell* pg = pc.add_opponent_constellation();
    pg->set_x(g.x);
    pg->set_y(g.y);
  }
  for (const Action& a : c.action_sequence) {
    mural::v1::Action* pa = pc.add_action_sequence();
    pa->set_name(a.name);
    ArgsToProto(a.args, pa->mutable_args());
  }
  return pc;
}

absl::StatusOr<Case> FromProto(const mural::v1::Case& pc, absl::string_view where) {
  Case c;
  c.plan = pc.plan();
  c.role = pc.role();
  c.step = pc.step();
  c.gridunit = pc.gridunit();
  c.success = pc.success();
  c.failure = pc.failure();
  c.rotation = pc.rotation();
  if (!std::isfinite(c.gridunit) || !std::isfinite(c.rotation)) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": a case's gridunit or rotation is not finite"));
  }
  if (c.rotation == 0) c.rotation = 0;  // fold -0 as the parser does
  c.opponent_constellation.reserve(pc.opponent_constellation_size());
  for (const mural::v1::GridCell& g : pc.opponent_constellation()) {
    c.opponent_constellation.push_back({g.x(), g.y()});
  }
  c.action_sequence.reserve(pc.action_sequence_size());
  for (const mural::v1::Action& pa : pc.action_sequence()) {
    Action& a = c.action_sequence.emplace_back();
    a.name = pa.name();
    MURAL_RETURN_IF_ERROR(ArgsFromProto(pa.args(), where, &a.args));
  }
  return c;
}

mural::v1::Plan ToProto(const Plan& plan) {
  mural::v1::Plan out;
  out.set_name(plan.name);
  out.set_success(plan.success);
  out.set_failure(plan.failure);
  if (plan.rotation_limit) {
    out.mutable_rotation_limit()->set_max_rotation(plan.rotation_limit->max_rotation);
    out.mutable_rotation_limit()->set_increment(plan.rotation_limit->increment);
  }
  for (const Step& step : plan.steps) {
    mural::v1::Step* ps = out.add_steps();
    ps->set_number(step.number);
    if (step.goto_step) {
      ps->set_goto_step(*step.goto_step);
      continue;
    }
    ConditionSetToProto(step.precondition, ps->mutable_precondition());
    ConditionSetToProto(step.postcondition, ps->mutable_postcondition());
    ps->mutable_cases()->Reserve(static_cast<int>(step.cases.size()));
    for (const Case& c : step.cases) *ps->add_cases() = ToProto(c);
  }
  return out;
}

absl::StatusOr<Plan> FromProto(const mural::v1::Plan& in, absl::string_view source) {
  Plan plan;
  plan.name = in.name();
  plan.success = in.success();
  plan.failure = in.failure();
  if (in.has_rotation_limit()) {
    plan.rotation_limit =
        RotationLimit{in.rotation_limit().max_rotation(), in.rotation_limit().increment()};
  }
  for (const mural::v1::Step& ps : in.steps()) {
    Step& step = plan.steps.emplace_back();
    step.number = ps.number();
    const std::string where = absl::StrCat(source, ": step ", ps.number());
    if (ps.has_goto_step()) {
      step.goto_step = ps.goto_step();
      if (ps.has_precondition() || ps.has_postcondition() || ps.cases_size() > 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": a goto step has no conditions or cases"));
      }
      continue;
    }
    MURAL_RETURN_IF_ERROR(ConditionSetFromProto(ps.precondition(), where, &step.precondition));
    MURAL_RETURN_IF_ERROR(ConditionSetFromProto(ps.postcondition(), where, &step.postcondition));
    step.cases.reserve(ps.cases_size());
    for (const mural::v1::Case& pc : ps.cases()) {
      MURAL_ASSIGN_OR_RETURN(Case c, FromProto(pc, where));
      step.cases.push_back(std::move(c));
    }
  }
  MURAL_RETURN_IF_ERROR(ValidatePlan(plan, source));
  return plan;
}

mural::v1::PlanStats ToProto(const PlanStats& stats) {
  mural::v1::PlanStats out;
  out.set_plan(stats.plan);
  out.set_success(stats.success);
  out.set_failure(stats.failure);
  out.set_cases(stats.cases);
  for (const RoleStats& r : stats.rows) {
    mural::v1::PlanStats::Row* row = out.add_rows();
    row->set_step(r.step);
    row->set_role(r.role);
    row->set_cases(r.cases);
    row->set_success(r.success);
    row->set_failure(r.failure);
  }
  return out;
}

}  // namespace mural::plans
