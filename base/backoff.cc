#include "base/backoff.h"

#include <algorithm>

#include "absl/random/distributions.h"

namespace mural {

absl::Duration Backoff(int attempt, absl::BitGenRef gen, const BackoffPolicy& policy) {
  absl::Duration base = policy.first;
  for (int i = 0; i < attempt && base < policy.cap; ++i) base *= 2;
  base = std::min(base, policy.cap);
  return base * absl::Uniform(absl::IntervalClosedClosed, gen, 0.5, 1.5);
}

}  // namespace mural
