// Cases per step and role, with success/failure totals: the layout of the dissertation's
// Tables 5.2-5.5 ("Number of cases acquired for each role in each step").
//
//   PlanStats stats = ComputeStats(plan);
//   std::cout << FormatStatsTable(stats);
#ifndef MURAL_PLANS_STATS_H_
#define MURAL_PLANS_STATS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "plans/model.h"

namespace mural::plans {

struct RoleStats {
  int step = 0;
  std::string role;
  int64_t cases = 0;
  int64_t success = 0;  // summed over the role's cases in this step
  int64_t failure = 0;
};

struct PlanStats {
  std::string plan;
  int64_t success = 0;  // plan level
  int64_t failure = 0;
  int64_t cases = 0;
  // One row per (step, role) in plan order, roles in precondition order; a role with no
  // cases has a row with zero (Table 5.3 lists B in step 2 with 0). Goto steps have none.
  std::vector<RoleStats> rows;
};

PlanStats ComputeStats(const Plan& plan);

// A plain-text table: "Step  Role  Cases  Success  Failure" and one line per row.
std::string FormatStatsTable(const PlanStats& stats);

}  // namespace mural::plans

#endif  // MURAL_PLANS_STATS_H_
