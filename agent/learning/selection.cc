#include "agent/learning/selection.h"

namespace mural::agent {

std::vector<double> SelectionProbabilities(const std::vector<std::pair<int64_t, int64_t>>& counts) {
  const size_t n = counts.size();
  std::vector<double> p(n, 0.0);
  if (n == 0) return p;
  double trials = 0, total_rate = 0;
  std::vector<double> rate(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(counts[i].first + counts[i].second);
    trials += static_cast<double>(counts[i].first) + t;  // S + (S + F), as the examples
    rate[i] = t > 0 ? static_cast<double>(counts[i].first) / t : 0.0;
    total_rate += rate[i];
  }
  if (trials == 0) {
    for (double& x : p) x = 1.0 / static_cast<double>(n);
    return p;
  }
  const double contribution = static_cast<double>(n) / trials;
  const double total = total_rate + contribution * static_cast<double>(n);
  for (size_t i = 0; i < n; ++i) p[i] = (rate[i] + contribution) / total;
  return p;
}

size_t SelectIndex(const std::vector<double>& probabilities, double u) {
  double acc = 0;
  for (size_t i = 0; i < probabilities.size(); ++i) {
    acc += probabilities[i];
    if (u < acc) return i;
  }
  return probabilities.empty() ? 0 : probabilities.size() - 1;
}

}  // namespace mural::agent
