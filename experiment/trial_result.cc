#include "experiment/trial_result.h"

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"
#include "plans/proto_convert.h"

namespace mural::experiment {

plans::Plan PlanWithCases(const plans::Plan& plan, const std::vector<plans::Case>& cases) {
  plans::Plan out = plan;
  for (const plans::Case& c : cases) {
    for (plans::Step& step : out.steps) {
      if (step.number == c.step && !step.is_goto()) step.cases.push_back(c);
    }
  }
  return out;
}

std::vector<plans::Case> RetainedCases(const TrialResult& r) {
  std::vector<plans::Case> cases;
  for (const AgentResult& a : r.agents) cases.insert(cases.end(), a.cases.begin(), a.cases.end());
  return cases;
}

void ApplyReinforcement(const AgentResult& agent, plans::Plan* plan) {
  for (const StepOutcome& o : agent.steps) {
    if (!o.used_case) continue;
    plans::Step* step = plan->FindStep(o.step);
    if (!step || *o.used_case >= step->cases.size()) continue;
    plans::Case& c = step->cases[*o.used_case];
    ++(o.success ? c.success : c.failure);
  }
  ++(agent.success ? plan->success : plan->failure);
}

namespace {

struct ReasonName {
  FailureReason reason;
  const char* text;  // ReasonText
  const char* key;   // ReasonKey
};
constexpr ReasonName kReasonNames[] = {
    {mural::v1::FAILURE_REASON_ROLE_NEVER_BOUND, "role never bound", "role_never_bound"},
    {mural::v1::FAILURE_REASON_PRECONDITION_TIMEOUT, "precondition timeout",
     "precondition_timeout"},
    {mural::v1::FAILURE_REASON_NO_SEARCH_SOLUTION, "no search solution within the depth",
     "no_search_solution"},
    {mural::v1::FAILURE_REASON_POSTCONDITION_TIMEOUT, "postcondition timeout",
     "postcondition_timeout"},
    {mural::v1::FAILURE_REASON_BALL_LOST, "ball lost to an opponent", "ball_lost"},
    {mural::v1::FAILURE_REASON_CYCLE_LIMIT, "trial cycle limit", "cycle_limit"},
};

const ReasonName* NameOf(FailureReason reason) {
  for (const ReasonName& n : kReasonNames) {
    if (n.reason == reason) return &n;
  }
  return nullptr;
}

}  // namespace

std::string ReasonText(FailureReason reason) {
  const ReasonName* n = NameOf(reason);
  return n ? n->text : "";
}

std::string ReasonKey(FailureReason reason) {
  const ReasonName* n = NameOf(reason);
  return n ? n->key : "";
}

mural::v1::AgentResult ToProto(const AgentResult& a) {
  mural::v1::AgentResult pa;
  pa.set_role(a.role);
  pa.set_success(a.success);
  for (const StepOutcome& o : a.steps) {
    mural::v1::StepOutcome* po = pa.add_steps();
    po->set_step(o.step);
    po->set_success(o.success);
    if (o.used_case) po->set_used_case(static_cast<int64_t>(*o.used_case));
  }
  for (const plans::Case& c : a.cases) *pa.add_cases() = plans::ToProto(c);
  pa.set_failure(a.failure);
  pa.set_failed_step(a.failed_step);
  return pa;
}

mural::v1::TrialResult ToProto(const TrialResult& r) {
  mural::v1::TrialResult out;
  out.set_success(r.success);
  out.set_cycles(r.cycles);
  out.set_missed_cycles(r.missed_cycles);
  for (const AgentResult& a : r.agents) *out.add_agents() = ToProto(a);
  return out;
}

absl::StatusOr<AgentResult> FromProto(const mural::v1::AgentResult& pa) {
  AgentResult a;
  a.role = pa.role();
  a.success = pa.success();
  a.failure = pa.failure();
  a.failed_step = pa.failed_step();
  if (!mural::v1::FailureReason_IsValid(a.failure)) {
    return absl::InvalidArgumentError("an unknown failure reason");
  }
  for (const mural::v1::StepOutcome& po : pa.steps()) {
    StepOutcome& o = a.steps.emplace_back();
    o.step = po.step();
    o.success = po.success();
    if (po.has_used_case()) {
      if (po.used_case() < 0) return absl::InvalidArgumentError("a used case index is negative");
      o.used_case = static_cast<size_t>(po.used_case());
    }
  }
  for (const mural::v1::Case& pc : pa.cases()) {
    MURAL_ASSIGN_OR_RETURN(plans::Case c, plans::FromProto(pc, absl::StrCat("role ", a.role)));
    a.cases.push_back(std::move(c));
  }
  return a;
}

absl::StatusOr<TrialResult> FromProto(const mural::v1::TrialResult& in) {
  TrialResult r;
  r.success = in.success();
  r.cycles = in.cycles();
  if (r.cycles < 0) return absl::InvalidArgumentError("a trial's cycles are negative");
  r.missed_cycles = in.missed_cycles();
  if (r.missed_cycles < 0)
    return absl::InvalidArgumentError("a trial's missed cycles are negative");
  for (const mural::v1::AgentResult& pa : in.agents()) {
    MURAL_ASSIGN_OR_RETURN(AgentResult a, FromProto(pa));
    r.agents.push_back(std::move(a));
  }
  return r;
}

}  // namespace mural::experiment
