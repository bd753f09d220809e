// Probabilistic case selection (§3.4.3). Of n similar cases with counts (S_i, F_i):
//   rate_i = S_i / (S_i + F_i), 0 for an untried case
//   contribution = n / sum_i (S_i + F_i)
//   P(i) = (rate_i + contribution) / (sum_j rate_j + n * contribution)
// When no similar case has been tried (the sum is 0) the choice is uniform.
//
// The dissertation writes the total of trials as sum(successCount + successCount) and its
// printed examples match neither reading exactly; we implement the text's intent, with
// trials = S + F: cases with better rates are likelier, and untried cases keep a chance
// that shrinks as the total number of trials grows.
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
