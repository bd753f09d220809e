#include "plans/stats.h"

#include "absl/strings/str_format.h"

namespace mural::plans {

PlanStats ComputeStats(const Plan& plan) {
  PlanStats stats;
  stats.plan = plan.name;
  stats.success = plan.success;
  stats.failure = plan.failure;
  for (const Step& step : plan.steps) {
    if (step.is_goto()) continue;
    const size_t first = stats.rows.size();
    for (const std::string& role : step.Roles()) {
      RoleStats& row = stats.rows.emplace_back();
      row.step = step.number;
      row.role = role;
    }
    for (const Case& c : step.cases) {
      for (size_t i = first; i < stats.rows.size(); ++i) {
        RoleStats& row = stats.rows[i];
        if (row.role != c.role) continue;
        ++row.cases;
        row.success += c.success;
        row.failure += c.failure;
        break;
      }
      ++stats.cases;
    }
  }
  return stats;
}

std::string FormatStatsTable(const PlanStats& stats) {
  std::string out = absl::StrFormat("Plan %s: %d cases", stats.plan, stats.cases);
  if (stats.success != 0 || stats.failure != 0) {
    absl::StrAppendFormat(&out, ", plan success %d, failure %d", stats.success, stats.failure);
  }
  out += "\n";
  absl::StrAppendFormat(&out, "%-6s %-6s %8s %10s %10s\n", "Step", "Role", "Cases", "Success",
                        "Failure");
  for (const RoleStats& row : stats.rows) {
    absl::StrAppendFormat(&out, "%-6d %-6s %8d %10d %10d\n", row.step, row.role, row.cases,
                          row.success, row.failure);
  }
  return out;
}

}  // namespace mural::plans
