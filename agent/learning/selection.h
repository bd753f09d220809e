// Probabilistic case selection (§3.4.3). Of n similar cases with counts (S_i, F_i):
//   rate_i = S_i / (S_i + F_i), 0 for an untried case
//   contribution = n / sum_i (2 S_i + F_i)
//   P(i) = (rate_i + contribution) / (sum_j rate_j + n * contribution)
// When no similar case has been tried (the sum is 0) the choice is uniform.
//
// The text prints totalTrials as sum(successCount + successCount), a garbled formula, and
// two worked examples whose pairs read (S, S + F): "(1/2)" is rate 0.5, "8 (1+2+2+3)" the
// sum of the printed numbers. Read so, the rate formula as printed and totalTrials =
// sum(S + (S + F)) give all 12 printed probabilities to the 6 digits shown (learning_test);
// sum(S + F), the reading we had before, gives none of the tried cases' (0.162 for 0.145631).
// docs/agent.md has the readings.
#ifndef MURAL_AGENT_LEARNING_SELECTION_H_
#define MURAL_AGENT_LEARNING_SELECTION_H_

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace mural::agent {

std::vector<double> SelectionProbabilities(const std::vector<std::pair<int64_t, int64_t>>& counts);

// The index chosen by a uniform draw u in [0, 1) (the caller's seeded generator).
size_t SelectIndex(const std::vector<double>& probabilities, double u);

}  // namespace mural::agent

#endif  // MURAL_AGENT_LEARNING_SELECTION_H_
