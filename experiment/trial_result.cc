#include "experiment/trial_result.h"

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

}  // namespace mural::experiment
