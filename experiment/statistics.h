// The statistics of Chapter 5: means, sample standard deviations and the paired two-sided
// Student t-test (Tables 5.8/5.9 and peers), with p from Boost.Math's Student-t distribution.
//
//   TTest t = PairedTTest(rl_rates, search_rates);   // Table 5.6's rows: t = 5.21, df = 4
#ifndef MURAL_EXPERIMENT_STATISTICS_H_
#define MURAL_EXPERIMENT_STATISTICS_H_

#include <vector>

#include "absl/status/statusor.h"

namespace mural::experiment {

double Mean(const std::vector<double>& x);
// With n - 1 in the denominator; 0 for fewer than two values.
double SampleStdDev(const std::vector<double>& x);

struct TTest {
  int n = 0;     // pairs
  int df = 0;    // n - 1
  double t = 0;  // mean difference over its standard error; +-inf when every pair differs
                 // by the same non-zero amount, 0 when every pair is equal
  double p = 1;  // two-sided
};

// a[i] is paired with b[i]. Errors: different lengths, fewer than two pairs.
absl::StatusOr<TTest> PairedTTest(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace mural::experiment

#endif  // MURAL_EXPERIMENT_STATISTICS_H_
