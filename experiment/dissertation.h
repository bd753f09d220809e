// The numbers Chapter 5 of the dissertation reports for its four plans, for the report to
// print beside ours: success rates per mode and opponent count (Tables 5.6, 5.10, 5.14,
// 5.18) and cases per step and role after training (Tables 5.2-5.5; steps by position, as
// the tables number them 1, 2, 3 where Givengo's plan says 10, 20, 30).
#ifndef MURAL_EXPERIMENT_DISSERTATION_H_
#define MURAL_EXPERIMENT_DISSERTATION_H_

#include <map>
#include <optional>
#include <string>
#include <utility>

namespace mural::experiment {

struct DissertationResults {
  // mode ("rl", "retrieval", "search") -> opponents (1..5) -> success rate
  std::map<std::string, std::map<int, double>> success_rate;
  // (step position from 1, role) -> cases retained
  std::map<std::pair<int, std::string>, int> cases;
};

// By plan name (Centerpass, Givengo, Singlepass, UEFA_Fourwaypass); nullopt otherwise.
std::optional<DissertationResults> DissertationResultsFor(const std::string& plan);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_DISSERTATION_H_
